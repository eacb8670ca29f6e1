"""The board's facts are written once per language: the C of the reference firmware states them
(board.h, requests.c, err_text.*, frame.h, number.h, tx_share.h) and the Python of the simulated
board (sim/board_spec.py, link/wire.py's bits and codes, sim/float32.py). These tests read the C
and fail when the two differ, or when board.h gains a fact nobody has mapped."""

from __future__ import annotations

import re
from enum import IntFlag

import pytest

from octogripper_ros.emulated.paths import firmware_dir
from octogripper_ros.link import wire as p
from octogripper_ros.link.contact_report import DECISIONS, FEATURE, RULES
from octogripper_ros.sim import board_spec as spec
from octogripper_ros.sim import float32

CORE = firmware_dir() / "src" / "core"
DEFINE = re.compile(r"^#define[ \t]+([A-Z_0-9]+)[ \t]*(.*?)[ \t]*(?:/\*.*)?$", re.MULTILINE)
# board.h's facts and their Python twins.
BOARD_H = {
    "HARD_CAP_INFLATION_KPA": spec.MAX_INFLATION_KPA,
    "OVERPRESSURE_MARGIN_KPA": spec.OVERPRESSURE_MARGIN_KPA,
    "VACUUM_FLOOR_KPA": spec.VACUUM_FLOOR_KPA,
    "FIRMWARE_RAMP_KPA_PER_S": spec.RAMP_KPA_PER_S,
    "FIRMWARE_MAX_DWELL_S": spec.MAX_DWELL_S,
    "DWELL_THRESHOLD_KPA": spec.DWELL_THRESHOLD_KPA,
    "DEFAULT_WATCHDOG_MS": spec.DEFAULT_WATCHDOG_MS,
    "WATCHDOG_MIN_MS": spec.WATCHDOG_MIN_MS,
    "WATCHDOG_MAX_MS": spec.WATCHDOG_MAX_MS,
    "DEFAULT_TELEMETRY_HZ": spec.DEFAULT_TELEMETRY_HZ,
    "MAX_TELEMETRY_HZ": spec.MAX_TELEMETRY_HZ,
    "FIRMWARE_VERSION": spec.FIRMWARE_VERSION,
    "PROTOCOL_VERSION": p.PROTOCOL_VERSION,
    "CONTACT_FEATURE": FEATURE,
}
C_ONLY = {  # build switches and names that are the firmware's own
    "OCTO_BOARD_H",
    "BOARD_HAS_INFLATION",
    "BOARD_HAS_VACUUM",
    "BOARD_MODEL",
    "CONTACT_QUEUE",  # decisions waiting for TX room: the simulated board has no TX ring
}


def source(name: str) -> str:
    return (CORE / name).read_text()


def value(text: str) -> float | str:
    """A C literal: "1.0.0", 300.0f, (-80.0f), 0x10."""
    text = text.strip().removeprefix("(").removesuffix(")")
    if text.startswith('"'):
        return text.strip('"')
    return float(int(text, 0)) if text.startswith("0x") else float(text.rstrip("fFuUlL"))


def defines(name: str) -> dict[str, float | str | None]:
    return {k: value(v) if v else None for k, v in DEFINE.findall(source(name))}


def enum(name: str, prefix: str) -> dict[str, int]:
    return {
        k: int(v, 0) for k, v in re.findall(rf"{prefix}([A-Z_]+) = (0x[0-9A-F]+)", source(name))
    }


def test_every_fact_of_board_h_is_the_simulated_board_s() -> None:
    found = defines("board.h")
    assert set(found) == set(BOARD_H) | C_ONLY, "a fact of board.h without a Python twin"
    assert {k: found[k] for k in BOARD_H} == BOARD_H
    assert str(found["BOARD_MODEL"]).startswith("octoboard")  # what the host accepts (section 8)


@pytest.mark.parametrize("prefix, flags", [("STATUS_", p.Status), ("FAULT_", p.Fault)])
def test_status_and_fault_bits_are_protocol_py_s(prefix: str, flags: type[IntFlag]) -> None:
    assert enum("board.h", prefix) == {f.name: int(f) for f in flags}


def test_the_requests_and_their_fields_are_the_simulated_board_s() -> None:
    table = re.findall(r'\{"([A-Z]+)", (\d+), \w+\}', source("requests.c"))
    assert {kind: int(n) for kind, n in table} == dict(spec.REQUEST_FIELDS)
    answers = {p.Kind.OK, p.Kind.ERROR, p.Kind.TELEMETRY, p.Kind.CONTACT}  # board -> host
    assert set(spec.REQUEST_FIELDS) == {str(k) for k in p.Kind} - answers


def test_the_firmware_refuses_with_exactly_the_protocol_s_codes() -> None:
    used = set(re.findall(r'refuse\(a, "([A-Z]+)"\)', source("requests.c")))
    assert used == {str(code) for code in p.ErrorCode}


def test_fault_names_in_refusals_are_protocol_py_s() -> None:
    names = re.search(r"FAULT_NAMES\[\] = \{([^}]*)\}", source("err_text.c"))
    assert names is not None
    assert re.findall(r'"([A-Z]+)"', names.group(1)) == [f.name for f in p.Fault]


def test_the_sizes_both_sides_count_on_agree() -> None:
    assert defines("err_text.h")["ERR_TEXT_MAX"] == spec.MAX_ERROR_TEXT
    assert defines("frame.h")["FRAME_MAX_LEN"] == p.MAX_FRAME_LEN
    assert defines("number.h")["NUMBER_MAX_DIGITS"] == float32.MAX_DIGITS
    # The longest TEL a board sends (PROTOCOL.md section 1: 47 bytes) fits what tx_share keeps.
    longest = p.Telemetry(65535, 2**32 - 1, -112.5, -112.5, p.Status(0xFF), p.Fault(0xFF))
    tel_room = defines("tx_share.h")["TEL_MAX_LEN"]
    assert isinstance(tel_room, float) and len(p.encode(longest.to_frame())) == 47 < tel_room


def test_the_core_files_these_tests_read_are_the_ones_built() -> None:
    makefile = (firmware_dir() / "Makefile").read_text()
    for name in ("requests.c", "err_text.c", "board.c"):
        assert f"src/core/{name}" in makefile
    assert all((CORE / f).exists() for f in ("board.h", "frame.h", "number.h", "tx_share.h"))


def test_the_contact_frames_words_are_the_links() -> None:
    text = source("board_contact.c")
    for name, words in (("DECISION_WORDS", DECISIONS), ("RULE_WORDS", RULES)):
        table = re.search(name + r"\[\] = \{([^}]*)\}", text)
        assert table is not None, name
        assert tuple(re.findall(r'"([A-Z_]+)"', table.group(1))) == words
