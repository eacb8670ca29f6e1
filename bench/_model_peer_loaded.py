"""PyElastica at its best on the loaded problems the levels solve (bench only).

The same constitutive input as level 4 (the level-2 law through the level-3 tables: at each
pressure the rest curvature, the bending stiffness B(z) = mu s(P) R_o^4 and the axial stretch),
the same weight, and PyElastica's own contact:

* the force rig (model.force's default reading): the arm hanging from its clamped base, its
  inner line parallel to a rigid plane d = 30 mm away, Coulomb friction 0.5 (PyElastica's
  RodPlaneContactWithAnisotropicFriction, the same coefficient static and kinetic); inflated
  from 0 to 200 kPa (the law ramped in over the first part of the run), then held until the
  force on the plane has settled; the force is the plane's normal reaction;
* the curved object (model.wrap's scene, the paper's protocol): the arm lying across its
  weight on a fixed rigid cylinder of radius 260 mm (RodCylinderContact), the contact radius
  over the sucker row widened by the suckers' standoff so the faces, not the skin, meet it;
  inflated in 5 kPa steps, each settled; the best pressure is the lowest at which every
  connected sucker face lies within the seal gap of the object (PyElastica has no suction:
  sucker 1 is not held on, the clamp keeps it close).

Time step and damping are tuned per element count: the step as a multiple of the explicit
estimate (axial and bending waves), the damping as a multiple of the first bending mode; the
largest step that stays finite and agrees within CONVERGED of the run at the estimate is kept,
then the damping that settles it fastest. Used by bench/model_speed_accuracy.py.
"""

from __future__ import annotations

import contextlib
import io
import math
import time
from dataclasses import dataclass

import numpy as np

from octogripper_ros.model import force, tables, wrap
from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.geometry import Design, sucker_layout
from octogripper_ros.model.rod import G_M_S2
from octogripper_ros.model.sucker_rod import Disc

CONVERGED = 0.01  # a tuned run must agree with the careful one within this
SETTLE_TOL = 1e-3  # settled: the watched quantity changed less than this (relative) ...
SETTLE_CHUNKS = 3  # ... over this many chunks of 0.1 / omega1 in a row
CONTACT_K = 5e4  # N/m per element: ~0.1 mm deep at 5 N
T_MAX_S = 3.0
STEP_MAX_S = 0.5  # simulated settling time allowed per pressure step on the object


def _law(design: Design, p: float) -> dict[str, float]:
    return tables.section_at(design, p)


@dataclass
class Run:
    value: float  # the force (N) or the best pressure (kPa)
    cpu_s: float
    sim_s: float
    finite: bool


