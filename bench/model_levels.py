#!/usr/bin/env python3
"""The level cards of model.levels, measured (bench only): each candidate level's worst error
against its need's reference and its cost per evaluation, plus level 3's interpolation error
between its grid points.

* Level 3 between its grid points: level 2 on the tables' own mesh (h = 0.05 R_o) along every
  mid-K row (K halfway between table rows) and two table rows, at the table's pressures and
  halfway between them; the bilinear look-up against it, for the curvature g, the chamber gas
  volume and the bending stiffness. (At the grid points the table is level 2 itself.)
* Level 1's gas volume (end-cap stretch only) against the tables (level 2 at grid points).
* Sucker contact count: the rigid level-3 estimate's best pressure against level 4's.
* Wrap pressure: the curvature fit and the wrap table (off its grid) against level 4 direct.
* Costs: one evaluation of each, timed on this machine.

Prints a fresh card next to the stated one (model.levels.CARDS) and exits 1 if a stated error
is off by more than a quarter (or 0.5 unit) or a cost by more than 5x. Writes
bench/out/model_levels.json. About 15 minutes on two cores; --quick skips the level-2 rows.

    nice -n 19 python bench/model_levels.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from multiprocessing import Pool
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from _timing import seconds_per_call  # noqa: E402

from octogripper_ros.model import (  # noqa: E402
    beam,
    levels,
    tables,
    wrap,
    wrap_estimates,
)
from octogripper_ros.model.calibration import TABLE_H  # noqa: E402
from octogripper_ros.model.errors import ModelError  # noqa: E402
from octogripper_ros.model.geometry import Design  # noqa: E402
from octogripper_ros.model.section_fe import solve_section  # noqa: E402
from octogripper_ros.model.table_data import load_table, section_raw  # noqa: E402
from octogripper_ros.sim.contact_geometry import rigid_touch_table  # noqa: E402

OUT = ROOT / "bench" / "out"
INTERP_FIELDS = ("g", "cavity_volume_ratio", "bending_stiffness")
CASES_ALPHA = (3.0, 4.5, 9.0, 13.5)
CASES_R = (40.0, 100.0, 260.0, 1000.0)


def _l2_row(K: float) -> tuple[float, dict[str, list[float]]]:
    t = load_table()
    p = np.arange(2.5, t.p_end + 1e-9, 2.5)  # the table's pressures and the midpoints
    r = solve_section(p, K=K, h=t.h, truncate=True)
    return K, {"P": list(r.pressure_kpa), **{f: list(getattr(r, f)) for f in INTERP_FIELDS}}


def interpolation_error(jobs: int) -> dict:
    """Worst relative error of the bilinear look-up against level 2 at the same mesh."""
    t = load_table()
    mids = [float(k) for k in 0.5 * (t.K[1:] + t.K[:-1])]
    rows = [1.875, 2.0, *mids]
    with Pool(jobs) as pool:
        res = dict(pool.map(_l2_row, rows))
    nowhere = (math.nan, math.nan)  # (K, P) of the worst point, once one is seen
    worst = {f: (0.0, nowhere) for f in INTERP_FIELDS}
    for K, row in res.items():
        d = Design(9.0, K=K)
        top = tables.max_pressure_kpa(d)
        for i, p in enumerate(row["P"]):
            if p > top or p < 20.0:  # below 20 kPa g is ~0: relative errors are meaningless
                continue
            s = section_raw(K, p)
            for f in INTERP_FIELDS:
                e = abs(s[f] / row[f][i] - 1.0)
                if e > worst[f][0]:
                    worst[f] = (e, (K, p))
    for f, (e, at) in worst.items():
        print(f"  level 3 {f:20s}: worst {100 * e:.2f} % at K = {at[0]:.4f}, P = {at[1]:.1f} kPa")
    return {f: {"error_pct": 100 * e, "K": at[0], "P": at[1]} for f, (e, at) in worst.items()}


def beam_volume_error() -> float:
    d = Design(9.0)
    worst = 0.0
    for p in np.arange(50.0, 251.0, 25.0):
        v3 = tables.section_at(d, float(p))["cavity_volume_ratio"]
        v1 = float(beam.beam_section([float(p)], d).cavity_volume_ratio[0])
        worst = max(worst, abs(v1 / v3 - 1.0))
    return 100 * worst


def _count_case(args: tuple[float, float]) -> tuple[float, float, float | None, float | None]:
    a, r = args
    try:
        p4 = wrap.wrap_pressure_kpa(Design(a), r)[0]
    except ModelError:
        return a, r, None, None
    rigid = rigid_touch_table(a, 1.0 / r).best_kpa
    return a, r, p4, rigid


def count_and_wrap_errors(jobs: int) -> dict:
    cases = [(a, r) for a in CASES_ALPHA for r in CASES_R]
    with Pool(jobs) as pool:
        res = pool.map(_count_case, cases)
    rigid_err, fit_err = [], []
    for a, r, p4, rigid in res:
        if p4 is None or rigid is None:  # both or neither
            print(f"  alpha {a:4.1f} r {r:6.0f}: level 4 cannot hold it")
            continue
        try:
            fit = wrap_estimates.curvature_fit_pressure_kpa(Design(a), r)
        except ModelError:
            fit = math.nan
        rigid_err.append(abs(rigid - p4))
        if math.isfinite(fit):
            fit_err.append(abs(fit - p4))
        print(
            f"  alpha {a:4.1f} r {r:6.0f}: level 4 {p4:6.1f} kPa, rigid level 3 {rigid:6.1f}, "
            f"curvature fit {fit:6.1f}"
        )
    # the wrap table off its grid: halfway in alpha and in log r
    t = wrap_estimates.load_wrap_table()
    off = []
    for i in (1, 2, 5, 8):
        for j in (4, 7, 10, 13):
            a = float(0.5 * (t.alpha[i] + t.alpha[i + 1]))
            r = float(np.sqrt(t.radius[j] * t.radius[j + 1]))
            off.append((a, r))
    with Pool(jobs) as pool:
        direct = pool.map(_count_case, off)
    table_err = []
    for a, r, p4, _ in direct:
        try:
            p3 = wrap_estimates.wrap_table_pressure_kpa(Design(a), r)
        except ModelError:
            p3 = None
        if p4 is None or p3 is None:
            print(f"  wrap table alpha {a:5.2f} r {r:7.1f}: direct {p4}, table {p3}")
            if (p4 is None) != (p3 is None):
                table_err.append(math.inf)
            continue
        table_err.append(abs(p3 - p4))
        print(f"  wrap table alpha {a:5.2f} r {r:7.1f}: direct {p4:6.1f}, table {p3:6.1f}")
    return {
        "rigid_kpa": max(rigid_err),
        "fit_kpa": max(fit_err),
        "wrap_table_kpa": max(table_err),
        "wrap_table_kpa_median": float(np.median(table_err)),
    }


def costs() -> dict:
    d = Design(9.0)
    return {
        "beam": seconds_per_call(lambda: beam.beam_section([200.0], d), 0.3, 20000),
        "tables": seconds_per_call(lambda: tables.chamber_gas_volume_mm3(d, 200.0), 0.3, 20000),
        "section_fe": seconds_per_call(lambda: solve_section([0.0, 200.0], h=TABLE_H), 0.0, 20000),
        "rigid": seconds_per_call(
            lambda: rigid_touch_table.__wrapped__(9.0, 1 / 260.0), 0.0, 20000
        ),
        "rod_wrap": seconds_per_call(
            lambda: wrap._wrap_path.__wrapped__(d, 260.0, wrap.STEP_KPA), 0.0, 20000
        ),
        "fit": seconds_per_call(
            lambda: wrap_estimates.curvature_fit_pressure_kpa(d, 260.0), 0.3, 20000
        ),
        "wrap_table": seconds_per_call(
            lambda: wrap_estimates.wrap_table_pressure_kpa(d, 260.0), 0.3, 20000
        ),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the level-2 interpolation rows")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    out: dict = {}
    if not a.quick:
        print("level 3 between its grid points (level 2 at h = 0.05 along mid-K rows) ...")
        out["interpolation"] = interpolation_error(a.jobs)
    print("level 1 gas volume ...")
    out["beam_volume_pct"] = beam_volume_error()
    print(f"  level 1 gas volume: worst {out['beam_volume_pct']:.1f} % (50-250 kPa)")
    print("sucker contact count and wrap pressure against level 4 ...")
    out |= count_and_wrap_errors(a.jobs)
    print("costs ...")
    out["seconds"] = costs()
    (OUT / "model_levels.json").write_text(json.dumps(out, indent=1))
    measured = {
        ("gas_volume", "beam"): (out["beam_volume_pct"], out["seconds"]["beam"]),
        ("gas_volume", "tables"): (
            out.get("interpolation", {}).get("cavity_volume_ratio", {}).get("error_pct"),
            out["seconds"]["tables"],
        ),
        ("gas_volume", "section_fe"): (0.0, out["seconds"]["section_fe"]),
        ("sucker_contact_count", "rigid"): (out["rigid_kpa"], out["seconds"]["rigid"]),
        ("sucker_contact_count", "rod"): (0.0, out["seconds"]["rod_wrap"]),
        ("wrap_pressure", "fit"): (out["fit_kpa"], out["seconds"]["fit"]),
        ("wrap_pressure", "wrap_table"): (out["wrap_table_kpa"], out["seconds"]["wrap_table"]),
        ("wrap_pressure", "rod"): (0.0, out["seconds"]["rod_wrap"]),
    }
    stale = False
    print(
        f"\n{'need':22s} {'candidate':11s} {'stated error':>13s} {'measured':>9s} "
        f"{'stated s':>9s} {'measured':>9s}"
    )
    for (need, key), (err, sec) in measured.items():
        c = next(c for c in levels.CARDS[need].candidates if c.key == key)
        bad_err = err is not None and abs(err - c.error) > max(0.5, 0.25 * c.error)
        bad_sec = not c.seconds / 5 <= sec <= c.seconds * 5
        stale |= bad_err or bad_sec
        e = "   (skipped)" if err is None else f"{err:9.3g}"
        print(
            f"{need:22s} {key:11s} {c.error:13.3g} {e:>9s} {c.seconds:9.2g} {sec:9.2g}"
            f"{'  <- stale' if bad_err or bad_sec else ''}"
        )
    for card in levels.CARDS.values():
        print(f"  {levels.choose(card).describe()}")
    if stale:
        print("model.levels.CARDS is stale: update it from the measured column")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
