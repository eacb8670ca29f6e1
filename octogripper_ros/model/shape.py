"""From a section law to the bent arm: kappa(z), the inner-side line, the paper's 40-segment
circle-fit average, the tip position.

Frame (mm): origin at the base on the arm's axis, x along the unbent axis toward the tip, y
toward the sucker (inner) side, which is the side the arm curls toward (positive curvature).
The inner line starts at (0, R_o(L)) heading at -alpha/2 (the taper) and is traced from base to
tip with its own stretch; kappa is per deformed length of that line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import Design

N_SEGMENTS = 40  # the paper's bending tests split the inner line into 40 equal segments
SUB = 4  # sample points per segment (5 per fitted circle)
_SEG_IDX = np.arange(N_SEGMENTS)[:, None] * SUB + np.arange(SUB + 1)[None, :]


@dataclass(frozen=True)
class SectionResult:
    """Answers of a section law at each pressure (lengths in R_o, stiffness in mu R_o^4)."""

    pressure_kpa: np.ndarray
    g: np.ndarray  # kappa * R_o of the inner (sucker-side) line, per its deformed length
    lambda_inner: np.ndarray  # axial stretch of the inner line
    rotation_rate: np.ndarray  # b: section rotation per reference length, times R_o
    y_inner: np.ndarray  # deformed height of the inner line relative to the section centre
    cavity_volume_ratio: np.ndarray  # deformed / undeformed chamber volume per reference length
    bending_stiffness: np.ndarray  # dM/db at fixed P, full section (EI_eff / (mu R_o^4))
    locking_fraction: np.ndarray  # max over the section of (Ibar1 - 3) / Jm (1 = locked)
    newton_iterations: int = 0
    h: float = float("nan")
    ndof: int = 0


@dataclass(frozen=True)
class BendResult:
    """The bent arm at one pressure."""

    level: int
    pressure_kpa: float
    z_mm: np.ndarray  # N_SEGMENTS + 1 stations, from the tip (0) to the base (L)
    kappa_per_mm: np.ndarray  # curvature of the inner line at z_mm
    segment_kappa_per_mm: np.ndarray  # the 40 fitted circles, base to tip
    kappa_min: float
    kappa_avg: float
    kappa_max: float
    tip_xy_mm: tuple[float, float]  # tip of the inner line, frame above
    inner_line_xy_mm: np.ndarray  # (N, 2) base to tip
    lambda_inner: float
    cavity_volume_ratio: float  # deformed / undeformed chamber gas volume


def fit_circle_curvatures(pts: np.ndarray) -> npt.NDArray[np.float64]:
    """Signed curvature of the least-squares circle through each point set (S, n, 2).

    Algebraic fit A(x^2+y^2) + Bx - y + D = 0 in each segment's chord frame, which stays well
    posed as the curvature goes to zero (a straight segment gives A = 0, not a huge radius);
    kappa = 2A / sqrt(B^2 + 1 - 4AD), positive when the segment turns left (toward +y).
    """
    c = pts.mean(axis=1, keepdims=True)
    chord = pts[:, -1] - pts[:, 0]
    ang = np.arctan2(chord[:, 1], chord[:, 0])
    ca, sa = np.cos(ang)[:, None], np.sin(ang)[:, None]
    d = pts - c
    x = d[..., 0] * ca + d[..., 1] * sa
    y = -d[..., 0] * sa + d[..., 1] * ca
    M = np.stack([x * x + y * y, x, np.ones_like(x)], axis=-1)  # y = A r^2 + B x + D
    MtM = np.einsum("snk,snl->skl", M, M)
    Mty = np.einsum("snk,sn->sk", M, y)
    A, B, D = np.linalg.solve(MtM, Mty[..., None])[..., 0].T
    kappa: npt.NDArray[np.float64] = 2.0 * A / np.sqrt(B * B + 1.0 - 4.0 * A * D)
    return kappa


def trace_inner_line(
    design: Design, g: float, lambda_inner: float, gain: float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stations z (tip to base), kappa(z) and the inner-line points (base to tip)."""
    if not (math.isfinite(g) and math.isfinite(lambda_inner)) or lambda_inner <= 0:
        raise ModelError("section_law", (g, lambda_inner), "non-finite or non-positive answer")
    L, n = design.length_mm, N_SEGMENTS * SUB
    z = np.linspace(L, 0.0, n + 1)  # base to tip
    kappa = gain * g / design.r_o(z)
    ds = lambda_inner * L / n
    k_mid = 0.5 * (kappa[1:] + kappa[:-1])
    dth = k_mid * ds
    th0 = -math.radians(design.alpha_deg) / 2.0 if design.tapered else 0.0
    theta = th0 + np.concatenate([[0.0], np.cumsum(dth)])
    # exact arc per sub-interval of constant curvature: chord 2 sin(dth/2)/k at mid-angle
    small = np.abs(dth) < 1e-9
    chord = np.where(small, ds, 2.0 * np.sin(0.5 * dth) / np.where(small, 1.0, k_mid))
    mid = theta[:-1] + 0.5 * dth
    xy = np.zeros((n + 1, 2))
    xy[0] = (0.0, design.base_radius_mm)
    xy[1:, 0] = np.cumsum(chord * np.cos(mid))
    xy[1:, 1] = design.base_radius_mm + np.cumsum(chord * np.sin(mid))
    return z, kappa, xy