class LoadedArm:
    """One PyElastica arm carrying level 2's law, with its weight, in one of the scenes."""

    def __init__(self, design: Design, n_elem: int, scene: str) -> None:
        import elastica as ea  # lazy: bench-only dependency

        self.ea, self.design, self.n, self.scene = ea, design, n_elem, scene
        L = design.length_mm * 1e-3
        z_el = design.length_mm * (1 - (np.arange(n_elem) + 0.5) / n_elem)  # base -> tip
        self.z_el, self.z_v = z_el, design.length_mm * (1 - np.arange(1, n_elem) / n_elem)
        r_el = design.r_o(z_el) * 1e-3
        self.r_el = r_el
        mu = design.material.mu_kpa * 1e3
        s0 = _law(design, 0.0)
        self.e_eff = mu * s0["bending_stiffness"] / (math.pi / 4)  # E I = mu s R^4
        rho = design.material.density_g_cm3 * 1e3 * (1 - design.chamber_fraction)

        class Sim(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping, ea.Contact):
            pass

        self.sim = Sim()
        if scene == "rig":
            turn = force.mount_turn_rad(design, "inner_line")
            g = (G_M_S2, 0.0)  # down along the plane
        else:
            turn = 0.0
            arm = wrap.ArmOnObject(design, 20, 260.0, -80.0)
            g = (G_M_S2 * arm.down[0], G_M_S2 * arm.down[1])
        # the axis at the base's axis point, heading like the rod's clamp (the taper's half
        # angle is the inner line's, not the axis's)
        direction = np.array([math.cos(turn), math.sin(turn), 0.0])
        # d1 toward the sucker side, in the plane: the rod then bends in the plane
        self.arm = ea.CosseratRod.straight_rod(
            n_elem,
            np.zeros(3),
            direction,
            np.array([-math.sin(turn), math.cos(turn), 0.0]),
            L,
            r_el,
            rho,
            youngs_modulus=self.e_eff,
            shear_modulus=self.e_eff / 3,
        )
        self.rest_len0 = self.arm.rest_lengths.copy()
        self.sim.append(self.arm)
        self.sim.constrain(self.arm).using(
            ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,)
        )
        self.sim.add_forcing_to(self.arm).using(
            ea.GravityForces, acc_gravity=np.array([g[0], g[1], 0.0])
        )
        self.contact_radius = r_el.copy()
        if scene == "rig":
            wall = force.surface_y_mm(design, "inner_line", 30.0) * 1e-3
            self.plane = ea.Plane(np.array([0.0, wall, 0.0]), np.array([0.0, -1.0, 0.0]))
            self.sim.append(self.plane)
            mu_f = np.full(3, force.FRICTION)
            self.sim.detect_contact_between(self.arm, self.plane).using(
                ea.RodPlaneContactWithAnisotropicFriction,
                k=CONTACT_K,
                nu=1.0,
                slip_velocity_tol=1e-4,
                static_mu_array=mu_f,
                kinetic_mu_array=mu_f,
            )
        else:
            lay = sucker_layout(design)
            h = np.interp(z_el, lay.z_mm[::-1], (lay.x_mm - design.r_o(lay.z_mm))[::-1])
            row = (z_el <= lay.z_mm[0]) & (z_el >= lay.z_mm[lay.active][-1])
            self.row = row
            self.contact_radius = r_el + np.where(row, h, 0.0) * 1e-3
            disc = arm.surface
            assert isinstance(disc, Disc)
            c = np.array([*(np.asarray(disc.centre) * 1e-3), -0.05])
            self.centre = c[:2]
            self.cyl = ea.Cylinder(
                c, np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), 0.1, 0.26, 1000.0
            )
            self.sim.append(self.cyl)
            self.sim.constrain(self.cyl).using(
                ea.FixedConstraint, constrained_position_idx=(0,), constrained_director_idx=(0,)
            )
            self.sim.detect_contact_between(self.arm, self.cyl).using(
                ea.RodCylinderContact, k=CONTACT_K, nu=1.0
            )
        dx = L / n_elem
        # the explicit estimate at the stiffest law on the way (the section stiffens with P)
        stiff = max(_law(design, p)["bending_stiffness"] for p in np.arange(0.0, 250.1, 10.0))
        e_max = mu * stiff / (math.pi / 4)
        self.dt_est = 0.5 * min(dx, dx * dx / float(r_el.min())) * math.sqrt(rho / e_max)
        ei = float(np.mean(self.e_eff * math.pi / 4 * r_el**4))
        rho_a = float(np.mean(rho * math.pi * r_el**2))
        self.omega1 = 1.875**2 * math.sqrt(ei / (rho_a * L**4))

    def set_law(self, p: float) -> None:
        """Rest curvature, bending stiffness and stretch of level 2's law at p."""
        s = _law(self.design, p)
        d = self.design
        r_v = d.r_o(self.z_v) * 1e-3
        # PyElastica's kappa[1] > 0 bends the rod toward +y (the sucker side here)
        self.arm.rest_kappa[1, :] = CURVATURE_GAIN * s["g"] * s["lambda_inner"] / r_v
        b = d.material.mu_kpa * 1e3 * s["bending_stiffness"] * r_v**4
        self.arm.bend_matrix[0, 0, :] = b
        self.arm.bend_matrix[1, 1, :] = b
        # the axis stretches by a = lambda_in - b y_in (lambda = a + b y across the section)
        a_stretch = s["lambda_inner"] - s["rotation_rate"] * s["y_inner"]
        self.arm.rest_lengths[:] = self.rest_len0 * a_stretch
        # the contact radius is kept against the rod's volume-conserving update
        self.arm.volume[:] = math.pi * self.contact_radius**2 * self.arm.lengths

    def plane_force_n(self) -> float:
        """The plane's normal reaction now: its elastic and response parts on the rod."""
        from elastica._contact_functions import _calculate_contact_forces_rod_plane

        ext = np.zeros_like(self.arm.external_forces)
        _calculate_contact_forces_rod_plane(
            self.plane.origin,
            self.plane.normal,
            np.float64(1e-4),
            np.float64(CONTACT_K),
            np.float64(1.0),
            self.arm.radius,
            self.arm.mass,
            self.arm.position_collection,
            self.arm.velocity_collection,
            self.arm.internal_forces,
            ext,
        )
        return float(np.sum(ext.T @ self.plane.normal.ravel()))

    def row_gap_mm(self) -> float:
        """The largest gap between the sucker row (the widened contact radius) and the object."""
        pos = 0.5 * (self.arm.position_collection[:2, 1:] + self.arm.position_collection[:2, :-1])
        dist = np.hypot(*(pos.T - self.centre).T) - 0.26 - self.arm.radius
        return float(np.max(dist[self.row])) * 1e3

    def finite(self) -> bool:
        return bool(np.all(np.isfinite(self.arm.position_collection)))


