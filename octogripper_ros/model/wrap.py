"""Level 4 on a round object: the rod of rod.py with its suckers, pressed onto a rigid disc.

One scene answers both what the task commands for an object of radius r (the wrap pressure)
and what the simulated board counts (suckers touching at the current inflation pressure).

Scene. Base clamped at its taper heading (frame of shape.py; the rod line is the sucker-side
skin). The suckers sit on the skin at the paper's stations z_j, their faces on the skin's
normal at a standoff h_j = x_j - R_o(z_j) (the layout of "Octopus Arm-Inspired Tapered Soft
Actuators with Suckers for Improved Grasping", sucker section). A rigid disc of radius r is
laid on the base sucker (at 0 kPa its surface touches sucker 1's face, its centre on the
unbent skin normal there) and pressed onto the arm along that normal by a light force
``press_n`` (1 N: set down by hand or by its weight); it is free to move along that line, so
an arm curled tighter than the object lifts it off its middle suckers, as a real arm does.

Suckers are soft (Dragon Skin FX-Pro, E = 250 kPa): each is a spring of its cup, an annulus
between its inner and outer diameters f_j and d_j and as tall as its infundibulum e_j,
k_j = E A_j / e_j (a solid annulus: an upper bound on a real cup's stiffness); past a stroke
of e_j the cup has bottomed out and a stiff penalty takes over. A sucker touches while its
rim is pressed on the object (compression > 0) and faces it. The skin's nodes also meet the
disc (stiff penalty), contact is frictionless, pressure is continued in STEP_KPA steps
(halved where Newton needs it), and no Newton step moves a node or the disc more than 2 mm.

Best (wrap) pressure: the middle of the widest pressure window in which all but at most one
of the most suckers touch. No self-contact: the pressure range is limits.pressure_limit's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from octogripper_ros.model.calibration import CURVATURE_GAIN
from octogripper_ros.model.errors import ConvergenceError, ModelError, require_finite
from octogripper_ros.model.geometry import Design, sucker_layout
from octogripper_ros.model.limits import check_pressure_path, pressure_limit
from octogripper_ros.model.rod import N_SEG, Rod
from octogripper_ros.model.suckers import SUCKER_E_KPA, Suckers

PRESS_N = 1.0  # force laying the object on the arm
STEP_KPA = 2.5  # continuation step (and the grid of wrap_pressure_kpa)
MIN_TOUCHING = 3  # an object fewer suckers than this ever touch is not held
MAX_MOVE_MM = 2.0
R_MAX_MM = 1e4
MAX_ZIP = 40  # sealing passes per pressure
SCENE_VERSION = 2  # bump when the scene changes in a way model_constants() does not show


def model_constants() -> dict[str, float]:
    """What a table of this scene's answers depends on (stored with it, checked on load)."""
    return {
        "press_n": PRESS_N,
        "sucker_e_kpa": SUCKER_E_KPA,
        "step_kpa": STEP_KPA,
        "min_touching": float(MIN_TOUCHING),
        "n_seg": float(N_SEG),
        "gain": CURVATURE_GAIN,
        "version": float(SCENE_VERSION),
    }


@dataclass(frozen=True)
class WrapResult:
    pressure_kpa: float
    held: bool  # some connected sucker holds the object (else it has been pushed off)
    touching: np.ndarray  # bool per sucker (layout order, base first): rim pressed on it
    compression_mm: np.ndarray  # per sucker (0 where it does not touch)
    sucker_force_n: np.ndarray  # per sucker
    touching_connected: int  # touching suckers on the vacuum channel
    skin_contact: np.ndarray  # bool per node (N_SEG + 1): the skin itself on the object
    normal_force_n: float  # suckers + skin
    lift_mm: float  # how far the arm pushed the object off its 0 kPa place (along the press)
    xy_mm: np.ndarray  # (N_SEG + 1, 2) inner line, base to tip
    centre_mm: tuple[float, float]
    object_radius_mm: float


