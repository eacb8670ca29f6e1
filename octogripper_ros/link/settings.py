"""How the host talks to a board (LinkSettings) and what it asks the board to enforce itself
(BoardLimits); field names are the driver's parameters."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class BoardLimits:
    """The limits the host asks the board to enforce itself (the LIM request, in its order)."""

    max_inflation_kpa: float = 250.0
    ramp_kpa_per_s: float = 2000.0
    max_dwell_s: float = 120.0
    watchdog_timeout_ms: float = 500.0

    def to_fields(self) -> tuple[str, str, str, str]:
        return (
            f"{self.max_inflation_kpa:g}",
            f"{self.ramp_kpa_per_s:g}",
            f"{self.max_dwell_s:g}",
            f"{self.watchdog_timeout_ms:g}",
        )


@dataclass(frozen=True)
class LinkSettings:
    """How the host talks to every board it drives; field names are the driver's parameters."""

    baud: int = 115200
    ack_timeout_s: float = 0.2
    retries: int = 2  # resends after the first try
    heartbeat_period_s: float = 0.1
    reconnect_period_s: float = 0.5
    publish_rate_hz: float = 100.0  # the telemetry rate asked of the board (RATE)
    board_model_prefix: str = "octoboard"
