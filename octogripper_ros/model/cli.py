"""The ``octogripper-model`` command: curvature, tip force, wrap pressure, the paper's charts.

Every command passes its inputs through the model's one shared check (limits.check_pressure
and the scenes' own geometry checks), so a bad input fails the same way at every level:
exit 2 and one line naming the input and the reason."""

from __future__ import annotations

import argparse
import json
import sys
import time

from octogripper_ros.model.calibration import TABLE_H
from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design, study_warnings
from octogripper_ros.model.shape import BendResult


def bend_at_level(
    design: Design, pressure_kpa: float, level: int, mesh_h: float = TABLE_H
) -> BendResult:
    """The bent arm from the chosen fidelity level (1 beam, 2 section FE at mesh_h, 3 tables,
    4 rod)."""
    if level == 1:
        from octogripper_ros.model import beam

        return beam.bend(design, pressure_kpa)
    if level == 2:
        from octogripper_ros.model import section_fe

        return section_fe.bend(design, pressure_kpa, h=mesh_h)
    if level == 3:
        from octogripper_ros.model import tables

        return tables.bend(design, pressure_kpa)
    if level == 4:
        from octogripper_ros.model import rod

        return rod.bend(design, pressure_kpa)
    raise ModelError("level", level, "fidelity level must be 1, 2, 3 or 4")


def _design(a: argparse.Namespace) -> Design:
    return Design(alpha_deg=a.alpha, K=a.K, tapered=not a.cylindrical)


def _emit(a: argparse.Namespace, data: dict[str, object], text: str) -> None:
    """The answer (one JSON object, or a line), with the design's study warnings: in the
    JSON's "warnings", and on stderr."""
    warnings = study_warnings(_design(a)) if hasattr(a, "alpha") else []
    if a.json:
        print(json.dumps({**data, "warnings": warnings}))
    else:
        print(text)
    for w in warnings:
        print(f"octogripper-model: warning: {w}", file=sys.stderr)