def _prepare(arm: LoadedArm, nu_factor: float, dt: float):
    ea = arm.ea
    arm.sim.dampen(arm.arm).using(
        ea.AnalyticalLinearDamper, uniform_damping_constant=nu_factor * arm.omega1, time_step=dt
    )
    with contextlib.redirect_stdout(io.StringIO()):
        arm.sim.finalize()
    return ea.PositionVerlet()


def run_rig(design: Design, n: int, nu_factor: float, dt_factor: float, p: float = 200.0) -> Run:
    """The force rig: ramp the law 0 -> p over 2 / omega1, hold until the plane force settles."""
    arm = LoadedArm(design, n, "rig")
    dt = dt_factor * arm.dt_est
    stepper = _prepare(arm, nu_factor, dt)
    t, t_ramp = 0.0, 2.0 / arm.omega1
    chunk = max(1, int(0.1 / arm.omega1 / dt))
    hist: list[float] = []
    t0 = time.process_time()
    while t < T_MAX_S:
        arm.set_law(p * min(1.0, t / t_ramp))
        for _ in range(chunk):
            t = stepper.step(arm.sim, t, dt)
        if not arm.finite():
            return Run(math.nan, time.process_time() - t0, t, False)
        hist.append(arm.plane_force_n())
        if t >= t_ramp and len(hist) > SETTLE_CHUNKS:
            last = np.abs(np.diff(hist[-SETTLE_CHUNKS - 1 :]))
            if np.all(last <= SETTLE_TOL * max(abs(hist[-1]), 1e-3)):
                break
    return Run(hist[-1], time.process_time() - t0, t, True)


def run_curved(design: Design, n: int, nu_factor: float, dt_factor: float) -> Run:
    """The curved object: the law ramped to 100 kPa over 2 / omega1, then 5 kPa steps, each
    settled (the row's gap steady to 0.01 mm, at most STEP_MAX_S simulated); the first pressure
    at which the whole sucker row lies within the seal gap of the object."""
    arm = LoadedArm(design, n, "curved")
    dt = dt_factor * arm.dt_est
    stepper = _prepare(arm, nu_factor, dt)
    chunk = max(1, int(0.1 / arm.omega1 / dt))
    t, t0, t_ramp = 0.0, time.process_time(), 2.0 / arm.omega1
    while t < t_ramp:
        arm.set_law(100.0 * t / t_ramp)
        for _ in range(chunk):
            t = stepper.step(arm.sim, t, dt)
    for p in np.arange(100.0, 250.1, 5.0):
        arm.set_law(float(p))
        hist: list[float] = []
        t_start = t
        while t - t_start < STEP_MAX_S:
            for _ in range(chunk):
                t = stepper.step(arm.sim, t, dt)
            if not arm.finite():
                return Run(math.nan, time.process_time() - t0, t, False)
            hist.append(arm.row_gap_mm())
            if len(hist) > SETTLE_CHUNKS and np.all(
                np.abs(np.diff(hist[-SETTLE_CHUNKS - 1 :])) < 0.01
            ):
                break
        if hist[-1] <= wrap.SEAL_GAP_MM:
            return Run(float(p), time.process_time() - t0, t, True)
    return Run(math.nan, time.process_time() - t0, t, True)
