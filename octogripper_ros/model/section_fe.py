"""Level 2: finite-strain cross-section FE of the slender arm, solved by Newton with pressure
continuation (offline; the tables of level 3 are built from it).

See section_assembly for the formulation. The section answer scales: with lengths in R_o and
moduli in mu, kappa * R_o = g(P/mu; K, chamber fraction, beta, Jm), so one solve per
(K, material, pressure) serves every taper angle: kappa(z) = g / R_o(z).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from octogripper_ros.model.calibration import CURVATURE_GAIN, TABLE_H
from octogripper_ros.model.errors import ConvergenceError, ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.limits import check_pressure, pressure_limit
from octogripper_ros.model.material import Material
from octogripper_ros.model.section_assembly import DEFAULT_H, SectionModel
from octogripper_ros.model.shape import BendResult, SectionResult, bend_from_section
from octogripper_ros.model.table_data import covers

# Gent locks: once the chamber's outer wall nears I1 - 3 = Jm it cannot stretch further, the
# curvature g(P) peaks and then falls while the chamber balloons sideways. Past that peak the
# silicone is far beyond the tension tests of the fit (strain 1.5) and the answer would be
# silently wrong, so the model raises there. (The pointwise maximum of (I1-3)/Jm is no test:
# it sits at the chamber's corners, is singular and grows with mesh refinement; g converges.)
# On the flat top of the peak the answer is still sound; it raises once g has fallen PEAK_DROP
# below its peak.
PEAK_DROP = 0.01
PEAK_PROBE_KPA = 2.5  # bend() also solves this far below the pressure asked


def _newton(
    model: SectionModel, u: np.ndarray, p: float, max_iter: int = 40, tol: float = 1e-9
) -> tuple[np.ndarray, int, sp.csr_matrix]:
    """Newton with the exact Hessian and a backtracking line search on the energy.

    Raises _StepFailed when the Hessian is not positive on the free dofs (past a limit point)
    or the line search cannot decrease the energy (the state runs into locking / J <= 0).
    """
    free = model.free
    for it in range(1, max_iter + 1):
        e0, g, H = model.assemble(u, p)
        if not np.isfinite(e0):
            raise _StepFailed("inadmissible state (J <= 0 or past Gent locking)")
        gf = g[free]
        Hff = H[free][:, free].tocsc()
        try:
            d = spla.spsolve(Hff, -gf)
        except RuntimeError as exc:  # singular factor
            raise _StepFailed(f"singular tangent: {exc}") from exc
        slope = float(gf @ d)
        if not np.all(np.isfinite(d)) or slope >= 0.0:
            raise _StepFailed("tangent not positive definite (limit point passed)")
        if -slope < 1e-20 or np.max(np.abs(gf)) < tol:
            return u, it, Hff
        if -slope < 1e-10 * max(1.0, abs(e0)):
            # quadratic region: the energy change is at round-off level, so an energy line
            # search would only reject good steps; take the full Newton step
            u = u.copy()
            u[free] += d
            continue
        t = 1.0
        while True:
            trial = u.copy()
            trial[free] += t * d
            e1 = model.energy(trial, p)
            if np.isfinite(e1) and e1 <= e0 + 1e-4 * t * slope:
                break
            t *= 0.5
            if t < 1e-8:
                raise _StepFailed("line search failed (energy cannot decrease)")
        u = trial
        if t == 1.0 and -slope < 1e-22:
            return u, it, Hff
    raise _StepFailed(f"no convergence in {max_iter} Newton iterations")


class _StepFailed(Exception):
    pass


def _read_out(
    model: SectionModel, u: np.ndarray, Hff: sp.csc_matrix, p_kpa: float
) -> dict[str, float]:
    nn, m = model.nn, model.mesh
    a, b = u[2 * nn], u[2 * nn + 1]
    y_in = u[nn + m.inner_node] - u[nn + m.centre_node]
    lam_in = a + b * u[nn + m.inner_node]
    a_c, s_c = model._cavity_integrals(u)
    eb = np.zeros(len(model.free))
    eb[np.searchsorted(model.free, 2 * nn + 1)] = 1.0
    compliance = float(eb @ spla.spsolve(Hff, eb))  # Schur complement: d2 Pi_red / db2
    q, _ = model._kinematics(u)
    _, J, _ = model._point(q, hess=False)
    ibar = np.sum(q * q, axis=-1) * np.maximum(J, 1e-12) ** (-2.0 / 3.0)
    jm = model.material.jm
    # element means: the pointwise maximum sits at the chamber's corners, where the stretch is
    # singular and grows with mesh refinement; the element mean converges
    lock_e = np.sum(model.wd * (ibar - 3.0), axis=1) / model.area_e
    lock = float(np.max(lock_e) / jm) if jm is not None else 0.0
    out: dict[str, float] = {
        "pressure_kpa": p_kpa,
        "locking_fraction": lock,
        "g": b / lam_in,
        "lambda_inner": lam_in,
        "rotation_rate": b,
        "y_inner": y_in,
        "cavity_volume_ratio": (a * a_c + b * s_c) / model.cav_area0,
        "bending_stiffness": 2.0 / compliance,
    }
    if not all(np.isfinite(v) for v in out.values()) or lam_in <= 0:
        raise _StepFailed("non-finite read-out")
    return out


def solve_section(
    pressures_kpa: np.ndarray | Sequence[float],
    K: float = 2.0,
    material: Material | None = None,
    h: float = DEFAULT_H,
    chamber_fraction: float = 0.05,
    beta_deg: float = 120.0,
    dp_max: float = 0.06,
    dp_min: float = 2e-3,
    direct: bool = False,
    truncate: bool = False,
) -> SectionResult:
    """Level 2 at each requested pressure, by continuation in pressure from 0.

    Steps are adapted (halved on failure, grown after easy steps); when the step falls below
    dp_min * mu the model raises ConvergenceError naming the pressure it could not reach, and
    says whether a limit point (neo-Hookean) or locking (Gent) is the cause. ``direct=True``
    tries each pressure cold from the unloaded state (what continuation exists to avoid).
    ``truncate=True`` returns the pressures reached before the failure instead of raising
    (table building: the curve up to the limit).
    """
    mat = material if material is not None else Material()
    targets = np.asarray(pressures_kpa, dtype=float)
    if targets.ndim != 1 or len(targets) == 0 or np.any(~np.isfinite(targets)):
        raise ModelError("pressure_kpa", pressures_kpa, "need a 1-D list of finite pressures")
    if np.any(targets < 0):
        raise ModelError("pressure_kpa", float(targets.min()), "inflation pressure must be >= 0")
    if np.any(np.diff(targets) <= 0):
        raise ModelError("pressure_kpa", pressures_kpa, "pressures must increase strictly")
    model = SectionModel(K, mat, h, chamber_fraction, beta_deg)
    mu = mat.mu_kpa
    u = model.initial_state()
    rows: list[dict[str, float]] = []
    _, _, H0 = model.assemble(u, 0.0)
    H0ff = H0[model.free][:, model.free].tocsc()
    try:
        total_it = _march(model, mat, targets / mu, u, H0ff, rows, direct, dp_max, dp_min)
    except ConvergenceError:
        if not truncate or not rows:
            raise
        total_it = -1
    keys = rows[0].keys()
    arr = {k: np.array([r[k] for r in rows]) for k in keys}
    return SectionResult(**arr, newton_iterations=total_it, h=h, ndof=len(model.free))


def _march(
    model: SectionModel,
    mat: Material,
    targets: np.ndarray,
    u: np.ndarray,
    H0ff: sp.csc_matrix,
    rows: list[dict[str, float]],
    direct: bool,
    dp_max: float,
    dp_min: float,
) -> int:
    """Continuation through the targets (in P/mu), appending read-outs to rows."""
    mu, total_it = mat.mu_kpa, 0
    p, dp = 0.0, dp_max / 2
    prev: tuple[np.ndarray, float] | None = None  # the last step's solution and pressure
    g_peak, p_peak = -np.inf, 0.0
    for target in targets:
        if target == 0.0:
            rows.append(_read_out(model, u, H0ff, 0.0))
            continue
        if direct:
            try:
                u1, it, Hff = _newton(model, model.initial_state(), target)
            except _StepFailed as exc:
                raise _fail(mat, target * mu, 0.0, str(exc), direct=True) from None
            total_it += it
            rows.append(_read_out(model, u1, Hff, target * mu))
            continue
        while p < target - 1e-12:
            p_next = min(p + dp, target)
            guess = u.copy()
            if prev is not None and p > prev[1]:  # secant predictor along the solution path
                u_prev, p_prev = prev
                guess += (u - u_prev) * ((p_next - p) / (p - p_prev))
            try:
                u1, it, Hff = _newton(model, guess, p_next)
                total_it += it
                rd = _read_out(model, u1, Hff, p_next * mu)
            except _StepFailed as exc:
                dp *= 0.5
                if dp < dp_min:
                    raise _fail(mat, target * mu, p * mu, str(exc)) from None
                continue
            prev, u, p = (u, p), u1, p_next
            if rd["g"] > g_peak:
                g_peak, p_peak = rd["g"], p
            elif rd["g"] < (1.0 - PEAK_DROP) * g_peak and not mat.is_neo_hookean:
                raise ConvergenceError(
                    "pressure_kpa",
                    round(float(target * mu), 3),
                    f"beyond the material's locking: the curvature peaks near {p_peak * mu:.0f} "
                    f"kPa and falls after it; the chamber wall is locked ((I1-3)/Jm ~ "
                    f"{rd['locking_fraction']:.2f}, Gent Jm={mat.jm:g}); no answer past the peak",
                )
            dp = min(dp_max, dp * (1.5 if it <= 6 else 1.0))
        rows.append(rd)
    return total_it


def _fail(
    mat: Material, p_kpa: float, p_last_kpa: float, why: str, direct: bool = False
) -> ConvergenceError:
    if direct:
        reason = f"direct Newton solve from the unloaded state failed ({why}); use continuation"
    elif mat.is_neo_hookean:
        reason = (
            f"section Newton stops converging past {p_last_kpa:.1f} kPa ({why}): "
            "inflation limit point of the neo-Hookean chamber wall"
        )
    else:
        reason = (
            f"section Newton stops converging past {p_last_kpa:.1f} kPa ({why}): "
            f"the chamber wall reaches Gent locking (Jm={mat.jm:g})"
        )
    return ConvergenceError("pressure_kpa", round(float(p_kpa), 3), reason)


def bend(
    design: Design, pressure_kpa: float, h: float = TABLE_H, calibrated: bool = True
) -> BendResult:
    """Level 2 for one design and pressure (continuation from 0; seconds, offline use).

    The pressure passes the shared check (limits.check_pressure): the range is the
    mesh-converged one levels 2 and 3 share. A coarse mesh locks earlier than the converged
    limit; inside the range that raises ConvergenceError saying the mesh is too coarse."""
    p = check_pressure(design, pressure_kpa)
    # one point just below p as well: a mesh whose own peak lies below p is past it there
    path = [0.0, p - PEAK_PROBE_KPA, p] if p > 2 * PEAK_PROBE_KPA else ([0.0, p] if p else [0.0])
    try:
        r = solve_section(
            path, design.K, design.material, h, design.chamber_fraction, design.beta_deg
        )
        past_own_peak = len(path) == 3 and r.g[-1] < r.g[-2]
        why = f"on this mesh the curvature peaks below {p:g} kPa and falls"
    except ConvergenceError as exc:
        if not covers(design) or h <= TABLE_H:
            raise
        past_own_peak, why = True, f"at {p:g} kPa ({exc.reason})"
    if past_own_peak and covers(design) and h > TABLE_H:
        raise ConvergenceError(
            "mesh_h",
            h,
            f"{why}; this pressure is inside the mesh-converged range "
            f"(<= {pressure_limit(design).kpa:.0f} kPa at h = {TABLE_H}): this mesh is too "
            f"coarse for it, use h <= {TABLE_H}",
        )
    gain = CURVATURE_GAIN if calibrated else 1.0
    return bend_from_section(
        design,
        p,
        float(r.g[-1]),
        float(r.lambda_inner[-1]),
        float(r.cavity_volume_ratio[-1]),
        level=2,
        gain=gain,
    )