def self_contact_clearance_mm(design: Design, xy: np.ndarray) -> float:
    """Smallest gap (mm) between two sections of the arm whose headings differ by at least
    half a turn (the arm has curled back toward itself); negative: the body passes through
    itself. Sections are discs of radius R_o(z) around the centre line, which lies R_o(z)
    behind the inner line (the ballooning section is not widened: a lower bound on contact).
    +inf if the arm never turns half a turn."""
    pts = xy[::SUB]
    z = np.linspace(design.length_mm, 0.0, len(pts))
    t = np.gradient(pts, axis=0)
    th = np.unwrap(np.arctan2(t[:, 1], t[:, 0]))
    if th[-1] - th[0] < math.pi:
        return math.inf
    r = design.r_o(z)
    c = pts - r[:, None] * np.column_stack([-np.sin(th), np.cos(th)])
    far = np.abs(th[:, None] - th[None, :]) >= math.pi
    d = np.hypot(c[:, None, 0] - c[None, :, 0], c[:, None, 1] - c[None, :, 1])
    return float(np.min((d - r[:, None] - r[None, :])[far]))


def bend_from_section(
    design: Design,
    pressure_kpa: float,
    g: float,
    lambda_inner: float,
    cavity_volume_ratio: float,
    level: int,
    gain: float = 1.0,
) -> BendResult:
    """BendResult for a design from one pressure's section answers. Raises ModelError
    (pressure_kpa) where the shape passes through itself: no model here has self-contact."""
    z, kappa, xy = trace_inner_line(design, g, lambda_inner, gain)
    gap = self_contact_clearance_mm(design, xy)
    if gap < 0.0:
        turn = math.degrees(float(np.sum(kappa[1:] + kappa[:-1])) * 0.5 * lambda_inner)
        turn *= design.length_mm / (len(kappa) - 1)
        raise ModelError(
            "pressure_kpa",
            pressure_kpa,
            f"the arm curls into itself here (it turns {turn:.0f} deg and its body overlaps "
            f"itself by {-gap:.1f} mm); self-contact is not modelled",
        )
    segs = xy[_SEG_IDX]
    seg_k = fit_circle_curvatures(segs)
    if not np.all(np.isfinite(seg_k)):
        raise ModelError("pressure_kpa", pressure_kpa, "circle fit of the inner line failed")
    return BendResult(
        level=level,
        pressure_kpa=float(pressure_kpa),
        z_mm=z[::-SUB].copy(),
        kappa_per_mm=kappa[::-SUB].copy(),
        segment_kappa_per_mm=seg_k,
        kappa_min=float(seg_k.min()),
        kappa_avg=float(seg_k.mean()),
        kappa_max=float(seg_k.max()),
        tip_xy_mm=(float(xy[-1, 0]), float(xy[-1, 1])),
        inner_line_xy_mm=xy,
        lambda_inner=float(lambda_inner),
        cavity_volume_ratio=float(cavity_volume_ratio),
    )


def line_strip_points_m(bend: BendResult, step: int = 4) -> np.ndarray:
    """(N, 3) points in metres of the inner line, base to tip, z = 0: what a
    visualization_msgs/Marker LINE_STRIP needs (x along the unbent arm, y toward the suckers)."""
    xy = bend.inner_line_xy_mm[::step]
    if len(bend.inner_line_xy_mm) % step != 1 and step > 1:
        xy = np.vstack([xy, bend.inner_line_xy_mm[-1]])
    return np.column_stack([xy * 1e-3, np.zeros(len(xy))])
