"""The board's facts, written once for the simulated board: the requests of protocol v1 and their
fields (docs/PROTOCOL.md section 5) and the reference firmware's built-in limits (section 9).

The reference firmware states the same facts in C (firmware/src/core/board.h, requests.c,
err_text.h, number.h, frame.h); test/test_board_spec.py reads those files and fails when a value
here, or a status or fault bit of link/wire.py, differs from them.
"""

from __future__ import annotations

from types import MappingProxyType

from ..safety import HARD_CAP_INFLATION_KPA

FIRMWARE_VERSION = "1.1.0"

# Each request kind and how many fields it takes (every field is a number).
REQUEST_FIELDS = MappingProxyType(
    {"ID": 0, "HB": 0, "INF": 1, "VAC": 1, "VENT": 0, "RATE": 1, "LIM": 4, "CLR": 0}
)

# The firmware's own limits; LIM may only tighten the first three.
MAX_INFLATION_KPA = HARD_CAP_INFLATION_KPA  # 300: the hard cap (safety.py)
RAMP_KPA_PER_S = 5000.0  # fast enough for the paper's 0.3 s full bend
MAX_DWELL_S = 120.0
OVERPRESSURE_MARGIN_KPA = 10.0  # trips above the hard cap + this
VACUUM_FLOOR_KPA = -80.0  # the deepest VAC setpoint; LIM cannot change it
DWELL_THRESHOLD_KPA = 20.0  # inflation above this counts as dwelling (min(this, max / 2))
DEFAULT_WATCHDOG_MS = 500.0
WATCHDOG_MIN_MS, WATCHDOG_MAX_MS = 50.0, 10_000.0  # what LIM may set
DEFAULT_TELEMETRY_HZ = 100.0  # from boot, before any host
MAX_TELEMETRY_HZ = 2000.0

MAX_ERROR_TEXT = 60  # characters of an ERR frame's text (section 6)
