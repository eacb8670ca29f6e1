"""Where the built firmware and harness are: firmware/build/ of this source tree (`make
firmware-emulator` builds them), or OCTOGRIPPER_FIRMWARE_DIR for another checkout."""

from __future__ import annotations

import os
from pathlib import Path

OUTPUTS = {"valves": "octoboard.elf", "proportional": "octoboard-proportional.elf"}


class FirmwareNotBuilt(RuntimeError):
    """The ELF or the simavr harness is missing."""


def firmware_dir() -> Path:
    override = os.environ.get("OCTOGRIPPER_FIRMWARE_DIR")
    if override:
        return Path(override)
    return Path(__file__).resolve().parents[2] / "firmware"


def calibration_header() -> Path:
    return firmware_dir() / "include" / "calibration.h"


def built(name: str) -> Path:
    path = firmware_dir() / "build" / name
    if not path.exists():
        raise FirmwareNotBuilt(
            f"{path} is missing: run `make firmware-emulator` in the repository root "
            "(it installs gcc-avr and simavr when it can); an installed package (colcon) "
            "finds them through OCTOGRIPPER_FIRMWARE_DIR=<repository>/firmware"
        )
    return path


def harness() -> Path:
    return built("octoboard-emu")


def elf(output: str) -> Path:
    if output not in OUTPUTS:
        raise ValueError(f"unknown inflation output {output!r}; expected one of {sorted(OUTPUTS)}")
    return built(OUTPUTS[output])
