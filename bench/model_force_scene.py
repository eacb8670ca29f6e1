#!/usr/bin/env python3
"""The tip-force scene as the paper ran it (bench only): every taper angle 3-13.5 deg at every
surface distance d = 10-40 mm, 0-200 kPa, level 4 (model.force), under both readings of d.

For each reading (the inner line parallel to the surface, the default; the axis parallel,
d from the base skin) prints, per d, the force on the surface at 50/100/150/200 kPa per alpha
with the contact that carries it (t = tip cap, b = body laid on the surface), the pressure at
which the arm first reaches the surface; then what the arm's weight changes (the default
reading with gravity off) and the time per loading path. Writes bench/out/model_force_s11.png
(force vs pressure, a row per reading, a panel per d, a curve per alpha: the paper's Fig. S11
layout; the same chart as ``octogripper-model map --force-out``). A few minutes.

    nice -n 19 python bench/model_force_scene.py
"""

from __future__ import annotations

import os
import sys
import time
from itertools import pairwise
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # small dense solves: steadier timings

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from octogripper_ros.model import charts, force  # noqa: E402
from octogripper_ros.model.geometry import Design  # noqa: E402

SHOW_KPA = (50.0, 100.0, 150.0, 200.0)


def _table(grid: charts.ForceGrid) -> None:
    for d in force.DISTANCES_MM:
        print(f"\nd = {d:g} mm")
        head = " ".join(f"{p:>12.0f}" for p in SHOW_KPA)
        print(f"{'alpha':>6s} {'base R':>7s} {'touches':>8s} {head}   (kPa)")
        for a in charts.ALPHAS:
            res = grid[(float(a), d)]
            by_p = {r.pressure_kpa: r for r in res}
            first = next((r.pressure_kpa for r in res if r.force_n > 0), float("nan"))
            cells = []
            for p in SHOW_KPA:
                r = by_p[p]
                tag = {"tip": "t", "body": "b", "none": "-"}[r.carried_by]
                cells.append(f"{r.force_n:7.3f} {tag}{100 * r.tip_share:3.0f}%")
            print(
                f"{a:6.1f} {Design(float(a)).base_radius_mm:7.1f} {first:6.0f}kPa "
                + " ".join(f"{c:>12s}" for c in cells)
            )
    at30 = [grid[(float(a), 30.0)][-1].force_n for a in charts.ALPHAS]
    rising = all(b > a for a, b in pairwise(at30))
    print(
        f"\nat d = 30 mm, 200 kPa: {at30[0]:.3f} N (3 deg) .. {at30[-1]:.3f} N (13.5 deg); "
        f"rises with alpha at every step: {rising}"
    )
    body = sorted({(a, d) for (a, d), res in grid.items() if res[-1].carried_by == "body"})
    print(f"the body carries most of it at 200 kPa for (alpha, d): {body}")


def main() -> int:
    out = ROOT / "bench" / "out"
    out.mkdir(parents=True, exist_ok=True)
    rows, secs = {}, []
    for mount in force.MOUNTS:
        t0 = time.perf_counter()
        rows[mount] = charts.force_grid(mount=mount)
        secs.append((time.perf_counter() - t0) / len(rows[mount]))
        print(f"\n== d from the arm's {force.mount_line(mount)} ({mount}); weight on")
        _table(rows[mount])
    weightless = charts.force_grid(mount="inner_line", gravity=False)
    print("\n== what the arm's weight changes (inner_line reading, 200 kPa): with / without")
    for d in force.DISTANCES_MM:
        cells = []
        for a in charts.ALPHAS:
            w = rows["inner_line"][(float(a), d)][-1].force_n
            n = weightless[(float(a), d)][-1].force_n
            cells.append(f"{a:g}: {w:.3f}/{n:.3f} ({100 * (w / n - 1) if n else 0:+.0f}%)")
        print(f"d = {d:g} mm  " + "  ".join(cells))
    weight = {float(a): float(force.arm_weight_n(Design(float(a)))) for a in charts.ALPHAS}
    print("arm weight (N): " + ", ".join(f"{a:g} deg {w:.3f}" for a, w in weight.items()))
    print(f"{min(secs):.2f}-{max(secs):.2f} s per loading path (0-200 kPa, 10 kPa steps)")
    png = out / "model_force_s11.png"
    charts.plot_fig_s11(rows, png)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
