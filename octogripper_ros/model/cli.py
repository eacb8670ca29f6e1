"""The ``octogripper-model`` command: curvature, blocked force, wrap pressure, Fig.-3 maps."""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.shape import BendResult

ALPHAS = np.arange(3.0, 13.51, 1.5)  # the seed's study grid


def bend_at_level(design: Design, pressure_kpa: float, level: int) -> BendResult:
    """The bent arm from the chosen fidelity level (1 beam, 2 section FE, 3 tables, 4 rod)."""
    if level == 1:
        from octogripper_ros.model import beam

        return beam.bend(design, pressure_kpa)
    if level == 2:
        from octogripper_ros.model import section_fe

        return section_fe.bend(design, pressure_kpa)
    if level == 3:
        from octogripper_ros.model import tables

        return tables.bend(design, pressure_kpa)
    if level == 4:
        from octogripper_ros.model import rod

        return rod.bend(design, pressure_kpa)
    raise ModelError("level", level, "fidelity level must be 1, 2, 3 or 4")


def _design(a: argparse.Namespace) -> Design:
    return Design(alpha_deg=a.alpha, K=a.K, tapered=not a.cylindrical)


def _emit(a: argparse.Namespace, data: dict, text: str) -> None:
    print(json.dumps(data) if a.json else text)


def cmd_curvature(a: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    b = bend_at_level(_design(a), a.pressure, a.level)
    sec = time.perf_counter() - t0
    data = {
        "kappa_min": b.kappa_min,
        "kappa_avg": b.kappa_avg,
        "kappa_max": b.kappa_max,
        "level": a.level,
        "seconds": sec,
        "alpha_deg": a.alpha,
        "K": a.K,
        "pressure_kpa": a.pressure,
        "tip_xy_mm": list(b.tip_xy_mm),
        "cavity_volume_ratio": b.cavity_volume_ratio,
    }
    _emit(
        a,
        data,
        f"kappa min {b.kappa_min:.5f}  avg {b.kappa_avg:.5f}  max {b.kappa_max:.5f}"
        f" 1/mm  (level {a.level}, {sec * 1e3:.2f} ms)",
    )


def cmd_force(a: argparse.Namespace) -> None:
    from octogripper_ros.model import rod

    t0 = time.perf_counter()
    r = rod.wall_force(_design(a), a.pressure, a.distance)[-1]
    sec = time.perf_counter() - t0
    data = {
        "force_n": r.force_n,
        "friction_n": r.friction_n,
        "level": 4,
        "seconds": sec,
        "alpha_deg": a.alpha,
        "pressure_kpa": a.pressure,
        "distance_mm": a.distance,
        "contact_nodes": int(r.contact.sum()),
    }
    _emit(
        a,
        data,
        f"blocked force {r.force_n:.3f} N  (wall at {a.distance:g} mm, "
        f"{int(r.contact.sum())} nodes in contact, {sec:.2f} s)",
    )


def cmd_wrap(a: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    data: dict = {"alpha_deg": a.alpha, "object_radius_mm": a.object_radius, "level": a.level}
    if a.level == 3:
        from octogripper_ros.model import tables

        p = tables.wrap_pressure_kpa(_design(a), a.object_radius)
        how = "curvature fit"
    elif a.level == 4:
        from octogripper_ros.model import wrap

        p, path = wrap.wrap_pressure_kpa(_design(a), a.object_radius)
        w = next(x for x in path if x.pressure_kpa == p)
        data |= {
            "contact_fraction": w.contact_fraction,
            "contact_length_mm": w.contact_length_mm,
            "wrap_angle_deg": w.wrap_angle_deg,
            "normal_force_n": w.normal_force_n,
        }
        how = f"rod contact: {w.contact_fraction:.0%} of the arm on it, {w.wrap_angle_deg:.0f} deg"
    else:
        raise ModelError("level", a.level, "wrap pressure comes from level 3 or 4")
    data |= {"pressure_kpa": p, "seconds": time.perf_counter() - t0}
    _emit(
        a,
        data,
        f"wrap pressure {p:.1f} kPa for an object of radius {a.object_radius:g} mm "
        f"(level {a.level}, {how})",
    )


def cmd_map(a: argparse.Namespace) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from octogripper_ros.model import rod, tables

    pressures = np.arange(0.0, a.max_pressure + 0.1, a.step)
    kap = np.full((len(ALPHAS), len(pressures)), np.nan)
    force = np.full_like(kap, np.nan)
    for i, al in enumerate(ALPHAS):
        d = Design(alpha_deg=float(al))
        ok = pressures <= tables.max_pressure_kpa(d)
        kap[i, ok] = [tables.bend(d, float(p)).kappa_avg for p in pressures[ok]]
        if not a.no_force:
            force[i, ok] = [r.force_n for r in rod.wall_force(d, pressures[ok], a.distance)]
    panels = [(kap, "average curvature (1/mm)")]
    if not a.no_force:
        panels.append((force, f"blocked force at d = {a.distance:g} mm (N)"))
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4.5), squeeze=False)
    for ax, (z, title) in zip(axes[0], panels, strict=True):
        im = ax.pcolormesh(pressures, ALPHAS, z, shading="nearest", cmap="viridis")
        fig.colorbar(im, ax=ax)
        ax.set_xlabel("pressure (kPa)")
        ax.set_ylabel("taper angle alpha (deg)")
        ax.set_title(title)
    fig.suptitle("Tapered arm, K = 2 (model levels 3 and 4)")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="octogripper-model", description="Physics of the tapered soft gripper arm."
    )
    sub = ap.add_subparsers(dest="command", required=True)

    def design_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("--alpha", type=float, required=True, help="taper angle (deg)")
        p.add_argument("--K", type=float, default=2.0, help="chamber placement R_o/(R_o-R_i)")
        p.add_argument("--cylindrical", action="store_true", help="the cylindrical counterpart")
        p.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("curvature", help="curvature min/avg/max along the arm (1/mm)")
    design_args(p)
    p.add_argument("--pressure", type=float, required=True, help="inflation pressure (kPa)")
    p.add_argument("--level", type=int, default=3, help="1 beam, 2 section FE, 3 tables, 4 rod")
    p.set_defaults(func=cmd_curvature)
    p = sub.add_parser("force", help="blocked force on a rigid wall (N)")
    design_args(p)
    p.add_argument("--pressure", type=float, required=True, help="inflation pressure (kPa)")
    p.add_argument("--distance", type=float, default=30.0, help="wall distance from the axis")
    p.set_defaults(func=cmd_force)
    p = sub.add_parser("wrap-pressure", help="pressure that wraps a round object")
    design_args(p)
    p.add_argument("--object-radius", type=float, required=True, help="object radius (mm)")
    p.add_argument(
        "--level", type=int, default=3, help="3 curvature fit (tables), 4 rod contact on a disc"
    )
    p.set_defaults(func=cmd_wrap)
    p = sub.add_parser("map", help="heat maps of curvature and force over alpha x P")
    p.add_argument("--out", required=True, help="PNG file to write")
    p.add_argument("--max-pressure", type=float, default=250.0)
    p.add_argument("--step", type=float, default=10.0)
    p.add_argument("--distance", type=float, default=30.0)
    p.add_argument("--no-force", action="store_true", help="curvature only (fast)")
    p.set_defaults(func=cmd_map)
    return ap


def main(argv: list[str] | None = None) -> int:
    a = build_parser().parse_args(argv)
    try:
        a.func(a)
    except ModelError as exc:
        print(f"octogripper-model: error: {exc}", file=sys.stderr)
        return 2
    return 0
