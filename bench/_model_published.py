"""Every published number a model level answers, its error, and what one answer costs (bench
only): the points of the headline chart of bench/model_speed_accuracy.py.

Published ("Octopus Arm-Inspired Tapered Soft Actuators with Suckers for Improved Grasping"):
the two 200 kPa average curvatures (Fig. 3, K = 2), the best pressures on the 1/260 mm^-1
surface (Fig. 4D/E: 130 kPa for alpha 4.5 deg, 170 for 9, 250 for the cylindrical arm), the
flat smooth pull-off forces (Fig. 4A-C: 1.31 N, 6.59 N, cylindrical 5.61 N) and the curved
best pull-offs (1.85 N, 6.55 N). A point is a **calibration** point where the level was
fitted to that number (the one curvature gain, fitted to the two curvatures: every calibrated
level's curvature there is a fit residual), else a **prediction**. The sheet-task timeline and
the fill times are inputs of the simulated board (its profiles), not answers of a level.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

from _timing import seconds_per_call

from octogripper_ros.model import beam, pulloff, pulloff_table, rod, tables, wrap, wrap_estimates
from octogripper_ros.model.calibration import PUBLISHED_200KPA_K2
from octogripper_ros.model.geometry import Design

BEST_KPA = {(4.5, True): 130.0, (9.0, True): 170.0, (9.0, False): 250.0}
FLAT_N = {(4.5, True): 1.31, (9.0, True): 6.59, (9.0, False): 5.61}
CURVED_N = {4.5: 1.85, 9.0: 6.55}
R_CURVED = 260.0


@dataclass(frozen=True)
class Point:
    level: str
    quantity: str  # "curvature", "best pressure", "pull-off"
    what: str
    published: float
    model: float
    seconds: float
    calibration: bool

    @property
    def error_pct(self) -> float:
        return 100.0 * (self.model / self.published - 1.0)


def _arm(alpha: float, tapered: bool) -> str:
    return f"alpha {alpha:g}" if tapered else f"cylindrical (alpha {alpha:g})"


def _best(d: Design) -> float:
    return wrap.wrap_path(d, R_CURVED).best_kpa


def _flat(d: Design) -> float:
    return pulloff.pull_off(d).peak_n


def _curved(d: Design, p: float) -> float:
    return pulloff.pull_off(d, "curved", R_CURVED, p).peak_n


def _timed(fn: Callable[[], float]) -> tuple[float, float]:
    t0 = time.process_time()
    v = fn()
    return v, time.process_time() - t0


def curvature_points(level: str, kappa: Callable[[Design], float], sec: float, calibrated: bool):
    return [
        Point(
            level,
            "curvature",
            f"kappa_avg 200 kPa, alpha {a:g}",
            pub,
            kappa(Design(a)),
            sec,
            calibrated,
        )
        for a, pub in PUBLISHED_200KPA_K2.items()
    ]


def published_points(l2_uncal: dict[float, float], l2_sec: float) -> list[Point]:
    """Every level's answers to the published numbers (level 2's come from the caller, which
    already solved it: uncalibrated kappa_avg at 200 kPa per alpha, and its cost)."""
    pts: list[Point] = []
    d9 = Design(9.0)
    t1 = seconds_per_call(lambda: beam.bend(d9, 200.0), 0.2, 10000)
    pts += curvature_points("L1 beam", lambda d: beam.bend(d, 200.0).kappa_avg, t1, False)
    pts += [
        Point(
            "L2 section FE",
            "curvature",
            f"kappa_avg 200 kPa, alpha {a:g} (uncalibrated)",
            PUBLISHED_200KPA_K2[a],
            k,
            l2_sec,
            False,
        )
        for a, k in l2_uncal.items()
    ]
    t3 = seconds_per_call(lambda: tables.bend(d9, 200.0), 0.2, 10000)
    pts += curvature_points("L3 tables", lambda d: tables.bend(d, 200.0).kappa_avg, t3, True)
    t4 = seconds_per_call(lambda: rod.bend(d9, 200.0), 0.2, 200)
    pts += curvature_points("L4 rod", lambda d: rod.bend(d, 200.0).kappa_avg, t4, True)
    tf = seconds_per_call(
        lambda: wrap_estimates.curvature_fit_pressure_kpa(d9, R_CURVED), 0.2, 10000
    )
    tt = seconds_per_call(lambda: wrap_estimates.wrap_table_pressure_kpa(d9, R_CURVED), 0.2, 10000)
    for (a, tapered), pub in BEST_KPA.items():
        d = Design(a, tapered=tapered)
        arm = _arm(a, tapered)
        if tapered:
            fit = wrap_estimates.curvature_fit_pressure_kpa(d, R_CURVED)
            pts.append(Point("L3 curvature fit", "best pressure", arm, pub, fit, tf, False))
            tab = wrap_estimates.wrap_table_pressure_kpa(d, R_CURVED)
            pts.append(Point("L3 wrap table", "best pressure", arm, pub, tab, tt, False))
        w, sec = _timed(partial(_best, d))
        pts.append(Point("L4 rod + suckers", "best pressure", arm, pub, w, sec, False))
        print(f"  best pressure {arm}: level 4 {w:.1f} kPa vs {pub:g} ({sec:.1f} s)", flush=True)
    tp = seconds_per_call(lambda: pulloff_table.flat_pull_off_n(d9), 0.2, 10000)
    for (a, tapered), pub in FLAT_N.items():
        d = Design(a, tapered=tapered)
        arm = _arm(a, tapered)
        if tapered:
            v = pulloff_table.flat_pull_off_n(d)
            pts.append(Point("L3 pull-off table", "pull-off", f"flat, {arm}", pub, v, tp, False))
        r, sec = _timed(partial(_flat, d))
        pts.append(Point("L4 rod + suckers", "pull-off", f"flat, {arm}", pub, r, sec, False))
        print(f"  flat pull-off {arm}: level 4 {r:.2f} N vs {pub:g} ({sec:.1f} s)", flush=True)
    for a, pub in CURVED_N.items():
        d = Design(a)
        best = wrap.wrap_path(d, R_CURVED).best_kpa
        r, sec = _timed(partial(_curved, d, best))
        pts.append(
            Point("L4 rod + suckers", "pull-off", f"curved best, alpha {a:g}", pub, r, sec, False)
        )
        print(f"  curved pull-off alpha {a:g} at {best:g} kPa: {r:.2f} N vs {pub:g}", flush=True)
    return pts


def print_points(points: list[Point]) -> None:
    print(
        f"\n{'level':20s} {'answers':44s} {'model':>9s} {'paper':>8s} {'error':>8s} {'s/eval':>9s}"
    )
    for p in points:
        role = "calibration" if p.calibration else "prediction"
        print(
            f"{p.level:20s} {p.quantity + ': ' + p.what:44s} {p.model:9.4g} {p.published:8.4g} "
            f"{p.error_pct:+7.1f}% {p.seconds:9.2e}  {role}"
        )
    pred = [p for p in points if not p.calibration and math.isfinite(p.model)]
    by_level: dict[str, list[float]] = {}
    for p in pred:
        by_level.setdefault(p.level, []).append(abs(p.error_pct))
    for level, errs in by_level.items():
        print(f"  {level}: median |error| of its predictions {sorted(errs)[len(errs) // 2]:.1f} %")


QUANTITY_MARKER = {"curvature": "o", "best pressure": "s", "pull-off": "^"}


def plot_headline(ax, points: list[Point]) -> None:
    """Panel (a): seconds per evaluation against |error vs the paper|, one marker per level
    (colour) and quantity (shape); calibration points hollow and grey-edged, apart."""
    levels = list(dict.fromkeys(p.level for p in points))
    cmap = {lv: f"C{i % 10}" for i, lv in enumerate(levels)}
    seen: set[tuple[str, str, bool]] = set()
    for p in points:
        err = max(abs(p.error_pct), 0.1) if math.isfinite(p.error_pct) else 1e3
        key = (p.level, p.quantity, p.calibration)
        label = None
        if key not in seen:
            seen.add(key)
            label = f"{p.level}: {p.quantity}" + (" (calibration)" if p.calibration else "")
        ax.loglog(
            p.seconds,
            err,
            QUANTITY_MARKER[p.quantity],
            ms=8,
            color=cmap[p.level],
            mfc="none" if p.calibration else cmap[p.level],
            mec="grey" if p.calibration else cmap[p.level],
            mew=1.5,
            alpha=0.9,
            label=label,
        )
    ax.axvline(1e-3, color="grey", ls=":", lw=1)
    # x in data, y in axes fractions: the label sits at the foot of the line whatever the errors
    ax.text(1.1e-3, 0.02, "1 ms", fontsize=7, color="grey", transform=ax.get_xaxis_transform())
    ax.set_xlabel("CPU seconds per evaluation")
    ax.set_ylabel("|error against the published value| (%)")
    ax.set_title(
        "(a) speed against accuracy on the paper: every published number a level answers\n"
        "(filled: predictions; hollow, grey edge: calibration points = fit residuals)",
        fontsize=9,
    )
    ax.set_ylim(top=2000.0)  # headroom: the legend sits above the worst error, not on it
    ax.legend(fontsize=6, ncol=2, loc="upper left")
    ax.grid(alpha=0.3, which="both")
