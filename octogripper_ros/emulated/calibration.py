"""The firmware's calibration header, read by the plant: the simulated sensors produce the
voltages the firmware's constants expect (firmware/include/calibration.h)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from .paths import calibration_header

_DEFINE = re.compile(r"^\s*#define\s+([A-Z0-9_]+)\s+(-?[0-9.]+)\s*(?:/\*.*)?$")


@dataclass(frozen=True)
class SensorRange:
    """A ratiometric sensor: 10 % of supply at min_kpa, 90 % at max_kpa."""

    min_kpa: float
    max_kpa: float
    offset_kpa: float  # what the sensor reads with the line open to air (the firmware's trim)

    def supply_fraction(self, kpa: float) -> float:
        """Output as a fraction of the supply, clipped to the rails."""
        span = self.max_kpa - self.min_kpa
        fraction = 0.1 + 0.8 * (kpa + self.offset_kpa - self.min_kpa) / span
        return min(1.0, max(0.0, fraction))


@dataclass(frozen=True)
class Calibration:
    inflation: SensorRange
    vacuum: SensorRange


def read_defines(path: Path) -> dict[str, float]:
    values: dict[str, float] = {}
    for line in path.read_text().splitlines():
        match = _DEFINE.match(line)
        if match:
            values[match.group(1)] = float(match.group(2))
    return values


def load_calibration(path: Path | None = None) -> Calibration:
    path = path or calibration_header()
    d = read_defines(path)
    try:
        return Calibration(
            *(
                SensorRange(
                    d[f"{n}_SENSOR_MIN_KPA"], d[f"{n}_SENSOR_MAX_KPA"], d[f"{n}_SENSOR_OFFSET_KPA"]
                )
                for n in ("INF", "VAC")
            )
        )
    except KeyError as exc:
        raise ValueError(f"{path}: no #define {exc.args[0]}") from exc
