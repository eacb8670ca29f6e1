"""Level 4 with its suckers: the rod of rod.py carrying the sucker row, on a rigid surface.

The suckers sit on the skin at the paper's stations z_j, their faces on the skin's normal at a
standoff h_j = x_j - R_o(z_j) (suckers.py). The surface is rigid and fixed: a flat substrate
(``Flat``) or a round object (``Disc``). Every sucker face and every skin node meets it through
a penalty: the soft cups as springs of their own stiffness (bottoming out past their stroke),
the skin stiff; contact is frictionless.

The vacuum: a sealed cup pulls its face toward the surface with its hold (suckers.py: the
vacuum over the cup's inner area); while the rim is pressed on (compression > 0) the rim
carries the rest. A sealed cup whose rim has come off (compression <= 0: the pull on it beat its
hold) has lost its seal and lets go. ``settle`` seals what touches and repeats to a fixed point
(zipping); ``lift`` moves the base clamp (the pull-off) and lets cups go one event at a time.

The arm's weight acts as in rod.py (``gravity``: toward the surface in the paper's attachment
tests, which lay the arm on the substrate suckers down and pull it off vertically).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from octogripper_ros.model.geometry import Design
from octogripper_ros.model.rod import Rod
from octogripper_ros.model.suckers import Suckers

MAX_MOVE_MM = 2.0
MAX_ZIP = 40  # sealing passes per pressure


@dataclass(frozen=True)
class Flat:
    """The substrate n . p = offset; the arm lies on the side n points to (n: unit)."""

    normal: tuple[float, float]
    offset: float

    def gap(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Compression delta of each point (> 0: past the surface), d delta / d p (N, 2) and
        d2 delta / d p2 (N, 2, 2)."""
        n = np.asarray(self.normal)
        delta = self.offset - p @ n
        return delta, np.tile(-n, (len(p), 1)), np.zeros((len(p), 2, 2))

    def facing(self, p: np.ndarray, nrm: np.ndarray) -> npt.NDArray[np.bool_]:
        """Whether a face at p with outward normal nrm faces the surface."""
        out: npt.NDArray[np.bool_] = nrm @ np.asarray(self.normal) < 0.0
        return out


