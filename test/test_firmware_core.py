"""The firmware's protocol core, built for the host, against docs/PROTOCOL.md and the Python side.

The C decoder must yield the frames and counters the Python decoder does (fed byte by byte) on
the document's examples and on hostile streams, and the C board must answer every request as
the simulated board does, so the two implementations cannot drift apart.
"""

from __future__ import annotations

import random
import re
import subprocess

import pytest
from board_corpus import FIELD_EDGES, corpus, reference_decode
from firmware_core import CBoard, CDecoder, library, protocol_md
from hypothesis import given, settings
from hypothesis import strategies as st

from octogripper_ros.emulated.paths import OUTPUTS, built, firmware_dir
from octogripper_ros.link import wire as p
from octogripper_ros.sim.board import BoardConfig, SimBoard, fit_text
from octogripper_ros.sim.board_spec import MAX_ERROR_TEXT
from octogripper_ros.sim.scene import load_scene
from octogripper_ros.sim.world import GripperParams, SensorParams, SimWorld

LIB = library()
DOC_FRAME = re.compile(rb"\$[0-9]+,[A-Z]+[^\s`|]*?\*[0-9A-Fa-f]{4}")


def test_c_unit_tests_pass() -> None:
    run = subprocess.run([built("test_core")], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0, run.stdout
    assert " 0 failures" in run.stdout


@pytest.mark.parametrize("output", ["valves", "proportional"])
def test_make_flash_writes_the_build_of_the_output_named(output: str) -> None:
    run = subprocess.run(
        ["make", "-n", "-C", str(firmware_dir()), "flash", f"OUTPUT={output}", "PORT=/dev/ttyX"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert run.returncode == 0, run.stderr
    avrdude = [line for line in run.stdout.splitlines() if line.startswith("avrdude")]
    hex_file = OUTPUTS[output].replace(".elf", ".hex")
    assert avrdude == [
        f"avrdude -p m2560 -c wiring -P /dev/ttyX -b 115200 -D -U flash:w:build/{hex_file}:i"
    ]


def test_make_flash_refuses_an_output_it_does_not_build() -> None:
    run = subprocess.run(
        ["make", "-n", "-C", str(firmware_dir()), "flash", "OUTPUT=propotional"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert run.returncode != 0 and "must be valves" in run.stderr and "avrdude" not in run.stdout


def test_every_frame_in_the_protocol_document_decodes_alike() -> None:
    lines = [m.group(0) + b"\n" for m in DOC_FRAME.finditer(protocol_md().encode())]
    assert len(lines) >= 35  # the examples of sections 2, 7, 8, 12 and 13
    for line in lines:
        c = CDecoder(LIB)
        assert c.feed(line) == p.FrameDecoder().feed(line), line
    corrupted = b"$8,OK,VAC,)60.0*9C5F\n"  # section 13: syntax fine, CRC wrong
    c = CDecoder(LIB)
    assert c.feed(corrupted) == [] and c.stats.rejected_checksum == 1


def test_the_cut_short_example_of_section_13() -> None:
    c = CDecoder(LIB)
    assert c.feed(b"\x00\xff$7,INF,2$6,HB*90F4\n") == [p.Frame(6, "HB")]
    assert (c.stats.bytes_skipped, c.stats.rejected_malformed) == (2, 1)


@pytest.mark.parametrize("length", [119, 120, 121, 122])
def test_the_120_byte_limit_is_the_same_on_both_sides(length: int) -> None:
    def line(pad: int) -> bytes:
        body = b"7,HB," + b"x" * pad
        return b"$" + body + b"*%04X\n" % p.crc16(body)

    data = line(length - len(line(0)))  # a well-formed frame of exactly `length` bytes
    assert len(data) == length
    frames, stats = reference_decode(data)
    assert (frames != []) == (length <= p.MAX_FRAME_LEN)
    c = CDecoder(LIB)
    assert c.feed(data) == frames and c.stats == stats


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 60))
def test_hostile_corpus_decodes_alike(rng_seed: int, pieces: int) -> None:
    data = b"".join(piece.data for piece in corpus(random.Random(rng_seed), pieces))
    frames, stats = reference_decode(data)
    c = CDecoder(LIB)
    assert c.feed(data) == frames
    assert c.stats == stats


@settings(max_examples=100, deadline=None)
@given(st.lists(st.one_of(st.binary(max_size=30), st.sampled_from([b"$", b"\n", b"*", b","]))))
def test_arbitrary_bytes_decode_alike(chunks: list[bytes]) -> None:
    data = b"".join(chunks) + p.encode(p.Frame(1, "HB"))
    frames, stats = reference_decode(data)
    c = CDecoder(LIB)
    assert c.feed(data) == frames
    assert c.stats == stats


# --- the board's answers -------------------------------------------------------------------

kpa = st.floats(-120.0, 350.0, width=32).map(lambda v: f"{v:.1f}")
# The board computes in 32-bit floats: values it cannot hold are outside this comparison.
g = st.floats(-10.0, 12_000.0, width=32).map(lambda v: f"{v:g}")
texts = st.text(st.sampled_from("0123456789.-+eE_ abc"), max_size=6)
float32s = st.floats(width=32, allow_nan=False, allow_infinity=False)
edge = st.one_of(
    st.sampled_from(FIELD_EDGES),
    float32s.map(repr),
    float32s.map(lambda v: f"{v:.9g}"),
    st.floats(-100.0, 400.0, width=32).map(lambda v: f"{v:.2f}"),
)
field = st.one_of(kpa, g, edge)
SILENCE = ("WAIT", ())  # no frame for 600 ms: the watchdog trips, and INF/VAC meet FAULT
requests = st.one_of(
    st.tuples(st.sampled_from(["INF", "VAC", "RATE"]), st.tuples(field)),
    st.tuples(st.just("LIM"), st.tuples(field, field, field, field)),
    st.tuples(st.just("LIM"), st.tuples(kpa, st.just("1000"), st.just("120"), st.just("500"))),
    st.tuples(st.just("LIM"), st.tuples(st.just("250"), g, g, g)),
    st.tuples(st.sampled_from(["ID", "HB", "VENT", "CLR"]), st.just(())),
    st.just(SILENCE),
    st.tuples(
        st.sampled_from(["INF", "VAC", "RATE", "LIM", "HB", "CLR", "NOPE", "OK", "ERR", "TEL"]),
        st.lists(texts, max_size=5).map(tuple),
    ),
)


def _answers(data: bytes) -> list[p.Frame]:
    return [f for f in p.FrameDecoder().feed(data) if f.kind in ("OK", "ERR")]


def _comparable(frame: p.Frame) -> tuple:
    if frame.fields[:1] == ("ID",):  # the model names the board; the rest is the same
        model, *rest = frame.fields[1:]
        return frame.seq, "OK", "ID", model.startswith("octoboard"), *rest
    return frame.seq, frame.kind, *frame.fields  # an ERR's text included, word for word


BUILDS = {"INF+VAC": LIB, "VAC": library("libocto_core_vac.so")}


def _assert_both_boards_answer_alike(
    sequence: list[tuple[str, tuple[str, ...]]], lines: str = "INF+VAC"
) -> None:
    world = SimWorld(GripperParams(), load_scene("empty"), inflation_sensor=SensorParams(0.0))
    sim = SimBoard(world, BoardConfig(lines=frozenset(lines.split("+"))))
    sim.faults_injected.no_dwell_limit = True  # the C board's rig reads 0 kPa: no dwell there
    c = CBoard(BUILDS[lines])
    now_ms = 0
    for seq, (kind, fields) in enumerate(sequence, start=1):
        if (kind, fields) == SILENCE:
            now_ms += 600
            sim.tick(now_ms / 1000.0)
            c.control(now_ms)
            continue
        data = p.encode(p.Frame(seq, kind, fields))
        sim.receive(data, now_ms / 1000.0)
        expected = [_comparable(f) for f in _answers(sim.tick(now_ms / 1000.0))]
        got = [_comparable(f) for f in _answers(c.receive(data, now_ms))]
        assert got == expected, (kind, fields)


@settings(max_examples=300, deadline=None)
@given(st.lists(requests, min_size=1, max_size=25), st.sampled_from(sorted(BUILDS)))
def test_the_c_board_answers_every_request_as_the_simulated_board(
    sequence: list[tuple[str, tuple[str, ...]]], lines: str
) -> None:
    _assert_both_boards_answer_alike(sequence, lines)


@pytest.mark.parametrize("kind", ["INF", "VAC", "RATE"])
@pytest.mark.parametrize("text", [*FIELD_EDGES, "1E100", "-1e400", "1e-50", "3.4e38", "inf", "nan"])
def test_numbers_at_the_edges_are_answered_alike(kind: str, text: str) -> None:
    # Hypothesis once found INF 1E100 answered ARGS by the C board and RANGE by the sim; an
    # outside check INF 0.25 echoed 0.2 and 0.3, INF 3.4028235e38 RANGE and ARGS.
    _assert_both_boards_answer_alike([(kind, (text,))])


@pytest.mark.parametrize("position", range(4))
@pytest.mark.parametrize("text", ["0", "-1", "301", "5001", "121", "49", "10001", "abc", "1e39"])
def test_every_lim_field_is_refused_alike(position: int, text: str) -> None:
    fields = ["250", "1000", "120", "500"]
    fields[position] = text
    _assert_both_boards_answer_alike([("INF", ("120.0",)), ("LIM", tuple(fields))])


def test_latched_faults_are_named_alike() -> None:
    _assert_both_boards_answer_alike(
        [("HB", ()), SILENCE, ("INF", ("1.0",)), ("VAC", ("-1.0",)), ("INF", ("0",)), ("CLR", ())]
    )


def _refusal_text(kind: str, *fields: str) -> str:
    (answer,) = _answers(CBoard(LIB).receive(p.encode(p.Frame(1, kind, fields))))
    assert answer.kind == "ERR", answer
    return answer.fields[1]


@pytest.mark.parametrize(
    "field",
    ["x" * 40, "x" * 45, "x " * 30, "1 " + "y" * 60, "z" * 100, "ab. cd; " * 9, "x" * 52 + " abc"],
)
def test_a_long_refusal_text_is_cut_at_a_word_as_the_simulated_board_cuts_it(field: str) -> None:
    text = _refusal_text("INF", field)
    assert text == fit_text(f"value '{field}' is not a decimal number")
    assert len(text) <= MAX_ERROR_TEXT


@pytest.mark.parametrize("value", ["1e30", "-2.5e7", "300.0001", "1_000"])
def test_a_refused_value_is_named_as_it_was_sent_not_rounded(value: str) -> None:
    assert _refusal_text("INF", f" {value} ").startswith(f"INF {value} kPa ")


@pytest.mark.parametrize(
    "fields, code",
    [(("301.0",), "RANGE"), (("-1.0",), "RANGE"), (("abc",), "ARGS"), ((), "ARGS")],
)
def test_a_refused_setpoint_changes_nothing(fields: tuple[str, ...], code: str) -> None:
    c = CBoard(LIB)
    assert _answers(c.receive(p.encode(p.Frame(1, "INF", ("120.0",)))))[0].kind == "OK"
    refused = _answers(c.receive(p.encode(p.Frame(2, "INF", fields))))[0]
    assert refused.kind == "ERR" and refused.fields[0] == code
    # LIM 100 is refused while the setpoint is still 120: it was not touched.
    lim = _answers(c.receive(p.encode(p.Frame(3, "LIM", ("100", "1000", "120", "500")))))[0]
    assert lim.kind == "ERR" and lim.fields[0] == "RANGE"


def test_a_vacuum_only_build_refuses_inflation_and_leaves_its_field_empty() -> None:
    c = CBoard(library("libocto_core_vac.so"))
    ident = p.Identity.from_fields(_answers(c.receive(p.encode(p.Frame(1, "ID"))))[0].fields)
    assert ident.lines == frozenset({"VAC"})
    refused = _answers(c.receive(p.encode(p.Frame(2, "INF", ("10.0",)))))[0]
    assert refused.kind == "ERR" and refused.fields[0] == "NOLINE"
    assert _answers(c.receive(p.encode(p.Frame(3, "INF", ("0.0",)))))[0].fields[0] == "NOLINE"
    assert _answers(c.receive(p.encode(p.Frame(4, "VAC", ("-80.0",)))))[0].kind == "OK"
    (tel,) = c.telemetry(0)
    assert tel.inflation_kpa is None and tel.vacuum_kpa is not None


def test_the_harness_wire_knows_nothing_of_the_harness() -> None:
    # octoboard_emu.c calls wire.c, never the other way: wire.c includes no header of the
    # harness but its own, and the harness shares no global (all static but main).
    harness = firmware_dir() / "harness"
    local = set(re.findall(r'#include "([^"]+)"', (harness / "wire.c").read_text()))
    assert local - {"wire.h", "pins.h"} <= {"avr_ioport.h", "avr_uart.h", "sim_cycle_timers.h"}
    emu = (harness / "octoboard_emu.c").read_text()
    shared = r"^(?!static|typedef|#|\s|}|/|int main)(\w[^;(]*?\b\w+)\s*[;=(]"
    assert re.findall(shared, emu, re.M) == []
    assert not (harness / "emu.h").exists()