def cmd_curvature(a: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    b = bend_at_level(_design(a), a.pressure, a.level, a.mesh_h)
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
    from octogripper_ros.model import force

    t0 = time.perf_counter()
    r = force.tip_force(
        _design(a),
        a.pressure,
        a.distance,
        friction=a.friction,
        mount=a.mount,
        gravity=not a.no_gravity,
    )[-1]
    sec = time.perf_counter() - t0
    data = {
        "force_n": r.force_n,
        "tip_force_n": r.tip_force_n,
        "body_force_n": r.body_force_n,
        "carried_by": r.carried_by,
        "friction_n": r.friction_n,
        "level": 4,
        "seconds": sec,
        "alpha_deg": a.alpha,
        "pressure_kpa": a.pressure,
        "distance_mm": a.distance,
        "mount": a.mount,
        "gravity": not a.no_gravity,
        "body_contact_mm": r.body_contact_mm,
        "contact_nodes": int(r.contact.sum()),
    }
    _emit(
        a,
        data,
        f"force on the surface {r.force_n:.3f} N: tip {r.tip_force_n:.3f} N, body "
        f"{r.body_force_n:.3f} N (carried by the {r.carried_by}; surface {a.distance:g} mm "
        f"from the arm's {force.mount_line(a.mount)}, {sec:.2f} s)",
    )


def cmd_wrap(a: argparse.Namespace) -> None:
    from octogripper_ros.model import wrap_estimates

    t0 = time.perf_counter()
    d = _design(a)
    data: dict[str, object] = {
        "alpha_deg": a.alpha,
        "object_radius_mm": a.object_radius,
        "level": a.level,
    }
    if a.level == 3:
        p = wrap_estimates.wrap_table_pressure_kpa(d, a.object_radius)
        how = "level 4's answer, tabulated: off by up to tens of kPa between grid points"
    elif a.level == 4:
        from octogripper_ros.model import wrap

        g = wrap.grip(d, a.object_radius)
        p = g.pressure_kpa
        data["grip"] = g.kind
        if g.path is not None:
            _, top = g.path.best()
            data |= {"engaged": top, "connected": g.path.connected}
            how = (
                f"rod with suckers, the paper's curved-surface protocol: {top} of "
                f"{g.path.connected} suckers engaged from there on"
            )
        else:
            assert g.curl is not None
            data |= {"turn_deg": g.curl.turn_deg, "room_mm": g.curl.room_mm}
            how = (
                f"too small for the sucker row: the tip curls {g.curl.turn_deg:.0f} deg into a "
                f"closed loop with {g.curl.room_mm:.1f} mm of room, caging it"
            )
    else:
        raise ModelError("level", a.level, "wrap pressure comes from level 3 or 4")
    data |= {"pressure_kpa": p, "seconds": time.perf_counter() - t0}
    try:
        data["curvature_fit_kpa"] = wrap_estimates.curvature_fit_pressure_kpa(d, a.object_radius)
    except ModelError:
        data["curvature_fit_kpa"] = None
    fit = data["curvature_fit_kpa"]
    _emit(
        a,
        data,
        f"wrap pressure {p:.1f} kPa for an object of radius {a.object_radius:g} mm "
        f"(level {a.level}, {how}; a curvature fit of the free arm would say "
        f"{'no answer' if fit is None else f'{fit:.1f} kPa'})",
    )


def cmd_pull_off(a: argparse.Namespace) -> None:
    from octogripper_ros.model import pulloff

    t0 = time.perf_counter()
    surface = a.surface
    if surface == "flat" and a.pressure not in (None, 0.0):
        raise ModelError(
            "pressure_kpa",
            a.pressure,
            "the flat pull-off is run uninflated (the paper's Fig. 4A-C); --surface curved "
            "takes a pressure",
        )
    if surface == "curved" and a.object_radius is None:
        raise ModelError("object_radius_mm", None, "--surface curved needs --object-radius")
    r = pulloff.pull_off(
        _design(a),
        surface,
        a.object_radius if surface == "curved" else None,
        a.pressure or 0.0,
        a.vacuum_kpa,
    )
    sec = time.perf_counter() - t0
    data = {
        "force_n": r.peak_n,
        "peel": r.peel,
        "sealed": r.sealed,
        "connected": r.connected,
        "releases": [[e.lift_mm, e.force_before_n, e.force_after_n, e.cups] for e in r.releases],
        "curve": {"lift_mm": r.lift_mm.tolist(), "force_n": r.force_n.tolist()},
        "weight_n": r.weight_n,
        "level": 4,
        "seconds": sec,
        "alpha_deg": a.alpha,
        "tapered": not a.cylindrical,
        "surface": surface,
        "object_radius_mm": r.object_radius_mm,
        "pressure_kpa": r.pressure_kpa,
        "vacuum_kpa": r.vacuum_kpa,
    }
    where = "flat surface" if surface == "flat" else f"r = {r.object_radius_mm:g} mm object"
    _emit(
        a,
        data,
        f"pull-off {r.peak_n:.2f} N on a {where} at {r.vacuum_kpa:g} kPa vacuum "
        f"({r.sealed} of {r.connected} suckers sealed, {r.peel}: {len(r.releases)} let-go "
        f"events; beyond the arm's {r.weight_n:.2f} N weight; level 4, {sec:.1f} s)",
    )


def cmd_map(a: argparse.Namespace) -> None:
    from pathlib import Path

    from octogripper_ros.model import charts, force

    charts.plot_fig3(Path(a.out), a.max_pressure, a.step, None if a.no_force else float(a.distance))
    print(f"wrote {a.out}")
    if a.force_out:
        rows = {m: charts.force_grid(mount=m) for m in force.MOUNTS}
        charts.plot_fig_s11(rows, Path(a.force_out))
        print(f"wrote {a.force_out}")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="octogripper-model", description="Physics of the tapered soft gripper arm."
    )
    sub = ap.add_subparsers(dest="command", required=True)

    def design_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("--alpha", type=float, required=True, help="taper angle (deg)")
        p.add_argument("--K", type=float, default=2.0, help="chamber placement R_o/(R_o-R_i)")
        p.add_argument(
            "--cylindrical",
            "--cylinder",
            action="store_true",
            help="the cylindrical counterpart (the tapered arm's base radius all along)",
        )
        p.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("curvature", help="curvature min/avg/max along the arm (1/mm)")
    design_args(p)
    p.add_argument("--pressure", type=float, required=True, help="inflation pressure (kPa)")
    p.add_argument("--level", type=int, default=3, help="1 beam, 2 section FE, 3 tables, 4 rod")
    p.add_argument(
        "--mesh-h",
        type=float,
        default=TABLE_H,
        help=f"level 2 mesh size in R_o (default {TABLE_H}, the tables' mesh)",
    )
    p.set_defaults(func=cmd_curvature)
    p = sub.add_parser("force", help="tip force on a rigid flat surface (N)")
    design_args(p)
    p.add_argument("--pressure", type=float, required=True, help="inflation pressure (kPa)")
    p.add_argument(
        "--distance",
        type=float,
        default=30.0,
        help="gap (mm) between the surface and the mount line (--mount)",
    )
    p.add_argument("--friction", type=float, default=0.5, help="Coulomb coefficient")
    p.add_argument(
        "--mount",
        choices=("inner_line", "axis"),
        default="inner_line",
        help="which line of the unbent arm stands parallel to the surface, d from it: the "
        "inner (gripping) line (default) or the axis (d from the base's sucker-side skin)",
    )
    p.add_argument("--no-gravity", action="store_true", help="leave the arm's weight out")
    p.set_defaults(func=cmd_force)
    p = sub.add_parser("wrap-pressure", help="pressure that wraps a round object")
    design_args(p)
    p.add_argument("--object-radius", type=float, required=True, help="object radius (mm)")
    p.add_argument(
        "--level",
        type=int,
        default=4,
        help="4 rod with suckers on the object (~1 s, the task's answer), 3 its table",
    )
    p.set_defaults(func=cmd_wrap)
    p = sub.add_parser("pull-off", help="pull-off force of the sealed suckers (N), and its curve")
    design_args(p)
    p.add_argument("--surface", choices=("flat", "curved"), default="flat")
    p.add_argument("--object-radius", type=float, help="the curved object's radius (mm)")
    p.add_argument(
        "--pressure",
        type=float,
        help="inflation before the vacuum (kPa; curved only: the flat test is uninflated)",
    )
    p.add_argument("--vacuum-kpa", type=float, default=-80.0, help="gauge vacuum (kPa)")
    p.set_defaults(func=cmd_pull_off)
    p = sub.add_parser("map", help="heat maps over alpha x P, and the Fig. S11 force chart")
    p.add_argument("--out", required=True, help="PNG file to write (Fig. 3 layout)")
    p.add_argument(
        "--force-out",
        help="also write force vs pressure per alpha, a panel per d = 10..40 mm (Fig. S11)",
    )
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
