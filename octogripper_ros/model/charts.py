"""Charts of the model in the paper's layouts (matplotlib, Agg): Fig. 3's maps over alpha x P,
and Fig. S11's tip force against pressure, one panel per surface distance, one curve per alpha.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

import numpy as np

from octogripper_ros.model import force, tables
from octogripper_ros.model.geometry import Design

ALPHAS = np.arange(3.0, 13.51, 1.5)  # the paper's study grid
S11_PRESSURES = np.arange(0.0, 200.01, 10.0)


def _pyplot() -> ModuleType:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


ForceGrid = dict[tuple[float, float], list[force.ForceResult]]


def force_grid(
    alphas: np.ndarray = ALPHAS,
    distances: tuple[float, ...] = force.DISTANCES_MM,
    pressures: np.ndarray = S11_PRESSURES,
    mount: str = "inner_line",
    gravity: bool = True,
) -> ForceGrid:
    """One loading path per (alpha, d): the force scene at every pressure."""
    return {
        (float(a), float(d)): force.tip_force(
            Design(float(a)), list(pressures), float(d), mount=mount, gravity=gravity
        )
        for d in distances
        for a in alphas
    }


MOUNT_TITLES = {
    "inner_line": "inner (gripping) line parallel to the surface, d from it (the default)",
    "axis": "axis parallel to the surface, d from the base's sucker-side skin",
}


def plot_fig_s11(rows: dict[str, ForceGrid], out: Path) -> None:
    """Force on the surface vs pressure: a row per reading of d (mount), a panel per d, a
    curve per alpha; a hollow marker where the body (not the tip) carries most of it."""
    plt = _pyplot()
    first = next(iter(rows.values()))
    distances = sorted({d for _, d in first})
    alphas = sorted({a for a, _ in first})
    fig, axes = plt.subplots(
        len(rows),
        len(distances),
        figsize=(4.2 * len(distances), 3.9 * len(rows)),
        sharey=True,
        squeeze=False,
    )
    cmap = plt.get_cmap("viridis")
    for row, (mount, grid) in zip(axes, rows.items(), strict=True):
        for ax, d in zip(row, distances, strict=True):
            for i, a in enumerate(alphas):
                res = grid[(a, d)]
                p = [r.pressure_kpa for r in res]
                f = [r.force_n for r in res]
                color = cmap(i / max(1, len(alphas) - 1))
                ax.plot(p, f, "-", color=color, lw=1.2, label=f"{a:g} deg")
                body = [(r.pressure_kpa, r.force_n) for r in res if r.carried_by == "body"]
                if body:
                    ax.plot(*zip(*body, strict=True), "o", mfc="none", color=color, ms=4)
            ax.set_title(f"d = {d:g} mm", fontsize=9)
            ax.grid(alpha=0.3)
        row[0].set_ylabel(f"force on the surface (N)\n{mount}")
        row[0].text(
            0.02,
            0.97,
            MOUNT_TITLES.get(mount, mount),
            transform=row[0].transAxes,
            fontsize=7,
            va="top",
        )
    for ax in axes[-1]:
        ax.set_xlabel("pressure (kPa)")
    axes[0][0].legend(title="taper alpha", fontsize=7, loc="center left")
    fig.suptitle(
        "Tip force on a rigid flat surface, both readings of d (model level 4: the arm hangs "
        "from its base, weight on; friction 0.5; hollow marks: the body carries most of it)",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_fig3(
    out: Path, max_pressure: float, step: float, distance: float | None
) -> tuple[np.ndarray, np.ndarray]:
    """Heat maps of average curvature (level 3) and, unless distance is None, the force on a
    surface d away (level 4) over alpha x P; returns (curvature, force) arrays."""
    plt = _pyplot()
    pressures = np.arange(0.0, max_pressure + 0.1, step)
    kap = np.full((len(ALPHAS), len(pressures)), np.nan)
    frc = np.full_like(kap, np.nan)
    for i, al in enumerate(ALPHAS):
        d = Design(float(al))
        ok = pressures <= tables.max_pressure_kpa(d)
        kap[i, ok] = [tables.bend(d, float(p)).kappa_avg for p in pressures[ok]]
        if distance is not None:
            frc[i, ok] = [r.force_n for r in force.tip_force(d, pressures[ok], distance)]
    panels = [(kap, "average curvature (1/mm)")]
    if distance is not None:
        panels.append((frc, f"force on a surface at d = {distance:g} mm (N)"))
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4.5), squeeze=False)
    for ax, (z, title) in zip(axes[0], panels, strict=True):
        im = ax.pcolormesh(pressures, ALPHAS, z, shading="nearest", cmap="viridis")
        fig.colorbar(im, ax=ax)
        ax.set_xlabel("pressure (kPa)")
        ax.set_ylabel("taper angle alpha (deg)")
        ax.set_title(title)
    fig.suptitle("Tapered arm, K = 2 (model levels 3 and 4)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return kap, frc