@dataclass(frozen=True)
class WrapPath:
    """A loading path and its best pressure."""

    design: Design
    results: tuple[WrapResult, ...]
    connected: int  # suckers on the vacuum channel

    @property
    def pressures_kpa(self) -> np.ndarray:
        return np.array([w.pressure_kpa for w in self.results])

    @property
    def counts(self) -> np.ndarray:
        return np.array([w.touching_connected for w in self.results])

    def best_window(self) -> tuple[float, float, int]:
        return best_window(self.pressures_kpa, self.counts)

    @property
    def best_kpa(self) -> float:
        lo, hi, _ = self.best_window()
        return 0.5 * (lo + hi)


def best_window(pressures: np.ndarray, counts: np.ndarray) -> tuple[float, float, int]:
    """(low, high, most): the widest run of pressures with at least all but one of the most
    suckers touching (one sucker more or less is within the model's resolution: a single grid
    point would make the best pressure jump with it)."""
    c, p = np.asarray(counts), np.asarray(pressures, dtype=float)
    top = int(c.max())
    good = c >= max(top - 1, 1)
    best = (float(p[0]), float(p[0]), -1.0)
    i = 0
    while i < len(c):
        if good[i]:
            j = i
            while j + 1 < len(c) and good[j + 1]:
                j += 1
            if p[j] - p[i] > best[2]:
                best = (float(p[i]), float(p[j]), float(p[j] - p[i]))
            i = j + 1
        else:
            i += 1
    return best[0], best[1], top


