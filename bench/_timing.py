"""Wall time per call, for the model benches (bench/model_levels.py, model_speed_accuracy.py)."""

from __future__ import annotations

import time
from collections.abc import Callable


def seconds_per_call(fn: Callable[[], object], min_time: float, max_calls: int) -> float:
    """Call `fn` until `min_time` has passed (at least once, at most `max_calls` times)."""
    n, t0 = 0, time.perf_counter()
    while True:
        fn()
        n += 1
        dt = time.perf_counter() - t0
        if dt > min_time or n >= max_calls:
            return dt / n
