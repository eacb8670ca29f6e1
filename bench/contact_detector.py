"""Contact detector figures: seal latency and false seals on noise-only lines.

    python bench/contact_detector.py [--scenes N] [--noise-seconds S]

Latency: random scenes drawn from the hardware's stated ranges (open -65..-50 kPa, sealed
-85..-72 kPa, pull-down tau 0.2..0.4 s, seal tau 3..15 ms, offset +-1 kPa), default detector.
False seals / losts: a settled open (sealed) line with noise only, S seconds per rate and sigma.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))

from synthetic_vacuum import vacuum_trace

from octogripper_ros.task.contact import ContactDetector, ContactEventKind


def latencies(rate_hz: float, sigma: float, scenes: int) -> tuple[np.ndarray, int]:
    rng = np.random.default_rng(2026)
    out, missed = [], 0
    for seed in range(scenes):
        tr = vacuum_trace(
            rate_hz, end_t=4.5, noise_kpa=sigma, seed=seed,
            open_kpa=rng.uniform(-65, -50), sealed_kpa=rng.uniform(-85, -72),
            tau_pull_s=rng.uniform(0.2, 0.4), tau_seal_s=rng.uniform(0.003, 0.015),
            offset_kpa=rng.uniform(-1, 1),
        )  # fmt: skip
        assert tr.vacuum_on_t is not None and tr.seal_t is not None  # vacuum on, then a seal
        det = ContactDetector()
        det.start(tr.vacuum_on_t)
        keep = tr.t >= tr.vacuum_on_t
        seal = None
        for t, v in zip(tr.t[keep].tolist(), tr.kpa[keep].tolist(), strict=True):
            ev = det.update(t, v)
            if ev is not None and ev.kind is ContactEventKind.SEALED:
                seal = ev
                break
        if seal is None or seal.t < tr.seal_t:
            missed += 1
        else:
            out.append(seal.t - tr.seal_t)
    return np.array(out), missed


def false_events(
    rate_hz: float, sigma: float, seconds: float, sealed: bool = False, chunk_s: float = 500.0
) -> int:
    """False seals on an open line at -60 kPa, or (sealed=True) false losts on a line that
    learned -60 kPa and then sits sealed at -80 kPa."""
    det = ContactDetector()
    det.start(0.0)
    rng = np.random.default_rng(7)
    level = -80.0 if sealed else -60.0
    wrong = ContactEventKind.LOST if sealed else ContactEventKind.SEALED
    if sealed:  # learn the open level, then seal
        t = np.arange(round(2 * rate_hz)) / rate_hz
        for ti, vi in zip(t.tolist(), (-60.0 + rng.normal(0, sigma, t.size)).tolist(), strict=True):
            det.update(ti, vi)
        assert det.update(2.0, -80.0) is None and det.update(2.01, -80.0) is not None
    count, t0 = 0, 3.0
    n_chunk = round(chunk_s * rate_hz)
    while t0 < seconds:
        t = t0 + np.arange(n_chunk) / rate_hz
        v = level + rng.normal(0.0, sigma, n_chunk)
        for ti, vi in zip(t.tolist(), v.tolist(), strict=True):
            ev = det.update(ti, vi)
            if ev is not None and ev.kind is wrong:
                count += 1
        t0 += chunk_s
    return count


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", type=int, default=300)
    ap.add_argument("--noise-seconds", type=float, default=10_000.0)
    args = ap.parse_args()
    print("seal latency after the true seal (ms), default ContactConfig")
    for rate in (100.0, 1000.0):
        for sigma in (0.1, 0.3, 1.0, 2.0):
            lat, missed = latencies(rate, sigma, args.scenes)
            lat_ms = lat * 1e3
            print(
                f"  {rate:6.0f} Hz sigma {sigma:3.1f}: median {np.median(lat_ms):5.1f}  "
                f"p95 {np.percentile(lat_ms, 95):5.1f}  max {lat_ms.max():5.1f}  "
                f"missed/early {missed}/{args.scenes}"
            )
    for sealed, what in ((False, "false seals, open line"), (True, "false losts, sealed line")):
        print(f"{what}, {args.noise_seconds:.0f} s of noise only")
        for rate, sigma in ((1000.0, 0.3), (100.0, 0.3), (1000.0, 2.0), (100.0, 2.0)):
            start = time.perf_counter()
            n = false_events(rate, sigma, args.noise_seconds, sealed)
            print(
                f"  {rate:6.0f} Hz sigma {sigma:3.1f}: {n} "
                f"({time.perf_counter() - start:.0f} s to run)"
            )


if __name__ == "__main__":
    main()
