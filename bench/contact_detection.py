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
the touch, per setting), exits 0. Full run ~3 min on 2 shared cores; --quick ~25 s. The
settings swept and the runs themselves are bench/_contact_runs.py.
"""

from __future__ import annotations

import argparse
import math
import os
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np
from _contact_runs import (
    DEFAULT_IDX,
    DEFAULTS,
    DELAY_S,
    GOAL_MS,
    GOAL_NOISE_S,
    NOISES,
    ROOT,
    SEAL_S,
    SETTINGS,
    SIM_NOISE,
    WORLD_S,
    LatencyPart,
    NoisePart,
    latency_task,
    noise_runs,
    noise_task,
)

OUT = ROOT / "bench" / "out" / "contact_detection.png"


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
            noise_tasks += noise_runs("seal", 1000, i_noise, i_set, total)
        # Defaults at 100 Hz: the long duration at every sigma (a tenth of the samples).
        noise_tasks += noise_runs("seal", 100, i_noise, DEFAULT_IDX, long_s)
        lost_s = long_s if sigma == SIM_NOISE else sweep_s
        noise_tasks += noise_runs("lost", 1000, i_noise, DEFAULT_IDX, lost_s)
        noise_tasks += noise_runs("lost", 100, i_noise, DEFAULT_IDX, long_s)
    noise_tasks.sort(key=lambda a: -a[4] * a[1])  # longest first: better packing on the pool

    lat: dict[tuple[int, int, int], LatencyPart] = {}
    noise: dict[tuple, NoisePart] = {}
    with Pool(args.jobs) as pool:
        lat_async = pool.map_async(latency_task, lat_tasks)
        for key, part in pool.imap_unordered(noise_task, noise_tasks):
            noise.setdefault(key, NoisePart()).add(part)
        for parts in lat_async.get():
            for key, p in parts.items():
                lat.setdefault(key, LatencyPart([], [])).add(p)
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
