#!/usr/bin/env python3
"""PyElastica at its best on the loaded problems (bench only; requirements-bench.txt).

Per element count: tunes the time step (the largest multiple of the explicit estimate that
stays finite and agrees within 1 % with the run at the estimate) and then the damping (the
fastest to settle at that step, still within 1 %) on the force rig (alpha 9 deg, 200 kPa,
d = 30 mm, friction 0.5, weight on), then runs the rig for alpha 3, 9 and 13.5 deg and the
curved object (alpha 4.5 and 9 deg) with the tuned settings, beside level 4 on the same
problems: force and best pressure, time, error against level 4 and (best pressures) against the
paper. Writes bench/out/model_peer_loaded.json, which bench/model_speed_accuracy.py charts.
Numba compiles PyElastica first (minutes on a busy machine).

    nice -n 19 python bench/model_peer_loaded.py [--elements 25 50]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from _model_peer_loaded import CONVERGED, run_curved, run_rig  # noqa: E402

from octogripper_ros.model import force, wrap  # noqa: E402
from octogripper_ros.model.geometry import Design  # noqa: E402

OUT = ROOT / "bench" / "out"
DT_FACTORS = (2.0, 3.0, 4.0, 6.0)
NU_FACTORS = (2.0, 8.0)
PUBLISHED_BEST_KPA = {4.5: 130.0, 9.0: 170.0}


def tune(n: int) -> dict:
    d9 = Design(9.0)
    ref = run_rig(d9, n, 4.0, 1.0)
    print(
        f"  {n} el.: careful run (dt 1x, nu 4 w1): {ref.value:.3f} N, {ref.cpu_s:.1f} s",
        flush=True,
    )
    best_dt, best = 1.0, ref
    for f in DT_FACTORS:
        r = run_rig(d9, n, 4.0, f)
        ok = r.finite and abs(r.value / ref.value - 1) < CONVERGED
        print(
            f"  {n} el.: dt {f:g}x: {r.value:.3f} N, {r.cpu_s:.1f} s {'ok' if ok else 'REJECTED'}",
            flush=True,
        )
        if not ok:
            break
        best_dt, best = f, r
    best_nu = 4.0
    for nu in NU_FACTORS:
        r = run_rig(d9, n, nu, best_dt)
        ok = r.finite and abs(r.value / ref.value - 1) < CONVERGED
        print(
            f"  {n} el.: nu {nu:g} w1 at dt {best_dt:g}x: {r.value:.3f} N, {r.cpu_s:.1f} s "
            f"{'ok' if ok else 'REJECTED'}",
            flush=True,
        )
        if ok and r.cpu_s < best.cpu_s:
            best_nu, best = nu, r
    return {"elements": n, "dt_factor": best_dt, "nu_factor": best_nu, "careful_n": ref.value}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elements", type=int, nargs="+", default=[25, 50])
    ap.add_argument("--skip-rig", action="store_true", help="the curved object only")
    a = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    out: dict = {"rig": [], "curved": [], "tuning": []}
    level4 = {}
    for alpha in (3.0, 9.0, 13.5):
        t0 = time.perf_counter()
        f4 = force.tip_force(Design(alpha), [200.0], 30.0)[-1].force_n
        level4[alpha] = (f4, time.perf_counter() - t0)
    path = OUT / "model_peer_loaded.json"
    if a.skip_rig and path.is_file():  # keep the rig's tuned runs, add the object
        out = json.loads(path.read_text())
        out["curved"] = []
    for n in a.elements:
        if a.skip_rig:
            t = next(t for t in out["tuning"] if t["elements"] == n)
            print(f"  {n} el.: the rig's tuning: dt {t['dt_factor']:g}x, nu {t['nu_factor']:g} w1")
        else:
            t = tune(n)
            out["tuning"].append(t)
        for alpha in () if a.skip_rig else (3.0, 9.0, 13.5):
            r = run_rig(Design(alpha), n, t["nu_factor"], t["dt_factor"])
            f4, s4 = level4[alpha]
            out["rig"].append(
                {
                    "elements": n,
                    "alpha": alpha,
                    "force_n": r.value,
                    "seconds": r.cpu_s,
                    "sim_s": r.sim_s,
                    "level4_n": f4,
                    "level4_s": s4,
                }
            )
            (OUT / "model_peer_loaded.json").write_text(json.dumps(out, indent=1))
            print(
                f"  rig {n} el. alpha {alpha:g}: {r.value:.3f} N ({r.cpu_s:.1f} s) vs level 4 "
                f"{f4:.3f} N ({s4:.1f} s): {100 * (r.value / f4 - 1):+.1f} %",
                flush=True,
            )
        for alpha in (4.5, 9.0):
            r = run_curved(Design(alpha), n, t["nu_factor"], t["dt_factor"])
            t0 = time.perf_counter()
            p4 = wrap.wrap_path(Design(alpha), 260.0).best_kpa
            s4 = time.perf_counter() - t0
            out["curved"].append(
                {
                    "elements": n,
                    "alpha": alpha,
                    "best_kpa": r.value,
                    "seconds": r.cpu_s,
                    "level4_kpa": p4,
                    "level4_s": s4,
                    "published_kpa": PUBLISHED_BEST_KPA[alpha],
                }
            )
            (OUT / "model_peer_loaded.json").write_text(json.dumps(out, indent=1))
            pub = PUBLISHED_BEST_KPA[alpha]
            err = "no answer" if not math.isfinite(r.value) else f"{r.value - pub:+.1f} kPa"
            print(
                f"  curved {n} el. alpha {alpha:g}: best {r.value:g} kPa ({r.cpu_s:.1f} s) vs "
                f"level 4 {p4:g} ({s4:.1f} s), published {pub:g}: {err}",
                flush=True,
            )
        (OUT / "model_peer_loaded.json").write_text(json.dumps(out, indent=1))
    print(f"wrote {OUT / 'model_peer_loaded.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
