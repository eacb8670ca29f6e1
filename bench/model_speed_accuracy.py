#!/usr/bin/env python3
"""Speed against accuracy of every model level, with PyElastica beside (bench only).

Times each level at several resolutions on the same designs (K = 2, alpha 3..13.5 deg,
100..250 kPa), takes the finest level-2 run as reference, prints the table and writes
bench/out/model_speed_accuracy.png: seconds per evaluation vs error (log-log) and the
average curvature at 200 kPa against the two published points. PyElastica (a Cosserat-rod
simulator, requirements-bench.txt) is given our level-2 curvature and stiffness as its rest
curvature and bending stiffness and run to steady state: the peer our real-time levels must
beat. Without it installed that row is skipped with a note. Takes several minutes.

    python bench/model_speed_accuracy.py [--quick]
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

from octogripper_ros.model import beam, rod, tables  # noqa: E402
from octogripper_ros.model.calibration import CURVATURE_GAIN, PUBLISHED_200KPA_K2  # noqa: E402
from octogripper_ros.model.geometry import Design  # noqa: E402
from octogripper_ros.model.section_fe import solve_section  # noqa: E402
from octogripper_ros.model.shape import bend_from_section  # noqa: E402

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


def elastica_kappa(design: Design, p: float, n_elem: int, dt_factor: float = 1.0):
    """Steady-state average curvature of a PyElastica rod given our level-2 law (s, kappa)."""
    import elastica as ea  # lazy: bench-only dependency

    s = tables.section_at(design, p)
    L = design.length_mm * 1e-3
    z_el = design.length_mm * (1 - (np.arange(n_elem) + 0.5) / n_elem)  # base -> tip
    r_el = design.r_o(z_el) * 1e-3
    mu = design.material.mu_kpa * 1e3
    e_eff = mu * s["bending_stiffness"] / (math.pi / 4)  # so that E I = mu s R^4

    class Sim(ea.BaseSystemCollection, ea.Constraints, ea.Damping):
        pass

    sim = Sim()
    arm = ea.CosseratRod.straight_rod(
        n_elem,
        np.zeros(3),
        np.array([1.0, 0, 0]),
        np.array([0, 0, 1.0]),
        L,
        r_el,
        1100.0,
        youngs_modulus=e_eff,
        shear_modulus=e_eff / 3,
    )
    z_v = design.length_mm * (1 - np.arange(1, n_elem) / n_elem)
    k_rest = -CURVATURE_GAIN * s["g"] * s["lambda_inner"] / (design.r_o(z_v) * 1e-3)
    sim.append(arm)
    sim.constrain(arm).using(
        ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,)
    )
    dx = L / n_elem
    # explicit stability: axial waves limit the step at coarse resolution (dt ~ dx), bending
    # waves at fine resolution (dt ~ dx^2 / r); dt_factor = 1 sits just inside both
    dt = dt_factor * 0.5 * min(dx, dx * dx / float(r_el.min())) * math.sqrt(1100.0 / e_eff)
    sim.dampen(arm).using(ea.AnalyticalLinearDamper, uniform_damping_constant=20.0, time_step=dt)
    sim.finalize()
    # quasi-static loading: the rest curvature is raised in stages (released all at once, a
    # fine rod whips into kinks and settles in a wrong state), heavily damped, 1 s in all
    stages = (0.15, 0.15, 0.15, 0.55)  # seconds per stage; the last one settles
    stepper, t_now = ea.PositionVerlet(), 0.0
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        for i, t_stage in enumerate(stages, start=1):
            arm.rest_kappa[1, :] = k_rest * i / len(stages)
            t_now = ea.integrate(
                stepper, sim, t_stage, int(t_stage / dt), restart_time=t_now, progress_bar=False
            )
    sec = time.perf_counter() - t0
    k = arm.kappa[1] * 1e-3  # converged discrete curvature at the Voronoi nodes, 1/mm
    if not np.all(np.isfinite(arm.position_collection)) or not np.all(np.isfinite(k)):
        return math.nan, sec
    # the inner line turns at the same rate per reference length, stretched by lambda_in
    return avg_from_discrete(design, z_v, np.abs(k) / s["lambda_inner"]), sec


def avg_from_discrete(design: Design, z_nodes: np.ndarray, k_nodes: np.ndarray) -> float:
    """The seed's 40-segment average from a discrete curvature field (interpolated at the
    segment mid-points): a polyline of a few elements cannot be circle-fitted fairly."""
    z_mid = (np.arange(40) + 0.5) * design.length_mm / 40
    order = np.argsort(z_nodes)
    return float(np.mean(np.interp(z_mid, z_nodes[order], k_nodes[order])))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="coarser reference, fewer runs")
    a = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    hs = [0.3, 0.2, 0.1] if a.quick else [0.3, 0.2, 0.1, 0.05]
    h_ref = 0.05 if a.quick else 0.035
    print(f"reference: level 2 at h = {h_ref} R_o ...", flush=True)
    curves, rows = level2_rows(hs, h_ref)
    ref_curve = curves[h_ref]
    ref = np.array(
        [[_kappa_l2(ref_curve, Design(al), i) for i in range(len(PRESSURES))] for al in ALPHAS]
    )
    results: list[tuple[dict, np.ndarray]] = []
    for r in rows:
        c = curves[r["h"]]
        k = np.array(
            [[_kappa_l2(c, Design(al), i) for i in range(len(PRESSURES))] for al in ALPHAS]
        )
        results.append((r, k))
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
    try:
        import elastica  # noqa: F401

        have_elastica = True
    except ImportError:
        have_elastica = False
        print(
            "note: PyElastica not installed (pip install -r requirements-bench.txt): "
            "skipping its row"
        )
    if have_elastica:
        for n in (25, 50, 100):
            ks, secs = [], []
            for al in ALPHAS:
                row = []
                for p in PRESSURES:
                    k, sec = elastica_kappa(Design(al), p, n)
                    row.append(k)
                    secs.append(sec)
                ks.append(row)
            results.append(
                (
                    {
                        "level": "PyElastica",
                        "res": f"{n} elements",
                        "seconds": float(np.median(secs)),
                    },
                    np.array(ks),
                )
            )
        # an explicit integrator past its stable step: same arm, 25 elements, 3x the step
        k_ok = tables.bend(Design(4.5), 250.0).kappa_avg
        for fac in (1.5, 3.0):
            k_bad, _ = elastica_kappa(Design(4.5), 250.0, 25, dt_factor=fac)
            verdict = (
                "blew up (non-finite)"
                if not math.isfinite(k_bad)
                else f"no NaN but silently wrong by {100 * (k_bad / k_ok - 1):+.0f} %"
            )
            print(
                f"note: PyElastica, alpha 4.5 at 250 kPa, 25 elements, {fac}x the stable "
                f"step: kappa_avg {k_bad:.4f} vs {k_ok:.4f}: {verdict}"
            )
    _report(results, ref, h_ref)
    return 0


def _rod_kappa(d: Design, p: float, n: int) -> float:
    xy = rod.free_shape(d, p, n)
    th = np.unwrap(np.arctan2(*np.diff(xy, axis=0).T[::-1]))
    ell = np.hypot(*np.diff(xy, axis=0).T)
    k = np.diff(th) / (0.5 * (ell[1:] + ell[:-1]))  # turning per deformed length at joints
    z_j = d.length_mm * (1 - np.arange(1, n) / n)
    return avg_from_discrete(d, z_j, k)


def _report(results: list[tuple[dict, np.ndarray]], ref: np.ndarray, h_ref: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    i200 = PRESSURES.index(200.0)
    print(
        f"\n{'level':16s} {'resolution':34s} {'s/eval':>10s} {'max err':>9s} "
        f"{'a=3 (0.0282)':>13s} {'a=13.5 (0.0134)':>16s}"
    )
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 5))
    markers = {
        "L1 beam": "s",
        "L2 section FE": "o",
        "L3 tables": "D",
        "L4 rod (free)": "^",
        "PyElastica": "x",
    }
    finest: dict[str, tuple[str, np.ndarray]] = {}
    for r, k in results:
        err = float(np.max(np.abs(k / ref - 1)))  # NaN (a run blew up) stays visible
        err_plot = max(err, 1e-6) if math.isfinite(err) else 1.0
        k3, k13 = k[ALPHAS.index(3.0), i200], k[ALPHAS.index(13.5), i200]
        print(
            f"{r['level']:16s} {r['res']:34s} {r['seconds']:10.2e} {100 * err:8.2f}% "
            f"{k3:13.4f} {k13:16.4f}"
        )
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
                r["seconds"], err_plot, markers[r["level"]], ms=8, label=f"{r['level']} {r['res']}"
            )
        finest[r["level"]] = (r["res"], k[:, i200])  # rows run coarse -> fine per level
    for level, (res, k200) in finest.items():
        ax2.plot(ALPHAS, k200, markers[level] + "-", ms=6, lw=0.8, label=f"{level} {res}")
    ax2.plot(
        list(PUBLISHED_200KPA_K2),
        list(PUBLISHED_200KPA_K2.values()),
        "r*",
        ms=14,
        label="published (seed FE/experiment)",
    )
    ax.set_xlabel("seconds per evaluation")
    ax.set_ylabel(f"max relative error of kappa_avg vs level 2 at h={h_ref}")
    ax.set_title("speed against accuracy (K = 2, alpha 3-13.5, 100-250 kPa)")
    ax.set_xscale("log")
    ax.set_yscale("log")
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
    ax2.set_xlabel("taper angle alpha (deg)")
    ax2.set_ylabel("average curvature at 200 kPa (1/mm)")
    ax2.set_yscale("log")
    ax2.set_ylim(1e-3, 0.08)
    ax2.set_title("the two published points")
    ax2.legend(fontsize=6)
    fig.tight_layout()
    out = OUT / "model_speed_accuracy.png"
    fig.savefig(out, dpi=110)
    print(f"\nwrote {out}")


if __name__ == "__main__":
    raise SystemExit(main())
