"""Level 2 discretisation: energy, gradient and exact Hessian of the cross-section problem.

Kinematics (Saint-Venant interior of a long bar): F = blockdiag(F2D(x, y), lambda_z) with the
axial stretch linear across the *deformed* section, lambda_z = a + b*y. Energy per unit
reference length of the half section (x >= 0), lengths in R_o and moduli in mu:

    Pi = sum_e [ int W_dev(F) dA + k/2 A_e (Theta_e - 1)^2 ] - p * (a*A_cav + b*S_cav)

W_dev is Gent/neo-Hookean in Ibar1 = J^(-2/3) I1, Theta_e the element mean of J (mean
dilatation, P2-P0), and the last term the pressure's work on the deformed cavity volume per
unit length (Green's theorem on the curved chamber wall), which carries the end-cap force and
moment. Minimising over the in-plane field and (a, b) gives equilibrium with zero axial force
and moment. b is the bending rotation per reference length; a material line at deformed height
y has curvature b / (a + b*y); the inner (sucker) line is the node at (0, -1).
The Newton Hessian is exact (derived by hand; checked against finite differences in tests).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from octogripper_ros.model.errors import ModelError
from octogripper_ros.model.geometry import unit_section
from octogripper_ros.model.material import Material
from octogripper_ros.model.mesh import SectionMesh, build_mesh

BULK = 1.0e3  # penalty bulk modulus / mu (notes: ~1e3 mu keeps J within ~1e-3 of 1)
DEFAULT_H = 0.2

_QA, _QB = 0.445948490915965, 0.091576213509771
_QP = np.array(
    [
        [_QA, _QA],
        [1 - 2 * _QA, _QA],
        [_QA, 1 - 2 * _QA],
        [_QB, _QB],
        [1 - 2 * _QB, _QB],
        [_QB, 1 - 2 * _QB],
    ]
)
_QW = 0.5 * np.array([0.223381589678011] * 3 + [0.109951743655322] * 3)
_GT = np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
_GW = np.array([5.0, 8.0, 5.0]) / 9.0


def _p2_shape(xi: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    l1, l2, l3 = 1 - xi - eta, xi, eta
    n = np.stack(
        [
            l1 * (2 * l1 - 1),
            l2 * (2 * l2 - 1),
            l3 * (2 * l3 - 1),
            4 * l1 * l2,
            4 * l2 * l3,
            4 * l3 * l1,
        ],
        axis=-1,
    )
    z = np.zeros_like(xi)
    dxi = np.stack([1 - 4 * l1, 4 * l2 - 1, z, 4 * (l1 - l2), 4 * l3, -4 * l3], axis=-1)
    deta = np.stack([1 - 4 * l1, z, 4 * l3 - 1, -4 * l2, 4 * l2, 4 * (l1 - l3)], axis=-1)
    return n, dxi, deta


# The point law's derivatives: gradient and Hessian of W and of J in q.
_Derivatives = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]

_N, _DXI, _DETA = _p2_shape(_QP[:, 0], _QP[:, 1])  # (6 points, 6 nodes)
_EN = np.stack([_GT * (_GT - 1) / 2, _GT * (_GT + 1) / 2, 1 - _GT**2], axis=-1)  # (3, 3)
_EDN = np.stack([_GT - 0.5, _GT + 0.5, -2 * _GT], axis=-1)


class SectionModel:
    """The discretised half section for one (K, chamber fraction, beta, material, mesh h)."""

    def __init__(
        self,
        K: float,
        material: Material,
        h: float = DEFAULT_H,
        chamber_fraction: float = 0.05,
        beta_deg: float = 120.0,
    ) -> None:
        r_m, r_i = unit_section(K, chamber_fraction, beta_deg)
        self.K, self.material, self.h = K, material, h
        self.mesh: SectionMesh = build_mesh(h, r_m, r_i, beta_deg)
        m = self.mesh
        nn = len(m.nodes)
        self.nn, self.ndof = nn, 2 * nn + 2
        X = m.nodes[m.tris]  # (ne, 6, 2)
        jac = np.einsum("qk,ekd->eqd", _DXI, X), np.einsum("qk,ekd->eqd", _DETA, X)
        # J0[e,q] = [[dX/dxi, dX/deta], [dY/dxi, dY/deta]]
        j11, j21 = jac[0][..., 0], jac[0][..., 1]
        j12, j22 = jac[1][..., 0], jac[1][..., 1]
        det = j11 * j22 - j12 * j21
        if np.any(det <= 0):
            raise ModelError("mesh_h", h, "inverted element in the section mesh")
        # dN/dX = dN/dxi * dxi/dX + dN/deta * deta/dX
        ix11, ix12, ix21, ix22 = j22 / det, -j12 / det, -j21 / det, j11 / det
        self.dndx = _DXI[None] * ix11[..., None] + _DETA[None] * ix21[..., None]
        self.dndy = _DXI[None] * ix12[..., None] + _DETA[None] * ix22[..., None]
        self.wd = _QW[None] * det  # (ne, nq) reference area weights
        self.area_e = self.wd.sum(axis=1)
        t = m.tris
        self.edofs = np.hstack(
            [t, t + nn, np.full((len(t), 1), 2 * nn), np.full((len(t), 1), 2 * nn + 1)]
        )
        c = m.cavity_edges
        self.cdofs = np.hstack(
            [c, c + nn, np.full((len(c), 1), 2 * nn), np.full((len(c), 1), 2 * nn + 1)]
        )
        fixed = np.zeros(self.ndof, dtype=bool)
        fixed[m.sym_nodes] = True  # x = 0 on the symmetry line
        fixed[nn + m.centre_node] = True  # pins the vertical translation (it trades with a)
        self.free = np.flatnonzero(~fixed)
        self._pattern()
        u0 = self.initial_state()
        self.cav_area0, _ = self._cavity_integrals(u0)
        if not self.cav_area0 > 0:
            raise ModelError("mesh_h", h, "cavity wall orientation is wrong")

    def _pattern(self) -> None:
        e, c = self.edofs, self.cdofs
        rows = np.concatenate(
            [np.repeat(e, e.shape[1], axis=1).ravel(), np.repeat(c, c.shape[1], axis=1).ravel()]
        )
        cols = np.concatenate(
            [np.tile(e, (1, e.shape[1])).ravel(), np.tile(c, (1, c.shape[1])).ravel()]
        )
        self._rows, self._cols = rows, cols

    def initial_state(self) -> np.ndarray:
        u = np.zeros(self.ndof)
        u[: self.nn] = self.mesh.nodes[:, 0]
        u[self.nn : 2 * self.nn] = self.mesh.nodes[:, 1]
        u[2 * self.nn] = 1.0
        return u

    # --- point-wise material law in q = (F11, F12, F21, F22, lambda) ------------------------
    def _point(
        self, q: np.ndarray, hess: bool
    ) -> tuple[np.ndarray, np.ndarray, _Derivatives | None]:
        f1, f2, f3, f4, lam = (q[..., i] for i in range(5))
        det2 = f1 * f4 - f2 * f3
        J = det2 * lam
        bad = ~(J > 1e-8)
        Js = np.where(bad, 1.0, J)
        inv = np.sum(q * q, axis=-1)
        jm23 = Js ** (-2.0 / 3.0)
        ibar = jm23 * inv
        w, d1, d2 = self.material.psi(ibar)
        w = np.where(bad, np.inf, w)
        if not hess:
            return w, J, None
        gJ = np.stack([f4 * lam, -f3 * lam, -f2 * lam, f1 * lam, det2], axis=-1)
        HJ = np.zeros((*q.shape, 5))
        HJ[..., 0, 3] = HJ[..., 3, 0] = lam
        HJ[..., 1, 2] = HJ[..., 2, 1] = -lam
        HJ[..., 0, 4] = HJ[..., 4, 0] = f4
        HJ[..., 3, 4] = HJ[..., 4, 3] = f1
        HJ[..., 1, 4] = HJ[..., 4, 1] = -f3
        HJ[..., 2, 4] = HJ[..., 4, 2] = -f2
        gI = 2.0 * q
        r = (ibar / Js)[..., None]
        gIb = jm23[..., None] * gI - (2.0 / 3.0) * r * gJ
        outer = np.einsum
        HIb = (
            2.0 * jm23[..., None, None] * np.eye(5)
            - (2.0 / 3.0)
            * (jm23 / Js)[..., None, None]
            * (outer("...i,...j->...ij", gI, gJ) + outer("...i,...j->...ij", gJ, gI))
            + (10.0 / 9.0) * (ibar / Js**2)[..., None, None] * outer("...i,...j->...ij", gJ, gJ)
            - (2.0 / 3.0) * r[..., None] * HJ
        )
        gW = d1[..., None] * gIb
        HW = d2[..., None, None] * outer("...i,...j->...ij", gIb, gIb) + d1[..., None, None] * HIb
        return w, J, (gW, HW, gJ, HJ)

    def _cavity_integrals(self, u: np.ndarray) -> tuple[float, float]:
        c = self.mesh.cavity_edges
        xs, ys = u[c], u[self.nn + c]
        x = xs @ _EN.T
        y = ys @ _EN.T
        dy = ys @ _EDN.T
        return float(np.sum(_GW * x * dy)), float(np.sum(_GW * x * y * dy))

    def energy(self, u: np.ndarray, p: float) -> float:
        """Pi(u) for the half section; +inf where the state is inadmissible (J <= 0, locked)."""
        q, _ = self._kinematics(u)
        w, J, _ = self._point(q, hess=False)
        theta = np.sum(self.wd * J, axis=1) / self.area_e
        e = np.sum(self.wd * w) + 0.5 * BULK * np.sum(self.area_e * (theta - 1.0) ** 2)
        a_c, s_c = self._cavity_integrals(u)
        nn = self.nn
        return float(e - p * (u[2 * nn] * a_c + u[2 * nn + 1] * s_c))

    def _kinematics(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t, nn = self.mesh.tris, self.nn
        x, y = u[t], u[nn + t]  # (ne, 6)
        yq = np.einsum("qk,ek->eq", _N, y)
        lam = u[2 * nn] + u[2 * nn + 1] * yq
        q = np.stack(
            [
                np.einsum("eqk,ek->eq", self.dndx, x),
                np.einsum("eqk,ek->eq", self.dndy, x),
                np.einsum("eqk,ek->eq", self.dndx, y),
                np.einsum("eqk,ek->eq", self.dndy, y),
                lam,
            ],
            axis=-1,
        )
        return q, yq

    def assemble(self, u: np.ndarray, p: float) -> tuple[float, np.ndarray, sp.csr_matrix]:
        """Energy, gradient and exact Hessian at state u and normalised pressure p = P/mu."""
        nn, ne = self.nn, len(self.mesh.tris)
        q, yq = self._kinematics(u)
        w, J, extra = self._point(q, hess=True)
        assert extra is not None  # asked for with hess=True
        gW, HW, gJ, HJ = extra
        nq = _N.shape[0]
        D = np.zeros((ne, nq, 5, 14))
        D[:, :, 0, 0:6] = self.dndx
        D[:, :, 1, 0:6] = self.dndy
        D[:, :, 2, 6:12] = self.dndx
        D[:, :, 3, 6:12] = self.dndy
        D[:, :, 4, 6:12] = u[2 * nn + 1] * _N[None]
        D[:, :, 4, 12] = 1.0
        D[:, :, 4, 13] = yq
        wd = self.wd
        lam_bn = np.zeros((nq, 14, 14))  # d2 lambda / (db dy_k) = N_k
        lam_bn[:, 13, 6:12] = _N
        lam_bn[:, 6:12, 13] = _N
        ge = np.einsum("eq,eqki,eqk->ei", wd, D, gW)
        He = np.einsum("eq,eqki,eqkl,eqlj->eij", wd, D, HW, D, optimize=True) + np.einsum(
            "eq,eq,qij->eij", wd, gW[..., 4], lam_bn
        )
        theta = np.sum(wd * J, axis=1) / self.area_e
        gje = np.einsum("eq,eqki,eqk->ei", wd, D, gJ)
        Hje = np.einsum("eq,eqki,eqkl,eqlj->eij", wd, D, HJ, D, optimize=True) + np.einsum(
            "eq,eq,qij->eij", wd, gJ[..., 4], lam_bn
        )
        dth = (theta - 1.0)[:, None]
        ge = ge + BULK * dth * gje
        He = (
            He
            + (BULK / self.area_e)[:, None, None] * np.einsum("ei,ej->eij", gje, gje)
            + BULK * dth[..., None] * Hje
        )
        energy = np.sum(wd * w) + 0.5 * BULK * np.sum(self.area_e * (theta - 1.0) ** 2)
        gc, Hc, vol = self._cavity_terms(u)
        energy -= p * vol
        g = np.zeros(self.ndof)
        np.add.at(g, self.edofs.ravel(), ge.ravel())
        np.add.at(g, self.cdofs.ravel(), -p * gc.ravel())
        data = np.concatenate([He.ravel(), (-p * Hc).ravel()])
        H = sp.csr_matrix((data, (self._rows, self._cols)), shape=(self.ndof, self.ndof))
        return float(energy), g, H

    def _cavity_terms(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Gradient/Hessian of V = a*A + b*S per cavity edge (8 dofs: x s,e,m; y s,e,m; a; b)."""
        c, nn = self.mesh.cavity_edges, self.nn
        a, b = u[2 * nn], u[2 * nn + 1]
        xs, ys = u[c], u[nn + c]
        x, y, dy = xs @ _EN.T, ys @ _EN.T, ys @ _EDN.T  # (nc, 3 gauss)
        N, dN, w = _EN[None], _EDN[None], _GW[None, :, None]
        dA_dx = np.sum(w * N * dy[..., None], axis=1)
        dA_dy = np.sum(w * x[..., None] * dN, axis=1)
        dS_dx = np.sum(w * N * (y * dy)[..., None], axis=1)
        dS_dy = np.sum(w * x[..., None] * (N * dy[..., None] + y[..., None] * dN), axis=1)
        A = np.sum(_GW * x * dy, axis=1)
        S = np.sum(_GW * x * y * dy, axis=1)
        nc = len(c)
        g = np.zeros((nc, 8))
        g[:, 0:3] = a * dA_dx + b * dS_dx
        g[:, 3:6] = a * dA_dy + b * dS_dy
        g[:, 6], g[:, 7] = A, S
        H = np.zeros((nc, 8, 8))
        wq = _GW[None, :, None, None]
        NdN = np.einsum("gk,gl->gkl", _EN, _EDN)[None]
        xy = a * np.sum(wq * NdN, axis=1) + b * np.sum(
            wq
            * (
                np.einsum("gk,gl->gkl", _EN, _EN)[None] * dy[..., None, None]
                + NdN * y[..., None, None]
            ),
            axis=1,
        )
        yy = b * np.sum(wq * x[..., None, None] * (NdN + NdN.transpose(0, 1, 3, 2)), axis=1)
        H[:, 0:3, 3:6] = xy
        H[:, 3:6, 0:3] = xy.transpose(0, 2, 1)
        H[:, 3:6, 3:6] = yy
        H[:, 6, 0:3] = H[:, 0:3, 6] = dA_dx
        H[:, 6, 3:6] = H[:, 3:6, 6] = dA_dy
        H[:, 7, 0:3] = H[:, 0:3, 7] = dS_dx
        H[:, 7, 3:6] = H[:, 3:6, 7] = dS_dy
        return g, H, float(a * A.sum() + b * S.sum())