class _DiscRod(Rod):
    """Rod + suckers against a disc that slides along one line; unknowns (theta, q)."""

    n_extra = 1

    def __init__(self, design: Design, n: int, r: float, press_n: float, anchor: int = 0) -> None:
        super().__init__(design, n)
        self.sk = Suckers(design, self.dz, self.n)
        self.radius, self.press = r, press_n
        self.pull = np.zeros(self.sk.m)  # suction of the sealed suckers (N)
        f = self.faces(np.full(n, self.th_clamp))[0]
        # the line of the unbent arm's connected sucker faces; the object is laid on it at
        # the anchor sucker and pressed along its normal (a flat object meets every face)
        last = int(np.flatnonzero(self.sk.active)[-1])
        t = (f[last] - f[0]) / np.hypot(*(f[last] - f[0]))
        self.m_dir: npt.NDArray[np.float64] = np.array([-t[1], t[0]])  # toward the sucker side
        self.c0: npt.NDArray[np.float64] = f[anchor] + r * self.m_dir

    def centre(self, q: float) -> npt.NDArray[np.float64]:
        return self.c0 + q * self.m_dir

    def faces(self, th: np.ndarray) -> tuple[np.ndarray, ...]:
        """Sucker faces (m, 2), their normals, and d/dtheta, d2/dtheta2 of x and y (m, n)."""
        sk, ell = self.sk, self.ell
        nodes = self.nodes(th)
        tk = th[sk.seg]
        a = sk.frac * (ell / self.dz)
        ct, st = np.cos(tk), np.sin(tk)
        f = (
            nodes[sk.seg]
            + (a * ct - sk.h * st)[:, None] * [1, 0]
            + (a * st + sk.h * ct)[:, None] * [0, 1]
        )
        nrm = np.column_stack([-st, ct])
        cs, sn = ell * np.cos(th), ell * np.sin(th)
        jx, jy = sk.mask * -sn, sk.mask * cs
        hx, hy = sk.mask * -cs, sk.mask * -sn
        rows = np.arange(sk.m)
        jx[rows, sk.seg] = -a * st - sk.h * ct
        jy[rows, sk.seg] = a * ct - sk.h * st
        hx[rows, sk.seg] = -a * ct + sk.h * st
        hy[rows, sk.seg] = -a * st - sk.h * ct
        return f, nrm, jx, jy, hx, hy

    def _points(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        """Every contact point: sucker faces then skin nodes 1..n."""
        th = x[: self.n]
        f, _, fjx, fjy, fhx, fhy = self.faces(th)
        nx, ny, nhx, nhy = self.node_jacobians(th)
        pts = np.vstack([f, self.nodes(th)[1:]])
        return (
            pts,
            np.vstack([fjx, nx]),
            np.vstack([fjy, ny]),
            np.vstack([fhx, nhx]),
            np.vstack([fhy, nhy]),
        )

    def compressions(self, x: np.ndarray) -> npt.NDArray[np.float64]:
        pts = self._points(x)[0]
        centre_distance: npt.NDArray[np.float64] = np.hypot(*(pts - self.centre(float(x[-1]))).T)
        return self.radius - centre_distance

    def _spring(self, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Energy, dE/ddelta, d2E/ddelta2 of every point at compression delta (> 0)."""
        m = self.sk.m
        k = np.concatenate([self.sk.k, np.full(len(delta) - m, self.k_n)])
        stroke = np.concatenate([self.sk.stroke, np.zeros(len(delta) - m)])
        soft = np.minimum(delta, stroke)
        hard = np.maximum(delta - stroke, 0.0)
        e = 0.5 * k * soft**2 + k * stroke * hard * (soft >= stroke) + 0.5 * self.k_n * hard**2
        de = k * soft + self.k_n * hard
        d2 = np.where(delta <= stroke, k, self.k_n)
        return e, de, d2

    def contact(self, x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Springs of the points pressed into the disc, the sealed suckers' suction (energy
        -F_j delta_j, whatever the gap: the cup pulls until it peels) and the press on the
        disc (energy press * q)."""
        n = self.n
        pts, jx, jy, hx, hy = self._points(x)
        v = pts - self.centre(float(x[-1]))
        rho = np.hypot(v[:, 0], v[:, 1])
        delta = self.radius - rho
        pull = np.concatenate([self.pull, np.zeros(len(delta) - self.sk.m)])
        E = self.press * float(x[-1])
        g = np.zeros(n + 1)
        g[-1] = self.press
        H = np.zeros((n + 1, n + 1))
        act = (delta > 0) | (pull > 0)
        if not np.any(act):
            return E, g, H
        u = v[act] / rho[act, None]
        e, de, d2 = (a[act] for a in self._spring(np.maximum(delta, 0.0)))
        d2 = np.where(delta[act] > 0, d2, 0.0)
        de = de - pull[act]  # dE/ddelta
        G = np.zeros((int(act.sum()), n + 1))  # d rho / d x (q moves the centre along m_dir)
        G[:, :n] = u[:, :1] * jx[act] + u[:, 1:] * jy[act]
        G[:, n] = -(u @ self.m_dir)
        jvx = np.hstack([jx[act], -np.full((len(u), 1), self.m_dir[0])])
        jvy = np.hstack([jy[act], -np.full((len(u), 1), self.m_dir[1])])
        w = de / rho[act]
        # E(delta), delta = r - rho: grad = -E' G, Hess = E'' G G^T - E' Hess(rho)
        hess_rho = (jvx.T * w) @ jvx + (jvy.T * w) @ jvy - (G.T * w) @ G
        diag = np.concatenate([de @ (u[:, :1] * hx[act] + u[:, 1:] * hy[act]), [0.0]])
        E += float(e.sum() - pull[act] @ delta[act])
        g -= G.T @ de
        H += (G.T * d2) @ G - hess_rho - np.diag(diag)
        return E, g, H

    def limit_step(self, x: np.ndarray, d: np.ndarray) -> np.ndarray:
        th, dth = x[: self.n], d[: self.n]
        step = self.ell * np.column_stack([-np.sin(th), np.cos(th)]) * dth[:, None]
        move = max(float(np.max(np.hypot(*np.cumsum(step, axis=0).T))), abs(float(d[-1])))
        return d if move <= MAX_MOVE_MM else d * (MAX_MOVE_MM / move)

    def contact_summary(self, x: np.ndarray) -> str:
        c = self.compressions(x)
        return (
            f"{int(np.count_nonzero(c[: self.sk.m] > 0))} suckers and "
            f"{int(np.count_nonzero(c[self.sk.m :] > 0))} skin nodes on the object"
        )

    def released(self, p: float) -> WrapResult:
        """The object pushed off the arm (no sucker holds it): the free arm at p."""
        self.law(p)
        xy = self.nodes(self.rest_angles())
        m = self.sk.m
        return WrapResult(
            pressure_kpa=p,
            held=False,
            touching=np.zeros(m, dtype=bool),
            compression_mm=np.zeros(m),
            sucker_force_n=np.zeros(m),
            touching_connected=0,
            skin_contact=np.zeros(self.n + 1, dtype=bool),
            normal_force_n=0.0,
            lift_mm=math.inf,
            xy_mm=xy,
            centre_mm=(math.nan, math.nan),
            object_radius_mm=self.radius,
        )

    def touching(self, x: np.ndarray) -> npt.NDArray[np.bool_]:
        """Suckers whose rim is pressed on the object and faces it."""
        f, nrm = self.faces(x[: self.n])[:2]
        facing: npt.NDArray[np.bool_] = (
            np.einsum("ij,ij->i", self.centre(float(x[-1])) - f, nrm) > 0
        )
        return (self.compressions(x)[: self.sk.m] > 0) & facing

    def settle(self, x: np.ndarray) -> np.ndarray:
        """Equilibrium at the current law with the vacuum on: every connected sucker that
        touches seals and pulls; a sealed one the arm has pulled off (rim lifted against its
        suction) lets go; repeated until the sealed set stops changing (zipping)."""
        for _ in range(MAX_ZIP):
            x = self.solve(x)
            sealed = self.touching(x) & self.sk.active
            if np.array_equal(sealed, self.pull > 0):
                break
            self.pull = np.where(sealed, self.sk.suction, 0.0)
        return x

    def result(self, x: np.ndarray, p: float) -> WrapResult:
        th, q = x[: self.n], float(x[-1])
        delta = self.compressions(x)
        c = self.centre(q)
        m = self.sk.m
        d_s = np.maximum(delta[:m], 0.0)
        touching = self.touching(x)
        _, de, _ = self._spring(np.maximum(delta, 0.0))
        force = np.where(delta > 0, de, 0.0)
        if not np.all(np.isfinite(force)) or not math.isfinite(q):
            raise ConvergenceError("pressure_kpa", p, "non-finite contact on the object")
        return WrapResult(
            pressure_kpa=p,
            held=bool(np.any(touching & self.sk.active)),
            touching=touching,
            compression_mm=np.where(touching, d_s, 0.0),
            sucker_force_n=force[:m],
            touching_connected=int(np.count_nonzero(touching & self.sk.active)),
            skin_contact=np.concatenate([[False], delta[m:] > 0]),
            normal_force_n=float(force.sum()),
            lift_mm=q,
            xy_mm=self.nodes(th),
            centre_mm=(float(c[0]), float(c[1])),
            object_radius_mm=self.radius,
        )


def _check_radius(object_radius_mm: float) -> float:
    r = require_finite("object_radius_mm", object_radius_mm)
    if r <= 0:
        raise ModelError("object_radius_mm", object_radius_mm, "must be positive")
    if r > R_MAX_MM:
        raise ModelError("object_radius_mm", object_radius_mm, f"must be <= {R_MAX_MM:g} mm")
    return r


def wrap_contact(
    design: Design,
    pressures_kpa: float | list[float],
    object_radius_mm: float,
    press_n: float = PRESS_N,
    n_seg: int = N_SEG,
    anchor: int = 0,
) -> list[WrapResult]:
    """The arm and its suckers on the object at each pressure (one path from 0, ascending)."""
    r = _check_radius(object_radius_mm)
    if not 0.0 < require_finite("press_n", press_n) <= 50.0:
        raise ModelError("press_n", press_n, "the force laying the object on must be in (0, 50] N")
    if not 10 <= n_seg <= 400:
        raise ModelError("n_seg", n_seg, "rod segments must be in [10, 400]")
    targets = check_pressure_path(design, pressures_kpa)
    rod = _DiscRod(design, n_seg, r, press_n, anchor)
    x = np.append(rod.rest_angles(), 0.0)
    out: list[WrapResult] = []
    p, first, off = 0.0, True, False
    for target in targets:
        step = STEP_KPA
        while not off and (p < target - 1e-9 or first):
            p_try = p if first else min(p + step, float(target))
            rod.law(p_try)
            pull = rod.pull.copy()
            try:
                x_new = rod.settle(x)
            except ConvergenceError as exc:
                rod.pull = pull
                if step <= STEP_KPA / 64 and not first and x[-1] > 0.0:
                    # the arm has been pushing the object off its place and the equilibrium
                    # branch ends (a fold): the object springs off, it is not held past here
                    off = True
                    break
                if first or step <= STEP_KPA / 64:
                    raise ConvergenceError(
                        "pressure_kpa",
                        round(p_try, 3),
                        f"on the object, with the pressure step cut to {step:g} kPa: {exc.reason}",
                    ) from None
                step /= 2.0
                continue
            x, p, step, first = x_new, p_try, min(2.0 * step, STEP_KPA), False
            off = not bool(np.any(rod.touching(x) & rod.sk.active))
        out.append(rod.result(x, float(target)) if not off else rod.released(float(target)))
    return out


def wrap_path(
    design: Design, object_radius_mm: float, press_n: float = PRESS_N, step_kpa: float = STEP_KPA
) -> WrapPath:
    """The loading path on a step_kpa grid from 0 to the model's pressure limit (cached: the
    simulated board and the task ask for the same object)."""
    r = _check_radius(object_radius_mm)
    if not 0.5 <= require_finite("step_kpa", step_kpa) <= 50.0:
        raise ModelError("step_kpa", step_kpa, "must be in [0.5, 50] kPa")
    return _wrap_path(design, r, float(press_n), float(step_kpa))


@lru_cache(maxsize=32)
def _wrap_path(design: Design, r: float, press_n: float, step_kpa: float) -> WrapPath:
    top = pressure_limit(design).kpa
    grid = [*np.arange(0.0, top - 1e-9, step_kpa), top]
    res = wrap_contact(design, grid, r, press_n)
    return WrapPath(design, tuple(res), int(np.count_nonzero(sucker_layout(design).active)))


def wrap_pressure_kpa(
    design: Design, object_radius_mm: float, press_n: float = PRESS_N
) -> tuple[float, WrapPath]:
    """Best pressure for this object (middle of the widest window with all but at most one of
    the most suckers touching) and the path behind it; ModelError(object_radius_mm) if fewer than
    MIN_TOUCHING suckers ever touch it."""
    r = _check_radius(object_radius_mm)
    lay = sucker_layout(design)
    smallest = float(np.min(lay.outer_diameter_mm[lay.active])) / 2
    if r < smallest:
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"cannot be held: smaller than the arm's smallest connected sucker (radius "
            f"{smallest:.1f} mm)",
        )
    path = wrap_path(design, r, float(press_n))
    lo, hi, top = path.best_window()
    if top < MIN_TOUCHING:
        raise ModelError(
            "object_radius_mm",
            object_radius_mm,
            f"cannot be held: at no pressure up to {path.pressures_kpa[-1]:.0f} kPa do more "
            f"than {top} of the {path.connected} connected suckers touch it (need "
            f"{MIN_TOUCHING})",
        )
    return 0.5 * (lo + hi), path


def best_pressure_kpa(design: Design, object_radius_mm: float) -> float:
    """The wrap pressure the task commands for an object of this radius (object_radius_mm):
    wrap_pressure_kpa's answer, the same scene the simulated board counts suckers with
    (solved once per arm and object, cached). ModelError(object_radius_mm) where too few
    suckers ever touch the object."""
    return wrap_pressure_kpa(design, object_radius_mm)[0]
