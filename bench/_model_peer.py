"""PyElastica as a peer of the model levels (bench only: requirements-bench.txt).

A Cosserat rod given our level-2 curvature and stiffness as its rest curvature and bending
stiffness, run twice: as first run (damped, settling for a fixed 1 s of simulated time) and at
its best (damping and time step tuned on the extreme cases, the rest curvature ramped in over
1/omega1 of the first bending mode, stopped once the average curvature has settled). Used by
bench/model_speed_accuracy.py.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import time
from pathlib import Path

import numpy as np
from _model_published import Point

from octogripper_ros.model import tables
from octogripper_ros.model.calibration import CURVATURE_GAIN, PUBLISHED_200KPA_K2
from octogripper_ros.model.geometry import Design


def avg_from_discrete(design: Design, z_nodes: np.ndarray, k_nodes: np.ndarray) -> float:
    """The paper's 40-segment average (bending tests) from a discrete curvature field
    (interpolated at the segment mid-points): a polyline of a few elements cannot be
    circle-fitted fairly."""
    z_mid = (np.arange(40) + 0.5) * design.length_mm / 40
    order = np.argsort(z_nodes)
    return float(np.mean(np.interp(z_mid, z_nodes[order], k_nodes[order])))


class ElasticaRod:
    """One PyElastica rod given our law at (design, p): build, then settle."""

    def __init__(self, design: Design, p: float, n_elem: int) -> None:
        import elastica as ea  # lazy: bench-only dependency

        s = tables.section_at(design, p)
        self.s, self.design, self.n = s, design, n_elem
        L = design.length_mm * 1e-3
        z_el = design.length_mm * (1 - (np.arange(n_elem) + 0.5) / n_elem)  # base -> tip
        r_el = design.r_o(z_el) * 1e-3
        mu = design.material.mu_kpa * 1e3
        self.e_eff = mu * s["bending_stiffness"] / (math.pi / 4)  # so that E I = mu s R^4
        self.rho = 1100.0

        class Sim(ea.BaseSystemCollection, ea.Constraints, ea.Damping):
            pass

        self.ea, self.sim = ea, Sim()
        self.arm = ea.CosseratRod.straight_rod(
            n_elem,
            np.zeros(3),
            np.array([1.0, 0, 0]),
            np.array([0, 0, 1.0]),
            L,
            r_el,
            self.rho,
            youngs_modulus=self.e_eff,
            shear_modulus=self.e_eff / 3,
        )
        self.z_v = design.length_mm * (1 - np.arange(1, n_elem) / n_elem)
        self.k_rest = -CURVATURE_GAIN * s["g"] * s["lambda_inner"] / (design.r_o(self.z_v) * 1e-3)
        self.sim.append(self.arm)
        self.sim.constrain(self.arm).using(
            ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,)
        )
        dx = L / n_elem
        # explicit stability: axial waves limit the step at coarse resolution (dt ~ dx),
        # bending waves at fine resolution (dt ~ dx^2 / r); factor 1 sits just inside both
        self.dt_est = 0.5 * min(dx, dx * dx / float(r_el.min())) * math.sqrt(self.rho / self.e_eff)
        # first bending mode of the cantilever (uniform-rod estimate with mean properties)
        ei = float(np.mean(self.e_eff * math.pi / 4 * r_el**4))
        rho_a = float(np.mean(self.rho * math.pi * r_el**2))
        self.omega1 = 1.875**2 * math.sqrt(ei / (rho_a * L**4))

    def kappa_avg(self) -> float:
        k = self.arm.kappa[1] * 1e-3  # discrete curvature at the Voronoi nodes, 1/mm
        # the inner line turns at the same rate per reference length, stretched by lambda_in
        return avg_from_discrete(self.design, self.z_v, np.abs(k) / self.s["lambda_inner"])

    def static_kappa(self) -> float:
        """What the discrete rod settles to: with no load its curvature is its rest curvature
        (a check on how far a run got, not something the peer would know)."""
        k = np.abs(self.k_rest) * 1e-3 / self.s["lambda_inner"]
        return avg_from_discrete(self.design, self.z_v, k)

    def finite(self) -> bool:
        return bool(np.all(np.isfinite(self.arm.position_collection)))

    def run_fixed(self, dt_factor: float = 1.0) -> tuple[float, float]:
        """As first run: damping 20/s, rest curvature raised in four stages, 1 s in all."""
        ea = self.ea
        dt = dt_factor * self.dt_est
        self.sim.dampen(self.arm).using(
            ea.AnalyticalLinearDamper, uniform_damping_constant=20.0, time_step=dt
        )
        self.sim.finalize()
        stages = (0.15, 0.15, 0.15, 0.55)
        stepper, t_now = ea.PositionVerlet(), 0.0
        t0 = time.process_time()
        with contextlib.redirect_stdout(io.StringIO()):
            for i, t_stage in enumerate(stages, start=1):
                self.arm.rest_kappa[1, :] = self.k_rest * i / len(stages)
                t_now = ea.integrate(
                    stepper,
                    self.sim,
                    t_stage,
                    int(t_stage / dt),
                    restart_time=t_now,
                    progress_bar=False,
                )
        sec = time.process_time() - t0
        return (self.kappa_avg() if self.finite() else math.nan), sec

    def run_tuned(
        self, nu_factor: float, dt_factor: float, tol: float = 1e-5, t_max: float = 5.0
    ) -> tuple[float, float, float]:
        """At its best: damping nu_factor * omega1, step dt_factor * dt_est, the rest curvature
        ramped in over 1/omega1, stopped when kappa_avg changes < tol over 0.1/omega1.
        Returns (kappa_avg, CPU seconds, simulated seconds)."""
        ea = self.ea
        dt = dt_factor * self.dt_est
        self.sim.dampen(self.arm).using(
            ea.AnalyticalLinearDamper,
            uniform_damping_constant=nu_factor * self.omega1,
            time_step=dt,
        )
        self.sim.finalize()
        stepper, t = ea.PositionVerlet(), 0.0
        t_ramp, n_chunk = 1.0 / self.omega1, max(1, int(0.1 / self.omega1 / dt))
        hist: list[float] = []
        t0 = time.process_time()
        while t < t_max:
            for _ in range(n_chunk):
                if t < t_ramp:
                    self.arm.rest_kappa[1, :] = self.k_rest * min(1.0, (t + dt) / t_ramp)
                t = stepper.step(self.sim, t, dt)
            if not self.finite():
                return math.nan, time.process_time() - t0, t
            hist.append(self.kappa_avg())
            # settled: three chunks in a row each changed it by < tol (a single chunk can sit
            # on an oscillation's turning point)
            if t >= t_ramp and len(hist) >= 4:
                steps = np.abs(np.diff(hist[-4:]))
                if np.all(steps < tol * abs(hist[-1])):
                    break
        return self.kappa_avg(), time.process_time() - t0, t


def elastica_kappa(design: Design, p: float, n_elem: int, dt_factor: float = 1.0):
    """As first run (fixed 1 s settle): (kappa_avg, seconds)."""
    return ElasticaRod(design, p, n_elem).run_fixed(dt_factor)


def tune_elastica(n_elem: int) -> tuple[float, float]:
    """Damping and step factors that settle the extreme cases (alpha 3 and 13.5 deg at 100 and
    250 kPa) fastest while each ends within 0.1 % of what the discrete rod settles to."""
    cases = [(Design(a), p) for a in (3.0, 13.5) for p in (100.0, 250.0)]
    best = (math.inf, 2.0, 0.8)
    for nu in (1.0, 2.0, 4.0, 8.0):
        for f in (1.0, 1.5, 2.0, 3.0, 4.0):
            worst, sec = 0.0, 0.0
            for d, p in cases:
                e = ElasticaRod(d, p, n_elem)
                k, cpu, _ = e.run_tuned(nu, f)
                worst = max(worst, abs(k / e.static_kappa() - 1) if math.isfinite(k) else math.inf)
                sec += cpu
            ok = worst < 1e-3
            print(
                f"    tune {n_elem} el.: nu {nu:g} w1, dt {f:g} x: {sec:6.2f} s for 4 cases, "
                f"worst {100 * worst:.3f} % off settled {'ok' if ok else 'REJECTED'}",
                flush=True,
            )
            if ok and sec < best[0]:
                best = (sec, nu, f)
    return best[1], best[2]


def elastica_rows(
    results: list, quick: bool, alphas: tuple[float, ...], pressures: tuple[float, ...]
) -> list:
    """Append PyElastica's free-arm rows (as first run, tuned) to `results`; return its points
    against the paper (the tuned free arm's 200 kPa curvatures: calibration points, since it is
    given the calibrated law; the loaded runs' best pressures from model_peer_loaded.py's
    JSON: predictions). A note and no points if not installed."""
    points = loaded_points()
    try:
        import elastica  # noqa: F401
    except ImportError:
        print("note: PyElastica not installed (pip install -r requirements-bench.txt): skipped")
        return points
    for n in (25, 50) if quick else (25, 50, 100):
        ks, secs = [], []
        for al in alphas:
            row = []
            for p in pressures:
                k, sec = elastica_kappa(Design(al), p, n)
                row.append(k)
                secs.append(sec)
            ks.append(row)
        res = f"{n} el., fixed 1 s"
        results.append(
            ({"level": "PyElastica", "res": res, "seconds": float(np.median(secs))}, np.array(ks))
        )
        print(f"  PyElastica {res}: {np.median(secs):.2f} s", flush=True)
        nu, f = tune_elastica(n)
        ks, secs, sims = [], [], []
        for al in alphas:
            row = []
            for p in pressures:
                k, sec, t_sim = ElasticaRod(Design(al), p, n).run_tuned(nu, f)
                row.append(k)
                secs.append(sec)
                sims.append(t_sim)
            ks.append(row)
        res = f"{n} el., tuned (nu {nu:g} w1, dt {f:g}x)"
        results.append(
            (
                {"level": "PyElastica tuned", "res": res, "seconds": float(np.median(secs))},
                np.array(ks),
            )
        )
        print(
            f"  PyElastica {res}: {np.median(secs):.2f} s, {np.median(sims):.2f} s simulated",
            flush=True,
        )
        i200 = pressures.index(200.0)
        for a, pub in PUBLISHED_200KPA_K2.items():
            if a in alphas:
                k = float(np.array(ks)[alphas.index(a), i200])
                points.append(
                    Point(
                        f"PyElastica {n} el.",
                        "curvature",
                        f"kappa_avg 200 kPa, alpha {a:g}",
                        pub,
                        k,
                        float(np.median(secs)),
                        True,
                    )
                )
    return _past_the_step(points)


def loaded_points() -> list:
    """PyElastica's best pressures on the curved object (bench/out/model_peer_loaded.json)."""
    path = Path(__file__).resolve().parent / "out" / "model_peer_loaded.json"
    if not path.is_file():
        print(f"note: {path.name} missing (run bench/model_peer_loaded.py): no loaded PyElastica")
        return []
    data = json.loads(path.read_text())
    pts = []
    for row in data.get("curved", []):
        if math.isfinite(row["best_kpa"]):
            pts.append(
                Point(
                    f"PyElastica {row['elements']} el. (loaded)",
                    "best pressure",
                    f"alpha {row['alpha']:g}",
                    row["published_kpa"],
                    row["best_kpa"],
                    row["seconds"],
                    False,
                )
            )
    for row in data.get("rig", []):
        print(
            f"  PyElastica {row['elements']} el. on the force rig, alpha {row['alpha']:g}: "
            f"{row['force_n']:.3f} N in {row['seconds']:.1f} s; level 4 {row['level4_n']:.3f} N "
            f"in {row['level4_s']:.2f} s ({100 * (row['force_n'] / row['level4_n'] - 1):+.1f} %)"
        )
    return pts


def _past_the_step(points: list) -> list:
    # an explicit integrator past its stable step: same arm, 25 elements
    k_ok = tables.bend(Design(4.5), 250.0).kappa_avg
    for fac in (1.5, 3.0):
        k_bad, _ = elastica_kappa(Design(4.5), 250.0, 25, dt_factor=fac)
        verdict = (
            "blew up (non-finite)"
            if not math.isfinite(k_bad)
            else f"no NaN but silently wrong by {100 * (k_bad / k_ok - 1):+.0f} %"
        )
        print(
            f"note: PyElastica, alpha 4.5 at 250 kPa, 25 elements, {fac}x the stable step: "
            f"kappa_avg {k_bad:.4f} vs {k_ok:.4f}: {verdict}"
        )
    return points
