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
import math
import os
import sys
import time
from functools import partial
from pathlib import Path

# small dense solves (the rod) run faster single-threaded, and timings are steadier
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _model_peer import avg_from_discrete, elastica_rows  # noqa: E402
from _model_published import plot_headline, print_points, published_points  # noqa: E402
from _model_sensitivity import plot_sensitivity, sensitivity  # noqa: E402
from _timing import seconds_per_call  # noqa: E402

from octogripper_ros.model import beam, rod, tables  # noqa: E402
from octogripper_ros.model.calibration import CURVATURE_GAIN, PUBLISHED_200KPA_K2  # noqa: E402
from octogripper_ros.model.geometry import Design  # noqa: E402
from octogripper_ros.model.section_fe import solve_section  # noqa: E402
from octogripper_ros.model.shape import bend_from_section  # noqa: E402

ALPHAS = (3.0, 6.0, 9.0, 13.5)
PRESSURES = (100.0, 150.0, 200.0, 250.0)
OUT = ROOT / "bench" / "out"


def level2_rows(hs: list[float], h_ref: float) -> tuple[dict, list[dict]]:
    """Level 2 along the pressure path at each mesh; seconds per evaluation is a cold solve
    at 200 kPa (continuation from 0), except for the reference (its path time per pressure)."""
    rows, curves = [], {}
    for h in [*hs, h_ref]:
        t0 = time.process_time()
        curves[h] = solve_section(PRESSURES, h=h)
        t_path = time.process_time() - t0
        print(f"  level 2, h={h:g}: path {t_path:.1f} s", flush=True)
        if h == h_ref:
            sec = t_path / len(PRESSURES)
        else:
            t0 = time.process_time()
            solve_section([200.0], h=h)
            sec = time.process_time() - t0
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


def _rod_kappa(d: Design, p: float, n: int) -> float:
    xy = rod.free_shape(d, p, n)
    th = np.unwrap(np.arctan2(*np.diff(xy, axis=0).T[::-1]))
    ell = np.hypot(*np.diff(xy, axis=0).T)
    k = np.diff(th) / (0.5 * (ell[1:] + ell[:-1]))  # turning per deformed length at joints
    z_j = d.length_mm * (1 - np.arange(1, n) / n)
    return avg_from_discrete(d, z_j, k)


# --- sensitivity: mu +- 10 %, Jm 10..14 ------------------------------------------------------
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
                "seconds": seconds_per_call(lambda: beam.bend(d9, 200.0), 0.2, 10000),
            },
            kappa_table(lambda d, p: beam.bend(d, p).kappa_avg),
        )
    )
    results.append(
        (
            {
                "level": "L3 tables",
                "res": f"dP=5 kPa, dK=0.125 (h={tables.load_table().h})",
                "seconds": seconds_per_call(lambda: tables.bend(d9, 200.0), 0.2, 10000),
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
                    "seconds": seconds_per_call(partial(rod.free_shape, d9, 200.0, n), 0.2, 10000),
                },
                kappa_table(lambda d, p, n=n: _rod_kappa(d, p, n)),
            )
        )
    peers = elastica_rows(results, a.quick, ALPHAS, PRESSURES)
    i200 = PRESSURES.index(200.0)
    l2 = next(r for r in rows if r["h"] == (0.05 if 0.05 in curves else h_ref))
    l2_uncal = {al: float(uncal[ALPHAS.index(al), i200]) for al in PUBLISHED_200KPA_K2}
    print("published points (levels 3-4 on the paper's scenes) ...", flush=True)
    points = published_points(l2_uncal, l2["seconds"]) + peers
    sens = None
    if not a.no_sensitivity:
        print("sensitivity: mu +- 10 %, Jm 10..14 (level 2, h = 0.1) ...", flush=True)
        sens = sensitivity()
    _report(results, ref, h_ref, points, sens)
    return 0


def _report(results, ref, h_ref, points, sens) -> None:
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
    fig, axes = plt.subplots(2, 2, figsize=(15, 11.5))
    axh, ax, axk, axf = axes.ravel()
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
    ax.set_xlabel("CPU seconds per evaluation")
    ax.set_ylabel(f"discretisation error: max |kappa_avg / level 2 (h={h_ref}) - 1|")
    ax.set_title(
        "(b) speed against discretisation error (K = 2, alpha 3-13.5, 100-250 kPa):\n"
        "the model against itself (level 2 on a finer mesh), not against the arm",
        fontsize=9,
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
    print_points(points)
    plot_headline(axh, points)
    if sens is not None:
        plot_sensitivity(axk, axf, sens)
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
