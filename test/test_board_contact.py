"""Both boards decide contact alike (docs/PROTOCOL.md section 15), without a pty: the firmware's
board logic in the host build and the simulated board, fed the same vacuum samples a control
cycle at a time, start and stop their detectors on the same cycles and send the same CON
frames (levels to the printed tenth); TEL's SEALED bit follows; a board from before the feature
says nothing of it. The same through the wire, on the emulated MCU: test_board_contact_wire.py."""

from __future__ import annotations

import numpy as np
import pytest
from firmware_core import CBoard, library
from synthetic_vacuum import Step, first_order_levels

from octogripper_ros.link import ContactReport
from octogripper_ros.link import wire as p
from octogripper_ros.sim.board import BoardConfig, SimBoard
from octogripper_ros.sim.scene import load_scene
from octogripper_ros.sim.world import GripperParams, SensorParams, SimWorld

LIB = library()


class ScriptedWorld(SimWorld):
    """The simulated rig with its vacuum sensor replaced by a script of board ms -> kPa."""

    def __init__(self, script: dict[int, float]) -> None:
        super().__init__(GripperParams(), load_scene("empty"), inflation_sensor=SensorParams(0.0))
        self.script = script

    def read_vacuum_kpa(self) -> float:
        return self.script[round(self.time * 1000)]


def line(seconds: float, seed: int, touch_s: float | None, slip_s: float | None) -> np.ndarray:
    """A vacuum line from VAC on at t = 0: pull-down, touch, slip (synthetic_vacuum's law)."""
    t = np.arange(round(seconds * 1000) + 1) / 1000.0
    steps = [Step(0.0, -60.0, 0.3)]
    steps += [Step(touch_s, -80.0, 0.01)] if touch_s is not None else []
    steps += [Step(slip_s, -60.0, 0.01)] if slip_s is not None else []
    return first_order_levels(t, steps) + np.random.default_rng(seed).normal(0.0, 0.3, t.size)


def run_both(samples: np.ndarray, vent_ms: int | None = None, config: BoardConfig | None = None):
    """Both boards, VAC -80 at ms 0 and VAC 0 at vent_ms; their CON frames and SEALED bits."""
    script = {ms: float(v) for ms, v in enumerate(samples)}
    sim = SimBoard(ScriptedWorld(script), config)
    c = CBoard(LIB)
    vac = p.encode(p.Frame(1, "VAC", ("-80.0",)))
    off = p.encode(p.Frame(2, "VAC", ("0.0",)))
    hb = p.encode(p.Frame(3, "HB"))  # the host's heartbeat: no watchdog vent
    sim_frames: list[p.Frame] = []
    c_frames: list[p.Frame] = []
    sealed_bits: list[tuple[bool, bool]] = []
    for ms in range(len(samples)):
        for data in (vac,) if ms == 0 else (off,) if ms == vent_ms else (hb,) * (ms % 100 == 0):
            sim.receive(data, ms / 1000.0)
            c.receive(data, ms)
        sim_frames += [f for f in p.FrameDecoder().feed(sim.tick(ms / 1000.0)) if f.kind == "CON"]
        c.control(ms, vacuum_kpa=float(np.float32(samples[ms])))
        c_frames += c.contact()
        sealed_bits.append((bool(sim.status() & p.Status.SEALED), bool(c.status & 0x10)))
    return sim_frames, c_frames, sealed_bits, sim


def test_a_seal_and_a_slip_are_the_same_frames_from_both_boards() -> None:
    sim_frames, c_frames, bits, _ = run_both(line(6.0, 3, touch_s=3.0, slip_s=4.5))
    sim_reports = [ContactReport.from_frame(f) for f in sim_frames]
    c_reports = [ContactReport.from_frame(f) for f in c_frames]
    assert [(r.seq, r.decision, r.rule) for r in sim_reports] == [
        (0, "READY", "SETTLED"),
        (1, "SEALED", "DROP"),
        (2, "LOST", "RISE"),
        (3, "READY", "SETTLED"),
    ]
    for s, c in zip(sim_reports, c_reports, strict=True):
        assert (s.seq, s.board_time_ms, s.decision, s.rule, s.onset_ms, s.samples) == (
            c.seq, c.board_time_ms, c.decision, c.rule, c.onset_ms, c.samples,
        )  # fmt: skip
        for a, b in ((s.baseline_kpa, c.baseline_kpa), (s.level_kpa, c.level_kpa)):
            assert a is not None and b is not None and abs(a - b) <= 0.1 + 1e-9
    sealed_at, lost_at = sim_reports[1].board_time_ms, sim_reports[2].board_time_ms
    assert 3000 < sealed_at <= 3020 and 4500 < lost_at <= 4520
    # TEL's bit: set from the SEALED decision's cycle to the LOST one's, on both boards.
    assert [ms for ms, (a, b) in enumerate(bits) if a != b] == []
    assert [ms for ms, (a, _) in enumerate(bits) if a] == list(range(sealed_at, lost_at))


def test_vacuum_off_stops_both_detectors_and_clears_the_bit() -> None:
    sim_frames, c_frames, bits, _ = run_both(line(5.0, 4, touch_s=2.5, slip_s=None), 3500)
    assert [f.fields[1] for f in sim_frames] == [f.fields[1] for f in c_frames] == [
        "READY", "SEALED",
    ]  # fmt: skip
    assert bits[3499] == (True, True) and bits[3500] == (False, False)
    assert not any(a or b for a, b in bits[3500:])  # no lost for a vent: nothing after it


def test_a_board_from_before_the_feature_sends_no_contact_and_an_id_of_five_fields() -> None:
    config = BoardConfig(contact=False)
    sim_frames, _, bits, sim = run_both(line(4.0, 5, touch_s=2.5, slip_s=None), None, config)
    assert sim_frames == [] and not any(a for a, _ in bits)
    sim.receive(p.encode(p.Frame(9, "ID")), 4.0)
    (answer,) = p.FrameDecoder().feed(sim.tick(4.0))[-1:]
    assert answer.fields[0] == "ID" and len(answer.fields) == 5


@pytest.mark.parametrize("lines", ["INF+VAC", "VAC"])
def test_a_board_with_a_vacuum_line_names_the_feature(lines: str) -> None:
    lib = LIB if lines == "INF+VAC" else library("libocto_core_vac.so")
    answer = CBoard(lib).request(1, "ID")
    assert answer.fields[-2:] == (lines, "CON")
    world = SimWorld(GripperParams(), load_scene("empty"))
    sim = SimBoard(world, BoardConfig(lines=frozenset(lines.split("+"))))
    sim.receive(p.encode(p.Frame(1, "ID")), 0.0)
    (sim_answer,) = [f for f in p.FrameDecoder().feed(sim.tick(0.0)) if f.kind == "OK"]
    assert sim_answer.fields[-2:] == (lines, "CON")
