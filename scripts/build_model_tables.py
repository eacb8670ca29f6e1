#!/usr/bin/env python3
"""Regenerate the level-3 tables (octogripper_ros/model/data/*.npz) from levels 2 and 4.

section_tables.npz (default):
Runs the finite-strain section FE (level 2) on the table mesh for a grid of chamber placements K
and pressures (Mold Star 30 Gent, chamber fraction 0.05, beta 120 deg), each up to the pressure
where Gent locking ends the model's range, and refits the one calibration constant
(calibration.CURVATURE_GAIN) to the two published 200 kPa curvatures. Exits 1 if the literal in
calibration.py is stale. Takes several minutes on two cores.

wrap_tables.npz (--wrap): the level-4 wrap pressure (wrap.wrap_pressure_kpa: the arm with its
suckers on a round object) over a grid of taper angles and object radii, for the task's
object_radius_mm (wrap_estimates.wrap_table_pressure_kpa interpolates it). About five minutes
on two cores.

pulloff_tables.npz (--pulloff): the level-4 flat pull-off (pulloff.pull_off: the arm's suckers
sealed on a flat smooth surface at -80 kPa, peeled off at the base) over a grid of taper angles,
for the simulated board's hold (pulloff_table.flat_pull_off_n interpolates it).

    nice -n 19 python scripts/build_model_tables.py [--h 0.05] [--jobs 2] [--wrap | --pulloff]
"""

from __future__ import annotations

import argparse
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from octogripper_ros.model import calibration
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.section_fe import solve_section
from octogripper_ros.model.shape import bend_from_section
from octogripper_ros.model.table_data import FIELDS, TABLE_FILE
from octogripper_ros.model.wrap_estimates import WRAP_TABLE_FILE

K_GRID = np.round(np.arange(1.75, 3.0001, 0.125), 4)
P_GRID = np.arange(0.0, 300.0001, 5.0)
OUT = Path(__file__).resolve().parents[1] / "octogripper_ros" / "model" / "data"


def section_row(args: tuple[float, float]) -> tuple[float, dict, float]:
    """Level 2 along P_GRID for one K at mesh h (a pool worker): K, each field's curve up to
    Gent locking, and the seconds it took."""
    K, h = args
    t0 = time.perf_counter()
    r = solve_section(P_GRID, K=K, h=h, truncate=True)
    return K, {f: getattr(r, f) for f in FIELDS}, time.perf_counter() - t0


WRAP_ALPHAS = np.round(np.arange(0.0, 21.01, 1.5), 4)
WRAP_RADII = np.round(np.geomspace(15.0, 10000.0, 21), 3)


def wrap_row(args: tuple[float, float]) -> tuple[float, float, tuple[float, float, float, int]]:
    from octogripper_ros.model import wrap
    from octogripper_ros.model.errors import ModelError

    alpha, r = args
    try:
        p, path = wrap.wrap_pressure_kpa(Design(alpha), r)
        _, top = path.best()
        return alpha, r, (p, p, p, top)
    except ModelError:
        return alpha, r, (np.nan, np.nan, np.nan, 0)


def build_wrap(a: argparse.Namespace) -> int:
    from octogripper_ros.model import wrap

    jobs = [(float(al), float(r)) for al in WRAP_ALPHAS for r in WRAP_RADII]
    t0 = time.perf_counter()
    with Pool(a.jobs) as pool:
        res = {(al, r): v for al, r, v in pool.map(wrap_row, jobs, chunksize=1)}
    shape = (len(WRAP_ALPHAS), len(WRAP_RADII))
    best, lo, hi, top = (np.zeros(shape) for _ in range(4))
    for i, al in enumerate(WRAP_ALPHAS):
        for j, r in enumerate(WRAP_RADII):
            best[i, j], lo[i, j], hi[i, j], top[i, j] = res[(float(al), float(r))]
        row = " ".join("  -  " if np.isnan(b) else f"{b:5.1f}" for b in best[i])
        print(f"alpha {al:4.1f}: {row}")
    out = a.out.parent / WRAP_TABLE_FILE
    np.savez_compressed(
        out,
        alpha=WRAP_ALPHAS,
        radius=WRAP_RADII,
        best=best,
        low=lo,
        high=hi,
        top=top,
        # numpy's stub types every **mapping against allow_pickle: bool as well
        **wrap.model_constants(),  # type: ignore[arg-type]
    )
    print(f"wrote {out} ({out.stat().st_size / 1024:.1f} KiB, {time.perf_counter() - t0:.0f} s)")
    return 0


