"""Quadratic (6-node) triangle mesh of the half cross-section (x >= 0), lengths in R_o.

The section is the unit disk minus the chamber: an annular sector R_m < r < R_i of sweep beta
centred on +y. By symmetry only x >= 0 is meshed. Points: the boundary at spacing h, a hexagonal
lattice inside, Delaunay (scipy.spatial), then mid-side nodes, placed on the true arcs so the
curved walls are represented isoparametrically.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.spatial import Delaunay, cKDTree

from octogripper_ros.model.errors import ModelError

H_MIN, H_MAX = 0.01, 0.35  # mesh-size knob limits (in R_o); coarser cannot resolve the chamber


@dataclass(frozen=True)
class SectionMesh:
    nodes: np.ndarray  # (nn, 2) reference coordinates
    tris: np.ndarray  # (ne, 6) corner nodes 0..2 (ccw), then mid-sides of edges 01, 12, 20
    cavity_edges: np.ndarray  # (nc, 3) start, end, mid node; cavity on the left of start->end
    sym_nodes: np.ndarray  # nodes on x = 0
    centre_node: int  # node at the origin (pins the vertical translation)
    inner_node: int  # node at (0, -1): the inner (sucker) side line
    h: float
    r_m: float
    r_i: float
    half_beta: float


def _arc(r: float, phi0: float, phi1: float, h: float) -> np.ndarray:
    n = max(2, math.ceil(abs(phi1 - phi0) * r / h))
    phi = np.linspace(phi0, phi1, n + 1)
    return np.column_stack([r * np.sin(phi), r * np.cos(phi)])  # phi measured from +y


def _line(
    p0: npt.NDArray[np.float64], p1: npt.NDArray[np.float64], h: float
) -> npt.NDArray[np.float64]:
    n = max(2, math.ceil(float(np.linalg.norm(p1 - p0)) / h))
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    return p0 + t * (p1 - p0)


def _in_hole(
    p: npt.NDArray[np.float64], r_m: float, r_i: float, hb: float, tol: float = 0.0
) -> npt.NDArray[np.bool_]:
    r = np.hypot(p[:, 0], p[:, 1])
    phi = np.abs(np.arctan2(p[:, 0], p[:, 1]))
    return (r > r_m + tol) & (r < r_i - tol) & (phi < hb - tol / max(r_m, 1e-9))


def build_mesh(h: float, r_m: float, r_i: float, beta_deg: float) -> SectionMesh:
    """Mesh the half section with target element size h (in units of R_o)."""
    if not H_MIN <= h <= H_MAX:
        raise ModelError("mesh_h", h, f"element size must be in [{H_MIN}, {H_MAX}] R_o")
    hb = math.radians(beta_deg) / 2.0
    if hb > math.pi / 2:
        raise ModelError("beta_deg", beta_deg, "section mesher supports beta <= 180 deg")
    hw = min(h, (r_i - r_m) / 2.0)  # at least two elements across the chamber depth
    c_m = np.array([r_m * math.sin(hb), r_m * math.cos(hb)])
    c_i = np.array([r_i * math.sin(hb), r_i * math.cos(hb)])
    hole = np.vstack([_arc(r_m, 0.0, hb, hw), _line(c_m, c_i, hw)[1:], _arc(r_i, hb, 0.0, hw)[1:]])
    outer = _arc(1.0, 0.0, math.pi, h)
    sym = np.vstack(
        [
            _line(np.array([0.0, -1.0]), np.array([0.0, 0.0]), h)[1:],
            _line(np.array([0.0, 0.0]), np.array([0.0, r_m]), h)[1:],
            _line(np.array([0.0, r_i]), np.array([0.0, 1.0]), h)[:-1],
        ]
    )
    bnd = np.vstack([outer, hole, sym])
    # hexagonal interior lattice, kept clear of every boundary by half a spacing
    dy = h * math.sqrt(3.0) / 2.0
    rows = []
    for k, y in enumerate(np.arange(-1.0, 1.0 + dy, dy)):
        x = np.arange(0.5 * h * (k % 2), 1.0 + h, h)
        rows.append(np.column_stack([x, np.full_like(x, y)]))
    lat = np.vstack(rows)
    dense = np.vstack(
        [_arc(r_m, 0.0, hb, hw / 4), _line(c_m, c_i, hw / 4), _arc(r_i, 0.0, hb, hw / 4)]
    )
    d_hole, _ = cKDTree(dense).query(lat)
    keep = (
        (lat[:, 0] > 0.5 * h)
        & (np.hypot(lat[:, 0], lat[:, 1]) < 1.0 - 0.5 * h)
        & ~_in_hole(lat, r_m, r_i, hb)
        & (d_hole > 0.5 * max(hw, 0.6 * h))
    )
    pts = np.vstack([bnd, lat[keep]])
    pts = np.unique(np.round(pts, 12), axis=0)
    tri = Delaunay(pts).simplices
    cen = pts[tri].mean(axis=1)
    tri = tri[~_in_hole(cen, r_m, r_i, hb)]
    # orient counter-clockwise and drop degenerate slivers on the hull
    a = pts[tri]
    area = 0.5 * (
        (a[:, 1, 0] - a[:, 0, 0]) * (a[:, 2, 1] - a[:, 0, 1])
        - (a[:, 2, 0] - a[:, 0, 0]) * (a[:, 1, 1] - a[:, 0, 1])
    )
    tri[area < 0] = tri[area < 0][:, [0, 2, 1]]
    tri = tri[np.abs(area) > 1e-6 * h * h]
    return _to_quadratic(pts, tri, h, r_m, r_i, hb)


def _to_quadratic(
    pts: np.ndarray, tri: np.ndarray, h: float, r_m: float, r_i: float, hb: float
) -> SectionMesh:
    edges = np.vstack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    key = np.sort(edges, axis=1)
    uniq, inv, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    mid = 0.5 * (pts[uniq[:, 0]] + pts[uniq[:, 1]])
    r0 = np.hypot(*pts[uniq[:, 0]].T)
    r1 = np.hypot(*pts[uniq[:, 1]].T)
    boundary = count == 1
    tol = 1e-9
    for radius in (1.0, r_m, r_i):  # curved boundary edges: mid-node on the arc
        on = boundary & (np.abs(r0 - radius) < tol) & (np.abs(r1 - radius) < tol)
        if radius < 1.0:
            on &= ~(np.abs(mid[:, 0]) < tol)  # not an x=0 segment
        mid[on] *= radius / np.hypot(*mid[on].T)[:, None]
    nn0 = len(pts)
    nodes = np.vstack([pts, mid])
    ne = len(tri)
    m = (nn0 + inv).reshape(3, ne).T
    tris = np.column_stack([tri, m])
    # cavity wall: boundary edges not on the outer circle nor on x = 0
    e_all = np.vstack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    bnd_e = boundary[inv]
    mids = nodes[nn0 + inv]
    rr = np.hypot(*mids.T)
    wall = bnd_e & (rr < 1.0 - 1e-6) & (np.abs(mids[:, 0]) > 1e-9)
    # solid is on the left of (start -> end) for ccw triangles, so the cavity is on the right:
    # reverse to put the cavity on the left (ccw around the cavity)
    cav = np.column_stack([e_all[wall][:, 1], e_all[wall][:, 0], (nn0 + inv)[wall]])
    sym = np.flatnonzero(np.abs(nodes[:, 0]) < 1e-9)
    centre = int(np.argmin(np.hypot(*nodes.T)))
    inner = int(np.argmin(np.hypot(nodes[:, 0], nodes[:, 1] + 1.0)))
    if np.hypot(*nodes[centre]) > 1e-9 or np.hypot(nodes[inner, 0], nodes[inner, 1] + 1) > 1e-9:
        raise ModelError("mesh_h", h, "mesh lacks the centre or inner-side node")
    return SectionMesh(nodes, tris, cav, sym, centre, inner, h, r_m, r_i, hb)


def mesh_area(mesh: SectionMesh) -> float:
    """Area of the (straight-sided) triangulation, for checks."""
    p = mesh.nodes[mesh.tris[:, :3]]
    return float(
        0.5
        * np.sum(
            (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
            - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1])
        )
    )
