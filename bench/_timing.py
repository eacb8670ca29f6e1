"""CPU time per call, for the model benches (bench/model_levels.py, model_speed_accuracy.py).

The process's CPU time, not the wall's: other jobs on a shared machine barely move it.
"""

from __future__ import annotations

import time
from collections.abc import Callable


def seconds_per_call(fn: Callable[[], object], min_time: float, max_calls: int) -> float:
    """Call `fn` until `min_time` has passed (at least once, at most `max_calls` times)."""
    n, t0 = 0, time.process_time()
    while True:
        fn()
        n += 1
        dt = time.process_time() - t0
        if dt > min_time or n >= max_calls:
            return dt / n