PULLOFF_ALPHAS = np.round(np.arange(3.0, 13.51, 1.5), 4)  # the paper's study grid


def pulloff_row(alpha: float) -> tuple[float, float, str, float]:
    from octogripper_ros.model import pulloff
    from octogripper_ros.model.errors import ModelError

    t0 = time.perf_counter()
    try:
        r = pulloff.pull_off(Design(alpha))
    except ModelError as exc:
        return alpha, np.nan, f"no answer: {exc}", time.perf_counter() - t0
    return alpha, r.peak_n, r.peel, time.perf_counter() - t0


def build_pulloff(a: argparse.Namespace) -> int:
    from octogripper_ros.model import pulloff_table

    t0 = time.perf_counter()
    with Pool(a.jobs) as pool:
        rows = sorted(pool.map(pulloff_row, [float(x) for x in PULLOFF_ALPHAS], chunksize=1))
    for alpha, force, peel, sec in rows:
        print(f"alpha {alpha:4.1f}: {force:6.3f} N ({peel}, {sec:.0f} s)")
    out = a.out.parent / pulloff_table.PULLOFF_TABLE_FILE
    np.savez_compressed(
        out,
        alpha=PULLOFF_ALPHAS,
        force_n=np.array([r[1] for r in rows]),
        **pulloff_table.model_constants(),  # type: ignore[arg-type]
    )
    print(f"wrote {out} ({out.stat().st_size / 1024:.1f} KiB, {time.perf_counter() - t0:.0f} s)")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=calibration.TABLE_H)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=OUT / TABLE_FILE)
    ap.add_argument("--wrap", action="store_true", help="build wrap_tables.npz instead")
    ap.add_argument("--pulloff", action="store_true", help="build pulloff_tables.npz instead")
    a = ap.parse_args(argv)
    if a.wrap:
        return build_wrap(a)
    if a.pulloff:
        return build_pulloff(a)
    with Pool(a.jobs) as pool:
        results = pool.map(section_row, [(float(k), a.h) for k in K_GRID])
    nk, npr = len(K_GRID), len(P_GRID)
    table = {f: np.zeros((nk, npr)) for f in FIELDS}
    p_max = np.zeros(nk)
    for i, (K, rows, sec) in enumerate(sorted(results)):
        n = len(rows["g"])
        p_max[i] = P_GRID[n - 1]
        for f in FIELDS:
            table[f][i, :n] = rows[f]
            table[f][i, n:] = rows[f][-1]  # never read: bend() refuses P > p_max
        g200_k = np.interp(200, P_GRID, table["g"][i])
        print(f"K={K:5.3f}: valid to {p_max[i]:5.0f} kPa, g(200)={g200_k:.4f}  ({sec:.0f} s)")
    i2 = int(np.argmin(np.abs(K_GRID - 2.0)))
    g200 = float(np.interp(200.0, P_GRID, table["g"][i2]))
    lam200 = float(np.interp(200.0, P_GRID, table["lambda_inner"][i2]))
    predicted = {
        a_: bend_from_section(Design(a_), 200.0, g200, lam200, 1.0, 2).kappa_avg
        for a_ in calibration.PUBLISHED_200KPA_K2
    }
    gain = calibration.fit_gain(predicted)
    for a_, k in predicted.items():
        pub = calibration.PUBLISHED_200KPA_K2[a_]
        print(
            f"alpha={a_:4.1f}: uncalibrated {k:.4f} /mm, calibrated {gain * k:.4f}, "
            f"published {pub:.4f} ({100 * (gain * k / pub - 1):+.1f} %)"
        )
    print(f"CURVATURE_GAIN = {gain:.4f}")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        a.out,
        K=K_GRID,
        P=P_GRID,
        p_max=p_max,
        h=a.h,
        mu_kpa=195.0,
        jm=12.0,
        gain=gain,
        # numpy's stub types every **mapping against allow_pickle: bool as well
        **{f: table[f].astype(np.float32) for f in FIELDS},  # type: ignore[arg-type]
    )
    print(f"wrote {a.out} ({a.out.stat().st_size / 1024:.1f} KiB)")
    if abs(gain - calibration.CURVATURE_GAIN) > 5e-5:
        print(f"calibration.CURVATURE_GAIN is stale: set it to {gain:.4f}")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
