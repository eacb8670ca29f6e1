#!/usr/bin/env python3
"""The tip-force scene as the paper ran it (bench only): every taper angle 3-13.5 deg at every
surface distance d = 10-40 mm, 0-200 kPa, level 4 (model.force).

Prints, for each d, the force on the surface at 50/100/150/200 kPa per alpha with the contact
that carries it (t = tip cap, b = body laid on the surface), the pressure at which the arm
first reaches the surface, and the time per loading path; writes bench/out/model_force_s11.png
(force vs pressure, a panel per d, a curve per alpha: the paper's Fig. S11 layout; the same
chart as ``octogripper-model map --force-out``). Takes about a minute.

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


def main() -> int:
    out = ROOT / "bench" / "out"
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    grid = charts.force_grid()
    sec = (time.perf_counter() - t0) / len(grid)
    print(
        "force on the surface (N), what carries most of it (t tip cap, b body) and the tip "
        "cap's share; d from the base's sucker-side skin, friction 0.5"
    )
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
    print(f"{sec:.2f} s per loading path (0-200 kPa, 10 kPa steps)")
    png = out / "model_force_s11.png"
    charts.plot_fig_s11(grid, png)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
