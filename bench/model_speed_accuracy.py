#!/usr/bin/env python3
"""Speed against accuracy of every model level, with PyElastica beside (bench only).

Times each level at several resolutions on the same designs (K = 2, alpha 3..13.5 deg,
100..250 kPa) and measures two different errors, on two panels of
bench/out/model_speed_accuracy.png:

* discretisation error: each level against level 2 on a finer mesh (h = 0.035 R_o); this is
  what "level 3: 0.18 %" means: the tables reproduce the finest level 2 that well, nothing
  about the real arm;
* error against the paper's published points: the two 200 kPa average curvatures (alpha 3 and
  13.5 deg; the model's one calibration gain was fitted to these two, so for the calibrated
  levels it is a fit residual, shown next to uncalibrated level 2) and the two best pressures
  on the 1/260 mm^-1 surface (alpha 4.5: 130 kPa, 9: 170 kPa), from level 3's curvature fit
  and from level 4's rod with suckers.

PyElastica (a Cosserat-rod simulator, requirements-bench.txt) is given our level-2 curvature
and stiffness as its rest curvature and bending stiffness, twice: as first run (damped,
settling for a fixed 1 s of simulated time) and at its best (damping and time step tuned on
the extreme cases, the rest curvature ramped in over 1/omega1 of the first bending mode,
stopped once the average curvature has changed by < 1e-5 over each of three
tenths of that in a row; accepted only if each case ends within 0.1 % of what the discrete rod
settles to); the speed ratio against our levels is stated at equal error. Two more panels:
the sensitivity band of the average curvature and of the tip force for mu +- 10 % and
Jm 10-14 (level 2 on h = 0.1, as ratios to the nominal there, on the level-3 curves). Without
PyElastica installed its rows are skipped with a note. Takes 10-20 minutes.

    nice -n 19 python bench/model_speed_accuracy.py [--quick]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import sys
import time
from pathlib import Path

# small dense solves (the rod) run faster single-threaded, and timings are steadier
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from octogripper_ros.model import beam, force, rod, tables, wrap  # noqa: E402
from octogripper_ros.model.calibration import CURVATURE_GAIN, PUBLISHED_200KPA_K2  # noqa: E402
from octogripper_ros.model.geometry import Design  # noqa: E402
from octogripper_ros.model.material import Material  # noqa: E402
from octogripper_ros.model.section_fe import solve_section  # noqa: E402
from octogripper_ros.model.shape import bend_from_section  # noqa: E402

PUBLISHED_BEST_KPA = {4.5: 130.0, 9.0: 170.0}  # best pressure on the 1/260 mm^-1 surface

ALPHAS = (3.0, 6.0, 9.0, 13.5)
PRESSURES = (100.0, 150.0, 200.0, 250.0)
OUT = ROOT / "bench" / "out"


def _timeit(fn, min_time: float = 0.2) -> float:
    n, t0 = 0, time.perf_counter()
    while True:
        fn()
        n += 1
        dt = time.perf_counter() - t0
        if dt > min_time or n >= 10000:
            return dt / n


def _kappa_l2(res, design: Design, i: int) -> float:
    return bend_from_section(
        design,
        res.pressure_kpa[i],
        res.g[i],
        res.lambda_inner[i],
        res.cavity_volume_ratio[i],
        2,
        CURVATURE_GAIN,
    ).kappa_avg


def level2_rows(hs: list[float], h_ref: float) -> tuple[dict, list[dict]]:
    """Level 2 along the pressure path at each mesh; seconds per evaluation is a cold solve
    at 200 kPa (continuation from 0), except for the reference (its path time per pressure)."""
    rows, curves = [], {}
    for h in [*hs, h_ref]:
        t0 = time.perf_counter()
        curves[h] = solve_section(PRESSURES, h=h)
        t_path = time.perf_counter() - t0
        print(f"  level 2, h={h:g}: path {t_path:.1f} s", flush=True)
        if h == h_ref:
            sec = t_path / len(PRESSURES)
        else:
            t0 = time.perf_counter()
            solve_section([200.0], h=h)
            sec = time.perf_counter() - t0
        rows.append(
            {
                "level": "L2 section FE",
                "res": f"h={h:g} R_o ({curves[h].ndof} dof)",
                "seconds": sec,
                "h": h,
            }
        )
    return curves, rows


def kappa_table(fn) -> np.ndarray:
    return np.array([[fn(Design(a), p) for p in PRESSURES] for a in ALPHAS])


class _Elastica:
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
        t0 = time.perf_counter()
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
        sec = time.perf_counter() - t0
        return (self.kappa_avg() if self.finite() else math.nan), sec

    def run_tuned(
        self, nu_factor: float, dt_factor: float, tol: float = 1e-5, t_max: float = 5.0
    ) -> tuple[float, float, float]:
        """At its best: damping nu_factor * omega1, step dt_factor * dt_est, the rest curvature
        ramped in over 1/omega1, stopped when kappa_avg changes < tol over 0.1/omega1.
        Returns (kappa_avg, wall seconds, simulated seconds)."""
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
        t0 = time.perf_counter()
        while t < t_max:
            for _ in range(n_chunk):
                if t < t_ramp:
                    self.arm.rest_kappa[1, :] = self.k_rest * min(1.0, (t + dt) / t_ramp)
                t = stepper.step(self.sim, t, dt)
            if not self.finite():
                return math.nan, time.perf_counter() - t0, t
            hist.append(self.kappa_avg())
            # settled: three chunks in a row each changed it by < tol (a single chunk can sit
            # on an oscillation's turning point)
            if t >= t_ramp and len(hist) >= 4:
                steps = np.abs(np.diff(hist[-4:]))
                if np.all(steps < tol * abs(hist[-1])):
                    break
        return self.kappa_avg(), time.perf_counter() - t0, t


def elastica_kappa(design: Design, p: float, n_elem: int, dt_factor: float = 1.0):
    """As first run (fixed 1 s settle): (kappa_avg, seconds)."""
    return _Elastica(design, p, n_elem).run_fixed(dt_factor)


def tune_elastica(n_elem: int) -> tuple[float, float]:
    """Damping and step factors that settle the extreme cases (alpha 3 and 13.5 deg at 100 and
    250 kPa) fastest while each ends within 0.1 % of what the discrete rod settles to."""
    cases = [(Design(a), p) for a in (3.0, 13.5) for p in (100.0, 250.0)]
    best = (math.inf, 2.0, 0.8)
    for nu in (1.0, 2.0, 4.0, 8.0):
        for f in (0.8, 1.0, 1.2, 1.4):
            worst, sec = 0.0, 0.0
            for d, p in cases:
                e = _Elastica(d, p, n_elem)
                k, wall, _ = e.run_tuned(nu, f)
                worst = max(worst, abs(k / e.static_kappa() - 1) if math.isfinite(k) else math.inf)
                sec += wall
            ok = worst < 1e-3
            print(
                f"    tune {n_elem} el.: nu {nu:g} w1, dt {f:g} x: {sec:6.2f} s for 4 cases, "
                f"worst {100 * worst:.3f} % off settled {'ok' if ok else 'REJECTED'}",
                flush=True,
            )
            if ok and sec < best[0]:
                best = (sec, nu, f)
    return best[1], best[2]


def avg_from_discrete(design: Design, z_nodes: np.ndarray, k_nodes: np.ndarray) -> float:
    """The paper's 40-segment average (bending tests) from a discrete curvature field
    (interpolated at the segment mid-points): a polyline of a few elements cannot be
    circle-fitted fairly."""
    z_mid = (np.arange(40) + 0.5) * design.length_mm / 40
    order = np.argsort(z_nodes)
    return float(np.mean(np.interp(z_mid, z_nodes[order], k_nodes[order])))


def _rod_kappa(d: Design, p: float, n: int) -> float:
    xy = rod.free_shape(d, p, n)
    th = np.unwrap(np.arctan2(*np.diff(xy, axis=0).T[::-1]))
    ell = np.hypot(*np.diff(xy, axis=0).T)
    k = np.diff(th) / (0.5 * (ell[1:] + ell[:-1]))  # turning per deformed length at joints
    z_j = d.length_mm * (1 - np.arange(1, n) / n)
    return avg_from_discrete(d, z_j, k)


# --- sensitivity: mu +- 10 %, Jm 10..14 ------------------------------------------------------
SENS_H = 0.1
SENS_MU = (0.9, 1.0, 1.1)
SENS_JM = (10.0, 12.0, 14.0)
SENS_P = np.arange(100.0, 250.1, 10.0)


def _sens_curve(jm: float):
    """Level 2 at SENS_H on a P/mu grid (kPa at mu = 195) for one Jm, up to locking."""
    p = np.arange(0.0, 300.1, 5.0)
    return jm, solve_section(p, material=Material(jm=jm), h=SENS_H, truncate=True)


def sensitivity(jobs: int = 2) -> dict:
    """Band of kappa_avg (alpha 3, 9, 13.5) and tip force (alpha 9, 13.5; d = 30 mm) over
    mu x (0.9, 1, 1.1) and Jm in (10, 12, 14), as ratios to the nominal on the same mesh."""
    from multiprocessing import Pool

    with Pool(jobs) as pool:
        curves = dict(pool.map(_sens_curve, SENS_JM))
    mu0 = 195.0

    def law(jm: float, f_mu: float):
        c = curves[jm]
        x = c.pressure_kpa / mu0  # P / mu of the solve

        def at(p_kpa: float) -> dict[str, float] | None:
            xq = p_kpa / (mu0 * f_mu)
            if xq > x[-1]:
                return None  # locked before this pressure
            keys = ("g", "lambda_inner", "bending_stiffness", "cavity_volume_ratio")
            out = {k: float(np.interp(xq, x, getattr(c, k))) for k in keys}
            return out

        return at

    nominal = law(12.0, 1.0)
    out: dict = {"kappa": {}, "force": {}, "locked": []}
    for alpha in (3.0, 9.0, 13.5):
        d = Design(alpha)
        k3 = np.array([tables.bend(d, float(p)).kappa_avg for p in SENS_P])
        lo, hi = k3.copy(), k3.copy()
        for jm in SENS_JM:
            for f in SENS_MU:
                at = law(jm, f)
                for i, p in enumerate(SENS_P):
                    v = at(float(p))
                    if v is None:
                        out["locked"].append((jm, f, float(p)))
                        continue
                    ratio = v["g"] / nominal(float(p))["g"]
                    lo[i], hi[i] = min(lo[i], k3[i] * ratio), max(hi[i], k3[i] * ratio)
        out["kappa"][alpha] = (k3, lo, hi)
    fp = [*np.arange(0.0, 200.1, 20.0)]
    for alpha in (9.0, 13.5):
        d = Design(alpha)
        nom = np.array([r.force_n for r in force.tip_force(d, fp, 30.0)])
        runs = []
        for jm in SENS_JM:
            for f in SENS_MU:
                at = law(jm, f)
                if any(at(p) is None for p in fp):
                    continue

                def section_law(p: float, at=at, f=f) -> dict[str, float]:
                    v = at(p)
                    # the rod's stiffness is mu s R^4: scale s by this variant's mu
                    return {**v, "bending_stiffness": v["bending_stiffness"] * f}

                runs.append(
                    [r.force_n for r in force.tip_force(d, fp, 30.0, section_law=section_law)]
                )
        nom_h = np.array(
            [r.force_n for r in force.tip_force(d, fp, 30.0, section_law=lambda p: nominal(p))]
        )
        spread = np.array(runs)
        scale = np.divide(nom, nom_h, out=np.ones_like(nom), where=nom_h > 0)
        out["force"][alpha] = (
            np.array(fp),
            nom,
            spread.min(axis=0) * scale,
            spread.max(axis=0) * scale,
        )
    return out


def _l2_kappa_table(curve, gain: float = CURVATURE_GAIN) -> np.ndarray:
    return np.array(
        [
            [
                bend_from_section(
                    Design(al),
                    curve.pressure_kpa[i],
                    curve.g[i],
                    curve.lambda_inner[i],
                    curve.cavity_volume_ratio[i],
                    2,
                    gain,
                ).kappa_avg
                for i in range(len(PRESSURES))
            ]
            for al in ALPHAS
        ]
    )


def _elastica_rows(results: list, quick: bool) -> None:
    try:
        import elastica  # noqa: F401
    except ImportError:
        print("note: PyElastica not installed (pip install -r requirements-bench.txt): skipped")
        return
    for n in (25, 50) if quick else (25, 50, 100):
        ks, secs = [], []
        for al in ALPHAS:
            row = []
            for p in PRESSURES:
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
        for al in ALPHAS:
            row = []
            for p in PRESSURES:
                k, sec, t_sim = _Elastica(Design(al), p, n).run_tuned(nu, f)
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


def _published_wrap() -> dict[str, dict[float, float]]:
    """Best pressure on the paper's curved surface: level 3's fit and level 4, vs published."""
    out: dict[str, dict[float, float]] = {"L3 curvature fit": {}, "L4 rod + suckers": {}}
    for alpha in PUBLISHED_BEST_KPA:
        out["L3 curvature fit"][alpha] = tables.curvature_fit_pressure_kpa(Design(alpha), 260.0)
        out["L4 rod + suckers"][alpha] = wrap.wrap_pressure_kpa(Design(alpha), 260.0)[0]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarser reference, fewer runs")
    ap.add_argument("--no-sensitivity", action="store_true")
    a = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    hs = [0.3, 0.2, 0.1] if a.quick else [0.3, 0.2, 0.1, 0.05]
    h_ref = 0.05 if a.quick else 0.035
    print(f"reference: level 2 at h = {h_ref} R_o ...", flush=True)
    curves, rows = level2_rows(hs, h_ref)
    ref = _l2_kappa_table(curves[h_ref])
    results: list[tuple[dict, np.ndarray]] = [(r, _l2_kappa_table(curves[r["h"]])) for r in rows]
    uncal = _l2_kappa_table(curves[0.05 if 0.05 in curves else h_ref], 1.0)
    d9 = Design(9.0)
    results.append(
        (
            {
                "level": "L1 beam",
                "res": "closed form",
                "seconds": _timeit(lambda: beam.bend(d9, 200.0)),
            },
            kappa_table(lambda d, p: beam.bend(d, p).kappa_avg),
        )
    )
    results.append(
        (
            {
                "level": "L3 tables",
                "res": f"dP=5 kPa, dK=0.125 (h={tables.load_table().h})",
                "seconds": _timeit(lambda: tables.bend(d9, 200.0)),
            },
            kappa_table(lambda d, p: tables.bend(d, p).kappa_avg),
        )
    )
    for n in (20, 60, 160):
        results.append(
            (
                {
                    "level": "L4 rod (free)",
                    "res": f"{n} segments",
                    "seconds": _timeit(lambda n=n: rod.free_shape(d9, 200.0, n)),
                },
                kappa_table(lambda d, p, n=n: _rod_kappa(d, p, n)),
            )
        )
    _elastica_rows(results, a.quick)
    wrap_pub = _published_wrap()
    sens = None
    if not a.no_sensitivity:
        print("sensitivity: mu +- 10 %, Jm 10..14 (level 2, h = 0.1) ...", flush=True)
        sens = sensitivity()
    _report(results, ref, h_ref, uncal, wrap_pub, sens)
    return 0


def _report(results, ref, h_ref, uncal, wrap_pub, sens) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    i200 = PRESSURES.index(200.0)
    ia3, ia13 = ALPHAS.index(3.0), ALPHAS.index(13.5)
    pub3, pub13 = PUBLISHED_200KPA_K2[3.0], PUBLISHED_200KPA_K2[13.5]
    print(
        f"\n{'level':17s} {'resolution':34s} {'s/eval':>9s} {'vs L2 fine':>11s} "
        f"{'vs paper a=3':>13s} {'a=13.5':>8s}"
    )
    fig, axes = plt.subplots(2, 2, figsize=(14, 10.5))
    ax, axp, axk, axf = axes.ravel()
    markers = {
        "L1 beam": "s",
        "L2 section FE": "o",
        "L3 tables": "D",
        "L4 rod (free)": "^",
        "PyElastica": "x",
        "PyElastica tuned": "P",
    }
    finest: dict[str, tuple[str, np.ndarray, float, float]] = {}
    table_rows = []
    for r, k in results:
        err = float(np.max(np.abs(k / ref - 1)))  # NaN (a run blew up) stays visible
        e3, e13 = k[ia3, i200] / pub3 - 1, k[ia13, i200] / pub13 - 1
        print(
            f"{r['level']:17s} {r['res']:34s} {r['seconds']:9.2e} {100 * err:10.2f}% "
            f"{100 * e3:+12.1f}% {100 * e13:+7.1f}%"
        )
        table_rows.append((r, err))
        if err < 1e-12:  # the reference itself: its cost as a line, not a point at zero error
            ax.axvline(r["seconds"], color="k", ls="--", lw=1)
            ax.text(
                r["seconds"] * 0.8,
                0.05,
                f"reference {r['res']}",
                rotation=90,
                fontsize=7,
                ha="right",
                transform=ax.get_xaxis_transform(),
            )
        else:
            ax.loglog(
                r["seconds"],
                max(err, 1e-6) if math.isfinite(err) else 1.0,
                markers[r["level"]],
                ms=8,
                label=f"{r['level']} {r['res']}",
            )
        finest[r["level"]] = (r["res"], k[:, i200], e3, e13)
    _equal_error(table_rows)
    ax.set_xlabel("seconds per evaluation")
    ax.set_ylabel(f"discretisation error: max |kappa_avg / level 2 (h={h_ref}) - 1|")
    ax.set_title(
        "(a) speed against discretisation error (K = 2, alpha 3-13.5, 100-250 kPa)", fontsize=9
    )
    ax.axvline(1e-3, color="grey", ls=":", lw=1)
    ax.text(
        1.1e-3,
        0.05,
        "1 ms (sim control step)",
        rotation=90,
        fontsize=8,
        transform=ax.get_xaxis_transform(),
    )
    ax.legend(fontsize=6)
    # (b) against the paper's published points
    labels, vals = [], []
    u3, u13 = uncal[ia3, i200] / pub3 - 1, uncal[ia13, i200] / pub13 - 1
    labels.append("L2 h=0.05, uncalibrated")
    vals.append((u3, u13))
    for level, (res, _, e3, e13) in finest.items():
        labels.append(f"{level} {res}"[:38])
        vals.append((e3, e13))
    for name, by_alpha in wrap_pub.items():
        labels.append(f"best pressure r=260: {name}")
        vals.append(tuple(by_alpha[a_] / PUBLISHED_BEST_KPA[a_] - 1 for a_ in PUBLISHED_BEST_KPA))
        for a_, p in by_alpha.items():
            print(
                f"best pressure, alpha {a_}, r = 260 mm: {name} {p:.1f} kPa vs published "
                f"{PUBLISHED_BEST_KPA[a_]:.0f} ({p - PUBLISHED_BEST_KPA[a_]:+.1f} kPa)"
            )
    y = np.arange(len(labels))
    v = 100 * np.array(vals)
    axp.barh(y - 0.2, v[:, 0], 0.4, label="curvature: alpha 3 / best pressure: alpha 4.5")
    axp.barh(y + 0.2, v[:, 1], 0.4, label="curvature: alpha 13.5 / best pressure: alpha 9")
    axp.set_yticks(y, labels, fontsize=7)
    axp.axvline(0, color="k", lw=0.8)
    axp.set_xlabel("error against the paper's published points (%)")
    axp.set_title(
        "(b) against the paper's published points (200 kPa curvatures: the one\n"
        "calibration gain was fitted to these two; best pressures on the 1/260 surface)",
        fontsize=9,
    )
    axp.legend(fontsize=7)
    if sens is not None:
        for alpha, (k3, lo, hi) in sens["kappa"].items():
            axk.plot(SENS_P, k3, label=f"alpha {alpha:g} (level 3)")
            axk.fill_between(SENS_P, lo, hi, alpha=0.25)
            i150, i200s = list(SENS_P).index(150.0), list(SENS_P).index(200.0)
            print(
                f"sensitivity alpha {alpha}: kappa_avg(200) {k3[i200s]:.4f} /mm, band "
                f"{lo[i200s]:.4f}-{hi[i200s]:.4f} ({100 * (lo[i200s] / k3[i200s] - 1):+.0f} / "
                f"{100 * (hi[i200s] / k3[i200s] - 1):+.0f} %); kappa(200)/kappa(150) = "
                f"{k3[i200s] / k3[i150]:.2f}"
            )
        axk.set_xlabel("pressure (kPa)")
        axk.set_ylabel("average curvature (1/mm)")
        axk.set_title("(c) sensitivity: mu +-10 %, Jm 10-14 (band)", fontsize=9)
        axk.legend(fontsize=7)
        for alpha, (fp, nom, lo, hi) in sens["force"].items():
            axf.plot(fp, nom, label=f"alpha {alpha:g}")
            axf.fill_between(fp, lo, hi, alpha=0.25)
            print(
                f"sensitivity alpha {alpha}: tip force at 200 kPa, d = 30 mm: {nom[-1]:.3f} N, "
                f"band {lo[-1]:.3f}-{hi[-1]:.3f} N ({100 * (lo[-1] / nom[-1] - 1):+.0f} / "
                f"{100 * (hi[-1] / nom[-1] - 1):+.0f} %)"
            )
        if sens["locked"]:
            print(
                f"  variants locked before some pressure (Jm, mu factor, P): "
                f"{sorted(set(sens['locked']))[:6]} ..."
            )
        axf.set_xlabel("pressure (kPa)")
        axf.set_ylabel("tip force at d = 30 mm (N)")
        axf.set_title("(d) sensitivity of the tip force: mu +-10 %, Jm 10-14 (band)", fontsize=9)
        axf.legend(fontsize=7)
    fig.tight_layout()
    out = OUT / "model_speed_accuracy.png"
    fig.savefig(out, dpi=110)
    print(f"\nwrote {out}")


def _equal_error(rows: list[tuple[dict, float]]) -> None:
    """PyElastica's time against our cheapest real-time level that is at least as accurate."""
    ours = [(r, e) for r, e in rows if r["level"] in ("L3 tables", "L4 rod (free)")]
    for r, e in rows:
        if not r["level"].startswith("PyElastica") or not math.isfinite(e):
            continue
        good = [(o["seconds"], o) for o, eo in ours if eo <= e]
        if not good:
            print(f"  {r['level']} {r['res']}: none of levels 3/4 reaches {100 * e:.2f} %")
            continue
        sec, o = min(good, key=lambda x: x[0])
        print(
            f"  equal error: {r['level']} {r['res']} ({100 * e:.2f} %, {r['seconds']:.3g} s) "
            f"vs {o['level']} {o['res']} ({o['seconds']:.2g} s): {r['seconds'] / sec:.0f}x"
        )


if __name__ == "__main__":
    raise SystemExit(main())