@dataclass(frozen=True)
class Disc:
    """A round object of this radius; the arm lies outside it."""

    centre: tuple[float, float]
    radius: float

    def gap(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v = p - np.asarray(self.centre)
        rho = np.hypot(v[:, 0], v[:, 1])
        u = v / rho[:, None]
        # delta = R - rho: grad -u, Hessian -(I - u u^T) / rho
        eye = np.eye(2)[None]
        hess = -(eye - u[:, :, None] * u[:, None, :]) / rho[:, None, None]
        return self.radius - rho, -u, hess

    def facing(self, p: np.ndarray, nrm: np.ndarray) -> npt.NDArray[np.bool_]:
        out: npt.NDArray[np.bool_] = np.einsum("ij,ij->i", np.asarray(self.centre) - p, nrm) > 0
        return out


Surface = Flat | Disc


class SuckerRod(Rod):
    """The rod with its sucker row against a fixed rigid surface; unknowns theta only."""

    def __init__(
        self,
        design: Design,
        n: int,
        surface: Surface,
        gravity: tuple[float, float] | None = None,
        vacuum_kpa: float = -80.0,
    ) -> None:
        super().__init__(design, n, gravity=gravity)
        self.sk = Suckers(design, self.dz, self.n, vacuum_kpa)
        self.surface = surface
        self.pull = np.zeros(self.sk.m)  # suction of the sealed cups (N)
        self.p_rest = self.p0.copy()

    # --- where the faces are ----------------------------------------------------------------
    def faces(self, th: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sucker faces (m, 2) and their outward (sucker-side) normals."""
        sk = self.sk
        nodes = self.nodes(th)
        tk = th[sk.seg]
        a = sk.frac * (self.ell / self.dz)
        ct, st = np.cos(tk), np.sin(tk)
        f = nodes[sk.seg] + np.column_stack([a * ct - sk.h * st, a * st + sk.h * ct])
        return f, np.column_stack([-st, ct])

    def points(self, th: np.ndarray) -> np.ndarray:
        """Every contact point: the sucker faces, then the skin nodes 1..n."""
        f, _ = self.faces(th)
        return np.vstack([f, self.nodes(th)[1:]])

    def _jacobians(self, th: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, ...]:
        """d x / d theta, d y / d theta (len(rows), n) of the chosen points and their
        second derivatives, which are diagonal in theta (len(rows), n) too."""
        sk, n, m = self.sk, self.n, self.sk.m
        cs, sn = self.ell * np.cos(th), self.ell * np.sin(th)
        face = rows < m
        # point i depends on the full steps of the segments before its own: the first
        # `before` of them (a face: its segment's; a node k: all k segments before it)
        before = np.where(face, sk.seg[np.minimum(rows, m - 1)], rows - m + 1)
        mask = (np.arange(n)[None, :] < before[:, None]).astype(float)
        jx, jy, hx, hy = mask * -sn, mask * cs, mask * -cs, mask * -sn
        if np.any(face):
            j = rows[face]
            seg = sk.seg[j]
            tk = th[seg]
            a = sk.frac[j] * (self.ell / self.dz)
            h = sk.h[j]
            ct, st = np.cos(tk), np.sin(tk)
            r = np.flatnonzero(face)
            jx[r, seg] = -a * st - h * ct
            jy[r, seg] = a * ct - h * st
            hx[r, seg] = -a * ct + h * st
            hy[r, seg] = -a * st - h * ct
        return jx, jy, hx, hy

    def compressions(self, th: np.ndarray) -> npt.NDArray[np.float64]:
        return self.surface.gap(self.points(th))[0]

    def touching(self, th: np.ndarray) -> npt.NDArray[np.bool_]:
        """Suckers whose rim is pressed on the surface and faces it."""
        f, nrm = self.faces(th)
        pressed: npt.NDArray[np.bool_] = self.compressions(th)[: self.sk.m] > 0
        return pressed & self.surface.facing(f, nrm)

    # --- energy ---------------------------------------------------------------------------
    def _spring(self, delta: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, ...]:
        """Energy, dE/ddelta, d2E/ddelta2 of the chosen points at compression delta (>= 0)."""
        m = self.sk.m
        face = rows < m
        j = np.minimum(rows, m - 1)
        k = np.where(face, self.sk.k[j], self.k_n)
        stroke = np.where(face, self.sk.stroke[j], 0.0)
        soft = np.minimum(delta, stroke)
        hard = np.maximum(delta - stroke, 0.0)
        e = 0.5 * k * soft**2 + k * stroke * hard * (soft >= stroke) + 0.5 * self.k_n * hard**2
        de = k * soft + self.k_n * hard
        d2 = np.where(delta <= stroke, k, self.k_n)
        return e, de, d2

    def _active(self, delta: np.ndarray) -> np.ndarray:
        pull = np.concatenate([self.pull, np.zeros(len(delta) - self.sk.m)])
        act: np.ndarray = np.flatnonzero((delta > 0) | (pull > 0))
        return act

    def contact_value(self, th: np.ndarray) -> float:
        delta = self.compressions(th)
        act = self._active(delta)
        if not act.size:
            return 0.0
        e = self._spring(np.maximum(delta[act], 0.0), act)[0]
        pull = np.concatenate([self.pull, np.zeros(len(delta) - self.sk.m)])[act]
        return float(e.sum() - pull @ delta[act])

    def contact(self, th: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Springs of the points pressed into the surface and the sealed cups' suction
        (energy -F_j delta_j, whatever the gap: the cup pulls until it lets go)."""
        n = self.n
        pts = self.points(th)
        delta_all = self.surface.gap(pts)[0]
        act = self._active(delta_all)
        if not act.size:
            return 0.0, np.zeros(n), np.zeros((n, n))
        delta, dd, hd = self.surface.gap(pts[act])
        pull = np.concatenate([self.pull, np.zeros(len(delta_all) - self.sk.m)])[act]
        e, de, d2 = self._spring(np.maximum(delta, 0.0), act)
        d2 = np.where(delta > 0, d2, 0.0)
        de = de - pull  # dE/ddelta
        jx, jy, hx, hy = self._jacobians(th, act)
        G = dd[:, :1] * jx + dd[:, 1:] * jy  # d delta / d theta
        E = float(e.sum() - pull @ delta)
        g = G.T @ de
        hxx, hxy, hyy = hd[:, 0, 0], hd[:, 0, 1], hd[:, 1, 1]
        H = (G.T * d2) @ G + np.diag(de @ (dd[:, :1] * hx + dd[:, 1:] * hy))
        if np.any(hxx) or np.any(hxy) or np.any(hyy):
            H += (
                (jx.T * (de * hxx)) @ jx
                + (jx.T * (de * hxy)) @ jy
                + (jy.T * (de * hxy)) @ jx
                + (jy.T * (de * hyy)) @ jy
            )
        return E, g, H

    def limit_step(self, th: np.ndarray, d: np.ndarray) -> np.ndarray:
        step = self.ell * np.column_stack([-np.sin(th), np.cos(th)]) * d[:, None]
        move = float(np.max(np.hypot(*np.cumsum(step, axis=0).T)))
        return d if move <= MAX_MOVE_MM else d * (MAX_MOVE_MM / move)

    def contact_summary(self, th: np.ndarray) -> str:
        c = self.compressions(th)
        return (
            f"{int(np.count_nonzero(c[: self.sk.m] > 0))} suckers "
            f"({int(np.count_nonzero(self.pull))} sealed) and "
            f"{int(np.count_nonzero(c[self.sk.m :] > 0))} skin nodes on the surface"
        )

    # --- the vacuum -----------------------------------------------------------------------
    def seal(self, which: npt.NDArray[np.bool_]) -> None:
        """Seal these cups (connected ones only): each pulls with its hold from now on."""
        self.pull = np.where(which & self.sk.active, self.sk.hold, self.pull)

    def settle(self, th: np.ndarray, vacuum: bool = True) -> np.ndarray:
        """Equilibrium at the current law; with the vacuum on, every connected cup that
        touches seals and pulls, a sealed one whose rim came off lets go; repeated until the
        sealed set stops changing (zipping)."""
        for _ in range(MAX_ZIP):
            th = self.solve(th)
            if not vacuum:
                return th
            sealed = (self.touching(th) | (self.pull > 0) & self.rim_on(th)) & self.sk.active
            if np.array_equal(sealed, self.pull > 0):
                break
            self.pull = np.where(sealed, self.sk.hold, 0.0)
        return th

    def rim_on(self, th: np.ndarray) -> npt.NDArray[np.bool_]:
        """Sealed cups whose rim is still on the surface (compression > 0)."""
        on: npt.NDArray[np.bool_] = self.compressions(th)[: self.sk.m] > 0
        return on

    # --- the pull-off ---------------------------------------------------------------------
    def set_lift(self, lift_mm: float, direction: np.ndarray) -> None:
        """Move the base clamp lift_mm along direction from where it was mounted."""
        self.p0 = self.p_rest + lift_mm * direction

    def pull_force_n(self, th: np.ndarray, direction: np.ndarray, eps: float = 1e-4) -> float:
        """The clamp's pull along direction at equilibrium th: dE/dlift at fixed shape (the
        energy's dependence on the clamp point is all the surface, suction and weight)."""
        p = self.p0.copy()
        self.p0 = p + eps * direction
        e1 = self.energy_value(th)
        self.p0 = p - eps * direction
        e0 = self.energy_value(th)
        self.p0 = p
        return (e1 - e0) / (2 * eps)

    def release(self, th: np.ndarray) -> int:
        """Let go the sealed cups whose rim came off; how many did."""
        off = (self.pull > 0) & ~self.rim_on(th)
        self.pull = np.where(off, 0.0, self.pull)
        return int(np.count_nonzero(off))
