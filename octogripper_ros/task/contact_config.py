"""`ContactConfig`: the contact detector's parameters (see `contact.py` for how they are used)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from octogripper_ros.settings import check, check_at_least, check_finite, from_mapping


@dataclass(frozen=True)
class ContactConfig:
    """Detector parameters; defaults are tuned for sigma = 0.3 kPa noise at 100 Hz..1 kHz."""

    # learning the open-sucker level
    settle_window_s: float = 0.1  # window length; the slope is taken across three windows
    settle_slope_kpa_s: float = 5.0  # |slope| below this counts as settled
    min_learn_s: float = 0.3  # never settle earlier than this after vacuum-on
    learn_timeout_s: float = 3.0  # accept the last window anyway after this long
    open_max_kpa: float = -20.0  # a level above this means vacuum has not developed yet
    # Settled below this: the suckers were already sealed at vacuum-on. Midway between the
    # deepest open (-65 - 1 offset) and the shallowest sealed (-72 + 1) level.
    direct_seal_kpa: float = -68.5
    direct_seal: bool = True  # a plain flag rather than None, so it maps onto a ROS parameter
    baseline_tau_s: float = 1.0  # drift tracking of the open level while open
    noise_tau_s: float = 5.0  # noise estimate refined while open
    # seal
    seal_drop_kpa: float = 2.5  # minimum drop below the open level (8 sigma at 0.3 kPa)
    noise_k: float = 4.0  # thresholds are at least this many learned noise sigmas
    seal_debounce_samples: int = 2
    seal_debounce_s: float = 0.001
    # lost
    lost_drop_kpa: float = 0.5  # back within this of the open level (2 kPa of hysteresis)
    lost_rise_kpa: float = 6.0  # or risen this much above the sealed level
    sealed_tau_s: float = 0.3  # tracking of the sealed level (slow: its noise adds to a rise)
    lost_debounce_samples: int = 3
    lost_debounce_s: float = 0.005
    # input hygiene
    min_valid_kpa: float = -105.0  # gauge vacuum cannot go below about -101 kPa
    max_valid_kpa: float = 100.0
    max_gap_s: float = 0.25  # a longer gap between samples restarts the debounce

    def __post_init__(self) -> None:
        c = "ContactConfig"
        check_finite(self)
        check_at_least(
            self, 0, "settle_window_s", "settle_slope_kpa_s", "learn_timeout_s", "baseline_tau_s",
            "noise_tau_s", "seal_drop_kpa", "lost_drop_kpa", "lost_rise_kpa", "sealed_tau_s",
            "max_gap_s", strict=True,
        )  # fmt: skip
        check_at_least(self, 0, "min_learn_s", "noise_k", "seal_debounce_s", "lost_debounce_s")
        check_at_least(self, 1, "seal_debounce_samples", "lost_debounce_samples")
        check(
            self.learn_timeout_s >= self.min_learn_s + self.settle_window_s,
            f"{c}.learn_timeout_s",
            "must leave room for at least one settle window after min_learn_s",
        )
        check(
            self.lost_drop_kpa < self.seal_drop_kpa,
            f"{c}.lost_drop_kpa",
            f"must be below seal_drop_kpa ({self.seal_drop_kpa}) so the thresholds have hysteresis",
        )
        check(self.open_max_kpa < 0, f"{c}.open_max_kpa", "must be negative (gauge suction)")
        if self.direct_seal:
            check(
                self.direct_seal_kpa < self.open_max_kpa,
                f"{c}.direct_seal_kpa",
                f"must be below open_max_kpa ({self.open_max_kpa})",
            )
        check(
            self.min_valid_kpa < self.max_valid_kpa,
            f"{c}.max_valid_kpa",
            "must be above min_valid_kpa",
        )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None, where: str = "") -> ContactConfig:
        """Build from a plain mapping (ROS parameters, YAML); unknown keys are errors."""
        return from_mapping(cls, data, where)
