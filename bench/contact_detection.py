"""Contact detection on the simulated vacuum line: seal latency against false seals.

    python bench/contact_detection.py [--quick] [--jobs 2] [--scenes N] [--noise-s S]

Signal: the simulated board's own physics (`sim.world.SimWorld`, gripper alpha_4_5), stepped
in simulated time and read at the telemetry rate with `read_vacuum_kpa()` (sensor noise sigma).

Latency: N scenes whose suckers touch a sheet a random 1.5..2.5 s after vacuum-on (seal ramp
`seal_duration_s` = 20 ms, as config/scenes/sheet.yaml). TRUE SEAL = the moment the suckers
touch, i.e. the physics sub-step at which the scene enters its sealing ramp (sealed fraction
starts to rise from 0); latency = timestamp of the sample on which the detector decides
`sealed` minus that. A seal decided before the touch is "early" (a false seal during
pull-down / open line); none within 0.2 s of the touch is "missed".

False seals: noise-only lines (scene `object: null`). The first 5 s (vacuum-on, pull-down,
learning, the tail of the pull-down) are stepped in the full SimWorld; after that the line is
settled and constant (no leak or drift in the sim), so the rest is generated directly from the
same sensor model SimWorld.read_vacuum_kpa uses (line level + offset + sigma * N(0, 1)) in numpy
chunks - same numbers, ~no physics cost. The detector sees every sample. Rates are per hour of
time the detector was armed (state `open`); zero counts are reported as the bound 3600/T per
hour (the 95 % Poisson bound is 3x that). False `lost` on a sealed line: the same with a sheet
scene that seals at 2 s and holds.

Figures, not a test: prints tables and a PASS/MISS verdict for the shipped defaults
(config/profiles/alpha_4_5.yaml), writes bench/out/contact_detection.png (left: median latency
against false seals per hour, one curve per noise level; right: share of scenes sealed before
the touch, per setting), exits 0. Full run ~3 min on 2 shared cores; --quick ~25 s.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Iterable
from dataclasses import dataclass, replace
from multiprocessing import Pool
from pathlib import Path

import numpy as np

from octogripper_ros.sim.factory import make_world
from octogripper_ros.sim.grippers import gripper_params
from octogripper_ros.sim.scene import ContactState as SceneState
from octogripper_ros.sim.scene import Scene, SceneContact, scene_from_dict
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
OUT = ROOT / "bench" / "out" / "contact_detection.png"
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
        if self.touched_at is None and self.state in (SceneState.SEALING, SceneState.SEALED):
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


def _noise_runs(kind: str, rate: int, i_noise: int, i_set: int, total_s: float) -> list[tuple]:
    n = max(1, math.ceil(total_s / RUN_MAX_S))
    return [(kind, rate, i_noise, i_set, total_s / n, r) for r in range(n)]


# -- report ----------------------------------------------------------------------------------
def _rate_text(p: NoisePart) -> str:
    if p.count == 0:
        return f"0 in {p.seconds:.0f} s (< {3600 / p.armed_s:.2g}/h)"
    extra = [f"{p.startup} in first {WORLD_S:g} s"] if p.startup else []
    extra += [f"{p.stuck} stuck"] if p.stuck else []
    more = f"; {', '.join(extra)}" if extra else ""
    return f"{p.count} in {p.seconds:.0f} s ({p.count * 3600 / p.armed_s:.3g}/h{more})"


def _pct(x: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(x) * 1e3, q)) if x else math.nan


def plot(lat: dict, noise: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(14, 6.5), gridspec_kw={"width_ratios": [2.2, 1]})
    colors = plt.get_cmap("viridis")(np.linspace(0.0, 0.9, len(NOISES)))
    for i_noise, sigma in enumerate(NOISES):
        c = colors[i_noise]
        pts = []
        for i_set in range(len(SETTINGS)):
            lp, npart = lat[(1000, i_noise, i_set)], noise[("seal", 1000, i_noise, i_set)]
            if not lp.latencies_s:
                continue  # every scene sealed early: no latency to show (right panel)
            zero = npart.count == 0
            x = (max(npart.count, 1)) * 3600 / npart.armed_s  # zero: drawn at the bound
            early = lp.early / (len(lp.latencies_s) + lp.missed + lp.early)
            pts.append((i_set, x, _pct(lp.latencies_s, 50), zero, early))
        knob = [p for p in pts if p[0] != DEFAULT_IDX]
        tag = " (sim default)" if sigma == SIM_NOISE else ""
        ax.plot([p[1] for p in knob], [p[2] for p in knob], "-", color=c, lw=1.2,
                label=f"σ = {sigma:g} kPa{tag}")  # fmt: skip
        for i_set, x, y, zero, early in pts:
            is_def = i_set == DEFAULT_IDX
            ax.plot(x, y, "*" if is_def else "o", ms=15 if is_def else 6, color=c,
                    mfc="none" if zero else c, mew=1.5, zorder=3)  # fmt: skip
            if zero:  # an upper bound: arrow towards fewer false seals
                ax.annotate("", xy=(x / 3, y), xytext=(x, y),
                            arrowprops={"arrowstyle": "->", "color": c, "lw": 1})  # fmt: skip
            if early >= 0.1:  # latency from the few scenes that did not seal early
                ax.plot(x, y, "x", ms=10, color="red", mew=1.5, zorder=4)
            if is_def and sigma == SIM_NOISE:
                ax.annotate(f"shipped defaults, σ = {sigma:g} kPa", (x, y), xytext=(-40, 12),
                            textcoords="offset points", fontsize=9, color=c,
                            weight="bold")  # fmt: skip
            elif sigma == SIM_NOISE:
                ax.annotate(SETTINGS[i_set].name, (x, y), xytext=(-34, 3),
                            textcoords="offset points", fontsize=7, color="0.3")  # fmt: skip
    # Defaults at 100 Hz (the driver's default rate), for reference.
    for i_noise in range(len(NOISES)):
        lp, npart = lat[(100, i_noise, DEFAULT_IDX)], noise[("seal", 100, i_noise, DEFAULT_IDX)]
        if lp.latencies_s:
            x = max(npart.count, 1) * 3600 / npart.armed_s
            ax.plot(x, _pct(lp.latencies_s, 50), "D", ms=7, color=colors[i_noise], mfc="none")
    ax.plot([], [], "*", ms=12, color="0.4", mfc="none", label="shipped defaults, 1 kHz")
    ax.plot([], [], "D", ms=7, color="0.4", mfc="none", label="shipped defaults, 100 Hz")
    ax.plot([], [], "o", ms=6, color="0.4", mfc="none", label="0 false seals: bound 1/T")
    ax.plot([], [], "x", ms=9, color="red", mew=1.5, label="≥ 10 % of scenes sealed early")
    ax.axhline(GOAL_MS, color="red", ls="--", lw=1, label="goal: 10 ms median")
    ax.axvline(3600 / GOAL_NOISE_S, color="red", ls=":", lw=1, label="1 per 10⁴ s")
    ax.set_xscale("log")
    ax.set_xlabel("false seals per hour armed, settled noise-only line (log)")
    ax.set_ylabel("median seal latency after touch (ms)")
    ax.set_title("Seal latency vs false seals, simulated vacuum line, 1 kHz")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")

    # The other way to be too aggressive: sealing on the tail of the pull-down, before the touch.
    idx = np.arange(len(SETTINGS))
    for i_noise, sigma in enumerate(NOISES):
        fr = []
        for i_set in range(len(SETTINGS)):
            lp = lat[(1000, i_noise, i_set)]
            fr.append(100 * lp.early / (len(lp.latencies_s) + lp.missed + lp.early))
        c = colors[i_noise]
        ax2.plot(idx[:-1], fr[:-1], "o-", ms=4, color=c, label=f"σ = {sigma:g} kPa")
        ax2.plot(idx[-1], fr[-1], "*", ms=14, mfc="none", color=c, mew=1.5)
    ax2.set_xticks(idx, [st.name for st in SETTINGS], rotation=45, fontsize=8)
    ax2.set_xlabel("setting, aggressive → conservative")
    ax2.set_ylabel("scenes sealed before the touch (%)")
    ax2.set_title(f"Early seals, touch {DELAY_S[0]:g}..{DELAY_S[1]:g} s after vacuum-on")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer scenes, shorter noise runs")
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--scenes", type=int, help="latency scenes per noise level (150; quick 30)")
    ap.add_argument("--noise-s", type=float, help="noise-only s per sweep point (600; quick 60)")
    ap.add_argument("--long-s", type=float, help="noise-only s for the defaults (1e4; quick 1e3)")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    scenes = args.scenes or (30 if args.quick else 150)
    sweep_s = args.noise_s or (60.0 if args.quick else 600.0)
    long_s = args.long_s or (1e3 if args.quick else GOAL_NOISE_S)
    start = time.perf_counter()

    lat_tasks = [
        (i_noise, list(range(lo, min(lo + 25, scenes))))
        for i_noise in range(len(NOISES))
        for lo in range(0, scenes, 25)
    ]
    noise_tasks: list[tuple] = []
    for i_noise, sigma in enumerate(NOISES):
        for i_set in range(len(SETTINGS)):
            total = long_s if (i_set == DEFAULT_IDX and sigma == SIM_NOISE) else sweep_s
            noise_tasks += _noise_runs("seal", 1000, i_noise, i_set, total)
        # Defaults at 100 Hz: the long duration at every sigma (a tenth of the samples).
        noise_tasks += _noise_runs("seal", 100, i_noise, DEFAULT_IDX, long_s)
        lost_s = long_s if sigma == SIM_NOISE else sweep_s
        noise_tasks += _noise_runs("lost", 1000, i_noise, DEFAULT_IDX, lost_s)
        noise_tasks += _noise_runs("lost", 100, i_noise, DEFAULT_IDX, long_s)
    noise_tasks.sort(key=lambda a: -a[4] * a[1])  # longest first: better packing on the pool

    lat: dict[tuple[int, int, int], LatencyPart] = {}
    noise: dict[tuple, NoisePart] = {}
    with Pool(args.jobs) as pool:
        lat_async = pool.map_async(latency_task, lat_tasks)
        for key, part in pool.imap_unordered(noise_task, noise_tasks):
            acc = noise.setdefault(key, NoisePart())
            acc.seconds += part.seconds
            acc.armed_s += part.armed_s
            acc.count += part.count
            acc.startup += part.startup
            acc.stuck += part.stuck
        for parts in lat_async.get():
            for key, p in parts.items():
                acc_l = lat.setdefault(key, LatencyPart([], []))
                acc_l.latencies_s += p.latencies_s
                acc_l.samples += p.samples
                acc_l.missed += p.missed
                acc_l.early += p.early
                acc_l.direct += p.direct
    elapsed = time.perf_counter() - start

    print(
        f"Seal latency after touch (start of the sim's {SEAL_S * 1e3:.0f} ms sealing ramp) over "
        f"{scenes} scenes per noise level, touch {DELAY_S[0]}..{DELAY_S[1]} s after vacuum-on;\n"
        "false seals on noise-only lines (object: null; first 5 s full SimWorld, then its sensor "
        "model), per hour armed.\nSettings: kK = noise_k K (seal_drop_kpa floor 0.15, lost_drop "
        "0.1), nN = N debounce samples over (N-1) ms; DEFAULTS = alpha_4_5.yaml\n"
        f"(seal_drop {DEFAULTS.seal_drop_kpa} kPa, noise_k {DEFAULTS.noise_k:g}, "
        f"{DEFAULTS.seal_debounce_samples} samples / {DEFAULTS.seal_debounce_s * 1e3:g} ms)."
    )
    head = (
        f"{'rate':>5} {'σ kPa':>5} {'setting':<9} {'thr kPa':>7} {'med ms':>6} {'p95 ms':>6} "
        f"{'smp':>4} {'missed':>6} {'early':>5}  false seals (noise-only)"
    )
    print(head)
    print("-" * len(head) + "-" * 12)
    rows = [(1000, i_n, i_s) for i_n in range(len(NOISES)) for i_s in range(len(SETTINGS))]
    rows += [(100, i_n, DEFAULT_IDX) for i_n in range(len(NOISES))]
    for rate, i_noise, i_set in rows:
        lp, npart = lat[(rate, i_noise, i_set)], noise[("seal", rate, i_noise, i_set)]
        s = SETTINGS[i_set]
        n_all = len(lp.latencies_s) + lp.missed + lp.early
        print(
            f"{rate:>5} {NOISES[i_noise]:>5g} {s.name:<9} {s.threshold_kpa(NOISES[i_noise]):>7.2f} "
            f"{_pct(lp.latencies_s, 50):>6.1f} {_pct(lp.latencies_s, 95):>6.1f} "
            f"{np.median(lp.samples) if lp.samples else math.nan:>4.0f} "
            f"{lp.missed:>3}/{n_all:<3}{lp.early:>4}   {_rate_text(npart)}"
            + (f"  [{lp.direct} direct]" if lp.direct else "")
        )  # fmt: skip
        if rate == 1000 and i_set == DEFAULT_IDX:
            print()
    print("\nFalse `lost` on a sealed line (sheet sealed at 2 s, held), DEFAULTS:")
    for rate in (1000, 100):
        for i_noise, sigma in enumerate(NOISES):
            print(
                f"  {rate:>5} Hz σ {sigma:g} kPa: "
                f"{_rate_text(noise[('lost', rate, i_noise, DEFAULT_IDX)])}"
            )

    d_lat = lat[(1000, NOISES.index(SIM_NOISE), DEFAULT_IDX)]
    d_noise = noise[("seal", 1000, NOISES.index(SIM_NOISE), DEFAULT_IDX)]
    med = _pct(d_lat.latencies_s, 50)
    ok_lat = med <= GOAL_MS and d_lat.missed == 0 and d_lat.early == 0
    ok_fa = d_noise.count == 0 and d_noise.seconds >= GOAL_NOISE_S
    verdict = "PASS" if ok_lat and ok_fa else "MISS"
    print(
        f"\nVERDICT {verdict}: defaults at σ = {SIM_NOISE} kPa, 1 kHz: median {med:.1f} ms "
        f"({'<=' if med <= GOAL_MS else '>'} {GOAL_MS:g} ms; {d_lat.missed} missed, "
        f"{d_lat.early} early), {d_noise.count} false seals in {d_noise.seconds:.0f} s of "
        f"noise-only line (goal: 0 in {GOAL_NOISE_S:.0f} s)"
        + ("" if d_noise.seconds >= GOAL_NOISE_S else " - run too short to judge (--quick?)")
    )
    plot(lat, noise, args.out)
    print(f"chart: {args.out}\nrun time {elapsed:.0f} s on {args.jobs} worker(s)")


if __name__ == "__main__":
    main()
