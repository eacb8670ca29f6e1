"""Sensitivity of the model to its material: mu +- 10 %, Jm 10..14 (bench only).

Level 2 on a coarse mesh (h = 0.1) for each Jm, read at P / mu for each mu factor; the band of
the average curvature (alpha 3, 9, 13.5) and of the tip force (alpha 9, 13.5 at d = 30 mm) is
shown as ratios to the nominal on the same mesh, applied to the level-3 curves. Used by
bench/model_speed_accuracy.py (its panels c and d).
"""

from __future__ import annotations

import numpy as np

from octogripper_ros.model import force, tables
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.material import Material
from octogripper_ros.model.section_fe import solve_section

SENS_H = 0.1
SENS_MU = (0.9, 1.0, 1.1)
SENS_JM = (10.0, 12.0, 14.0)
SENS_P = np.arange(100.0, 250.1, 10.0)


def _sens_curve(jm: float):
    """Level 2 at SENS_H on a P/mu grid (kPa at mu = 195) for one Jm, up to locking."""
    p = np.arange(0.0, 300.1, 5.0)
    return jm, solve_section(p, material=Material(jm=jm), h=SENS_H, truncate=True)


def sensitivity(jobs: int = 2) -> dict:
    """Band of kappa_avg (alpha 3, 9, 13.5) and tip force (alpha 9, 13.5; d = 30 mm) over
    mu x (0.9, 1, 1.1) and Jm in (10, 12, 14), as ratios to the nominal on the same mesh."""
    from multiprocessing import Pool

    with Pool(jobs) as pool:
        curves = dict(pool.map(_sens_curve, SENS_JM))
    mu0 = 195.0

    def law(jm: float, f_mu: float):
        c = curves[jm]
        x = c.pressure_kpa / mu0  # P / mu of the solve

        def at(p_kpa: float) -> dict[str, float] | None:
            xq = p_kpa / (mu0 * f_mu)
            if xq > x[-1]:
                return None  # locked before this pressure
            keys = ("g", "lambda_inner", "bending_stiffness", "cavity_volume_ratio")
            out = {k: float(np.interp(xq, x, getattr(c, k))) for k in keys}
            return out

        return at

    nominal = law(12.0, 1.0)
    out: dict = {"kappa": {}, "force": {}, "locked": []}
    for alpha in (3.0, 9.0, 13.5):
        d = Design(alpha)
        k3 = np.array([tables.bend(d, float(p)).kappa_avg for p in SENS_P])
        lo, hi = k3.copy(), k3.copy()
        for jm in SENS_JM:
            for f in SENS_MU:
                at = law(jm, f)
                for i, p in enumerate(SENS_P):
                    v = at(float(p))
                    if v is None:
                        out["locked"].append((jm, f, float(p)))
                        continue
                    ratio = v["g"] / nominal(float(p))["g"]
                    lo[i], hi[i] = min(lo[i], k3[i] * ratio), max(hi[i], k3[i] * ratio)
        out["kappa"][alpha] = (k3, lo, hi)
    fp = [*np.arange(0.0, 200.1, 20.0)]
    for alpha in (9.0, 13.5):
        d = Design(alpha)
        nom = np.array([r.force_n for r in force.tip_force(d, fp, 30.0)])
        runs = []
        for jm in SENS_JM:
            for f in SENS_MU:
                at = law(jm, f)
                if any(at(p) is None for p in fp):
                    continue

                def section_law(p: float, at=at, f=f) -> dict[str, float]:
                    v = at(p)
                    # the rod's stiffness is mu s R^4: scale s by this variant's mu
                    return {**v, "bending_stiffness": v["bending_stiffness"] * f}

                runs.append(
                    [r.force_n for r in force.tip_force(d, fp, 30.0, section_law=section_law)]
                )
        nom_h = np.array(
            [r.force_n for r in force.tip_force(d, fp, 30.0, section_law=lambda p: nominal(p))]
        )
        spread = np.array(runs)
        scale = np.divide(nom, nom_h, out=np.ones_like(nom), where=nom_h > 0)
        out["force"][alpha] = (
            np.array(fp),
            nom,
            spread.min(axis=0) * scale,
            spread.max(axis=0) * scale,
        )
    return out


def plot_sensitivity(axk, axf, sens: dict) -> None:
    """Panels (c) and (d): the curvature and tip-force bands; prints the figures."""
    for alpha, (k3, lo, hi) in sens["kappa"].items():
        axk.plot(SENS_P, k3, label=f"alpha {alpha:g} (level 3)")
        axk.fill_between(SENS_P, lo, hi, alpha=0.25)
        i150, i200s = list(SENS_P).index(150.0), list(SENS_P).index(200.0)
        print(
            f"sensitivity alpha {alpha}: kappa_avg(200) {k3[i200s]:.4f} /mm, band "
            f"{lo[i200s]:.4f}-{hi[i200s]:.4f} ({100 * (lo[i200s] / k3[i200s] - 1):+.0f} / "
            f"{100 * (hi[i200s] / k3[i200s] - 1):+.0f} %); kappa(200)/kappa(150) = "
            f"{k3[i200s] / k3[i150]:.2f}"
        )
    axk.set_xlabel("pressure (kPa)")
    axk.set_ylabel("average curvature (1/mm)")
    axk.set_title("(c) sensitivity: mu +-10 %, Jm 10-14 (band)", fontsize=9)
    axk.legend(fontsize=7)
    for alpha, (fp, nom, lo, hi) in sens["force"].items():
        axf.plot(fp, nom, label=f"alpha {alpha:g}")
        axf.fill_between(fp, lo, hi, alpha=0.25)
        print(
            f"sensitivity alpha {alpha}: tip force at 200 kPa, d = 30 mm: {nom[-1]:.3f} N, "
            f"band {lo[-1]:.3f}-{hi[-1]:.3f} N ({100 * (lo[-1] / nom[-1] - 1):+.0f} / "
            f"{100 * (hi[-1] / nom[-1] - 1):+.0f} %)"
        )
    if sens["locked"]:
        print(
            f"  variants locked before some pressure (Jm, mu factor, P): "
            f"{sorted(set(sens['locked']))[:6]} ..."
        )
    axf.set_xlabel("pressure (kPa)")
    axf.set_ylabel("tip force at d = 30 mm (N)")
    axf.set_title("(d) sensitivity of the tip force: mu +-10 %, Jm 10-14 (band)", fontsize=9)
    axf.legend(fontsize=7)
