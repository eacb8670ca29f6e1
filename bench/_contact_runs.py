"""The runs of bench/contact_detection.py: settings swept, scenes, and the two kinds of run.

Latency runs (`latency_task`) step the simulated board's physics at 1 kHz through a sheet scene
and record when the suckers touch; noise-only runs (`noise_task`) feed a settled line to a
detector and count false decisions. Each returns parts that add up across runs (`add`), so a
pool of workers can share the work; seeds come from the task's key, not the scheduling.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from octogripper_ros.sim.factory import make_world
from octogripper_ros.sim.grippers import gripper_params
from octogripper_ros.sim.scene import Scene, SceneContact, SceneContactState, scene_from_dict
from octogripper_ros.sim.world import SimWorld
from octogripper_ros.task.contact import (
    ContactConfig,
    ContactDetector,
    ContactEventKind,
    ContactState,
)
from octogripper_ros.task.profiles import load_profile

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "config" / "profiles" / "alpha_4_5.yaml"
GRIPPER = gripper_params("alpha_4_5")

NOISES = (0.1, 0.3, 0.6, 1.0, 2.0)  # kPa; 0.3 is SensorParams' default (the sim's board)
SIM_NOISE = 0.3
GOAL_MS = 10.0
GOAL_NOISE_S = 1e4
VACUUM_ON_KPA = -80.0
DELAY_S = (1.5, 2.5)  # touch after vacuum-on; the detector is armed by ~1.3 s
SEAL_S = 0.02  # sheet.yaml's sealing ramp
AFTER_TOUCH_S = 0.2  # no decision by then: missed
WORLD_S = 5.0  # noise-only runs: full physics this long, then the sensor model alone
RUN_MAX_S = 1000.0  # longer noise-only totals are split into independent runs of this length
CHUNK = 100_000  # samples generated per numpy call

DEFAULTS = load_profile(PROFILE)[1]


@dataclass(frozen=True)
class Setting:
    name: str
    cfg: ContactConfig

    @property
    def is_default(self) -> bool:
        return self.cfg == DEFAULTS

    def threshold_kpa(self, sigma: float) -> float:
        """Nominal seal drop at a learned noise equal to the true sigma."""
        return max(self.cfg.seal_drop_kpa, self.cfg.noise_k * sigma)


def _knob(noise_k: float, samples: int, span_s: float) -> ContactConfig:
    # A small floor (0.15 kPa) so the threshold is noise_k learned sigmas at every noise level,
    # and the same settings trace the trade-off at each; lost_drop must stay below seal_drop.
    return replace(
        DEFAULTS,
        seal_drop_kpa=0.15,
        lost_drop_kpa=0.1,
        noise_k=noise_k,
        seal_debounce_samples=samples,
        seal_debounce_s=span_s,
    )


# Aggressive -> conservative. Debounce spans are (samples - 1) periods at 1 kHz.
SETTINGS: tuple[Setting, ...] = (
    Setting("k2 n2", _knob(2.0, 2, 0.001)),
    Setting("k3 n1", _knob(3.0, 1, 0.0)),
    Setting("k3 n2", _knob(3.0, 2, 0.001)),
    Setting("k4 n2", _knob(4.0, 2, 0.001)),
    Setting("k5 n2", _knob(5.0, 2, 0.001)),
    Setting("k6 n3", _knob(6.0, 3, 0.002)),
    Setting("k8 n4", _knob(8.0, 4, 0.003)),
    Setting("DEFAULTS", DEFAULTS),
)
DEFAULT_IDX = len(SETTINGS) - 1


def _seed(*key: int) -> int:
    """Deterministic seed from a task key (independent of process scheduling)."""
    return int(np.random.SeedSequence(list(key)).generate_state(1)[0] % (2**31))


class _TouchClock(SceneContact):
    """SceneContact that records the sub-step at which the suckers touch (sealing starts)."""

    touched_at: float | None = None

    def update(
        self, now: float, vacuum_on: bool, vacuum_kpa: float, inflation_kpa: float = 0.0
    ) -> float:
        fraction = super().update(now, vacuum_on, vacuum_kpa, inflation_kpa)
        if self.touched_at is None and self.state in (
            SceneContactState.SEALING,
            SceneContactState.SEALED,
        ):
            self.touched_at = now
        return fraction


def _world(scene: Scene, sigma: float, seed: int) -> SimWorld:
    world = make_world(GRIPPER, scene, sigma, seed)
    world.contact = _TouchClock(scene, GRIPPER.alpha_deg)  # before any step: nothing lost
    world.advance_to(0.0)
    world.vacuum.level_kpa = VACUUM_ON_KPA  # vacuum on at t = 0
    return world


def _sheet(delay_s: float) -> Scene:
    return scene_from_dict(
        {
            "name": "bench_sheet",
            "object": {
                "surface": "smooth",
                "weight_n": 0.05,
                "contact_delay_s": delay_s,
                "seal_duration_s": SEAL_S,
            },
        }
    )


EMPTY = scene_from_dict({"name": "bench_empty", "object": None})


# -- latency ---------------------------------------------------------------------------------
@dataclass
class LatencyPart:
    latencies_s: list[float]
    samples: list[int]  # evidence samples of each decision
    missed: int = 0
    early: int = 0
    direct: int = 0  # decided by the direct-seal path (open level never learned)

    def add(self, other: LatencyPart) -> None:
        self.latencies_s += other.latencies_s
        self.samples += other.samples
        self.missed += other.missed
        self.early += other.early
        self.direct += other.direct


def _first_seal(cfg: ContactConfig, t: list[float], v: list[float]) -> tuple[float, int, bool]:
    det = ContactDetector(cfg)
    det.start(0.0)
    upd = det.update
    for ti, vi in zip(t, v, strict=True):
        ev = upd(ti, vi)
        if ev is not None and ev.kind is ContactEventKind.SEALED:
            return ev.t, ev.samples, ev.baseline_kpa is None
    return math.nan, 0, False


def latency_task(args: tuple[int, list[int]]) -> dict[tuple[int, int, int], LatencyPart]:
    """Scenes `scenes` at noise NOISES[i_noise]: every setting at 1 kHz, the defaults at 100 Hz."""
    i_noise, scenes = args
    sigma = NOISES[i_noise]
    parts: dict[tuple[int, int, int], LatencyPart] = {}
    for i_scene in scenes:
        # Same delay and world seed at every sigma: common random numbers across the curves.
        delay = float(np.random.default_rng(_seed(1, i_scene)).uniform(*DELAY_S))
        world = _world(_sheet(delay), sigma, _seed(2, i_scene))
        assert isinstance(world.contact, _TouchClock)
        t: list[float] = []
        v: list[float] = []
        k = 0
        while world.contact.touched_at is None or t[-1] < world.contact.touched_at + AFTER_TOUCH_S:
            k += 1
            tk = k / 1000.0
            world.advance_to(tk)
            t.append(tk)
            v.append(world.read_vacuum_kpa())
        touch = world.contact.touched_at
        runs = [(1000, i, t, v) for i in range(len(SETTINGS))]
        # 100 Hz telemetry: every 10th sample of the same physics (k/1000 == (k/10)/100 exactly).
        runs.append((100, DEFAULT_IDX, t[9::10], v[9::10]))
        for rate, i_set, tt, vv in runs:
            part = parts.setdefault((rate, i_noise, i_set), LatencyPart([], []))
            t_dec, n, direct = _first_seal(SETTINGS[i_set].cfg, tt, vv)
            if math.isnan(t_dec):
                part.missed += 1
            elif t_dec < touch:
                part.early += 1
            else:
                # Round off float noise: touch and samples lie on the 0.5 ms sub-step grid.
                part.latencies_s.append(round(t_dec - touch, 6))
                part.samples.append(n)
                part.direct += direct
    return parts


# -- noise-only ------------------------------------------------------------------------------
@dataclass
class NoisePart:
    seconds: float = 0.0
    armed_s: float = 0.0
    count: int = 0  # false seals (open line) or false losts (sealed line)
    startup: int = 0  # of which in the first WORLD_S s (pull-down and its tail)
    stuck: int = 0  # false seals not followed by a lost within STUCK_S: detector restarted

    def add(self, other: NoisePart) -> None:
        self.seconds += other.seconds
        self.armed_s += other.armed_s
        self.count += other.count
        self.startup += other.startup
        self.stuck += other.stuck


STUCK_S = 1.0


def noise_task(args: tuple[str, int, int, int, float, int]) -> tuple[tuple, NoisePart]:
    """One independent noise-only run: vacuum-on, `seconds` of line, every sample to a detector.

    After a false seal the detector normally re-arms by itself (`lost`: back at the open
    level). If it has not within STUCK_S it is restarted (as cycling the vacuum would), so one
    stuck decision does not hide the rest of the run; the armed time excludes the stuck time.
    """
    kind, rate, i_noise, i_set, seconds, run = args
    sigma = NOISES[i_noise]
    sealed = kind == "lost"
    world = _world(_sheet(2.0) if sealed else EMPTY, sigma, _seed(3, rate, i_noise, i_set, run))
    det = ContactDetector(SETTINGS[i_set].cfg)
    det.start(0.0)
    upd = det.update
    wrong = ContactEventKind.LOST if sealed else ContactEventKind.SEALED
    armed = ContactState.SEALED if sealed else ContactState.OPEN  # the state that can err
    part = NoisePart(seconds=seconds)
    state, since = det.state, 0.0
    check_at = math.inf  # when to look whether a false seal re-armed

    def feed(ts: Iterable[float], vs: Iterable[float]) -> None:
        nonlocal state, since, check_at
        for ti, vi in zip(ts, vs, strict=True):
            if ti >= check_at:
                check_at = math.inf
                if det.state is ContactState.SEALED:
                    part.stuck += 1
                    det.start(ti)
            ev = upd(ti, vi)
            if ev is not None and ev.kind is wrong:
                part.count += 1
                part.startup += ti <= WORLD_S
                if not sealed:
                    check_at = ti + STUCK_S
            if det.state is not state:  # every state change comes with an event or a restart
                if state is armed:
                    part.armed_s += ti - since
                state, since = det.state, ti

    n_total = round(seconds * rate)
    n_world = min(n_total, round(WORLD_S * rate))
    ts = [k / rate for k in range(1, n_world + 1)]
    vs = []
    for tk in ts:
        world.advance_to(tk)
        vs.append(world.read_vacuum_kpa())
    feed(ts, vs)
    # Settled: continue with SimWorld.read_vacuum_kpa's sensor model on the constant line.
    level = world.vacuum.pressure_kpa + world.vacuum_sensor.offset_kpa
    rng = np.random.default_rng(_seed(4, rate, i_noise, i_set, run))
    k0 = n_world + 1
    while k0 <= n_total:
        n = min(CHUNK, n_total - k0 + 1)
        tt = (np.arange(k0, k0 + n) / rate).tolist()
        feed(tt, (level + sigma * rng.standard_normal(n)).tolist())
        k0 += n
    if state is armed:
        part.armed_s += n_total / rate - since
    return (kind, rate, i_noise, i_set), part


def noise_runs(kind: str, rate: int, i_noise: int, i_set: int, total_s: float) -> list[tuple]:
    n = max(1, math.ceil(total_s / RUN_MAX_S))
    return [(kind, rate, i_noise, i_set, total_s / n, r) for r in range(n)]
