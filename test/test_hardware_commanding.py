"""A driver that is not active never commands the board; lowering the maximum never raises it.

GripperHardware commands the board only between start_commanding() and stop_commanding() (what
driver_node does at activate and deactivate). Outside that window the wire carries nothing but
VENT, LIM and the link's own housekeeping (heartbeats, a reconnect's handshake), whatever the
caller does: set a target, switch the vacuum, clear faults, lower the maximum, step the control
loop. The verdict is the host's frames as the board received them (sim_rig.py), never the
hardware's own bookkeeping.
"""

from __future__ import annotations

import pytest
from helpers import wait_until
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis_profiles import examples
from sim_rig import Rig
from test_safety_property import user_setpoint
from wire_tap import commands

from octogripper_ros.hardware import GripperHardware
from octogripper_ros.hardware_types import HardwareSettings, NotCommanding
from octogripper_ros.link import wire as p
from octogripper_ros.sim.factory import SimBoards, SimSettings


def inflated_then_stopped() -> tuple[Rig, int]:
    """Commanding at 200 kPa (answered: nothing on its way), then stop_commanding (deactivate):
    the board vented. Returns the rig and where the wire stood at the stop."""
    rig = Rig()
    user_setpoint(rig, 200.0)
    rig.wait(0.3)
    assert rig.board.inflation_setpoint_kpa == 200.0
    stopped = len(rig.host_frames)
    assert rig.hw.commanding is True
    rig.hw.stop_commanding()
    assert rig.hw.commanding is False  # a bool, as the property says
    rig.wait(0.05)
    assert rig.board.inflation_setpoint_kpa == 0.0
    assert [f.kind for f in rig.host_frames[stopped:]][:1] == [p.Kind.VENT]
    return rig, stopped


def test_a_new_hardware_does_not_command_until_told_to() -> None:
    rig = Rig(commanding=False)  # configured, never activated
    assert not rig.hw.commanding and rig.hw.connected
    with pytest.raises(NotCommanding):
        rig.hw.set_inflation_target(50.0)
    rig.hw.lower_max_inflation(200.0)
    rig.wait(0.3)
    assert commands(rig.host_frames, zero_setpoints=False) == []  # the handshake, LIM, HB
    assert rig.board.envelope.max_inflation_kpa == 200.0


def test_lowering_the_max_while_not_commanding_sends_the_limit_and_nothing_else() -> None:
    # The red team's find: after deactivate's vent, lowering 250 -> 150 sent INF,150.0 and the
    # board inflated to 150 kPa while the driver was inactive.
    rig, stopped = inflated_then_stopped()
    sent = len(rig.host_frames)
    answer = rig.hw.lower_max_inflation(150.0)
    rig.wait(0.3)
    assert answer.result(0) == "max inflation 150.0 kPa"
    assert commands(rig.host_frames[stopped:], zero_setpoints=False) == []
    assert [f.kind for f in rig.host_frames[sent:] if f.kind != p.Kind.HEARTBEAT] == ["LIM"]
    assert rig.board.inflation_setpoint_kpa == 0.0
    assert rig.board.envelope.max_inflation_kpa == 150.0  # the board's own limit follows
    assert rig.peak_kpa <= 200.0 + 1e-9 and rig.board.world.inflation.pressure_kpa < 1.0


def test_while_not_commanding_every_command_is_refused_and_nothing_reaches_the_board() -> None:
    rig, sent = inflated_then_stopped()  # from the stop on, the control loop playing all along
    hw = rig.hw
    with pytest.raises(NotCommanding, match="not commanding"):
        hw.set_inflation_target(100.0)
    for refused in (hw.set_vacuum(True), hw.set_vacuum(False), hw.clear_faults()):
        with pytest.raises(NotCommanding):
            refused.result(0)
    for t in (10.0, 10.5, 11.0):
        hw.control_step(t)  # a control loop still running must not matter either
    rig.wait(0.3)
    assert commands(rig.host_frames[sent:], zero_setpoints=False) == []
    sent = len(rig.host_frames)
    vent = hw.vent()  # venting is always allowed
    rig.wait(0.05)
    assert vent.result(0) == "both lines vented"
    assert p.Kind.VENT in [f.kind for f in rig.host_frames[sent:]]
    assert hw.inflation_target_kpa == 0.0 and not hw.commanding


def test_each_refusal_names_the_command_and_why() -> None:
    rig, _ = inflated_then_stopped()
    why = "refused: the driver is not commanding the board"
    with pytest.raises(NotCommanding) as refused:
        rig.hw.set_inflation_target(100.0)
    texts = [str(refused.value)]
    texts += [str(f.exception(0)) for f in (rig.hw.set_vacuum(True), rig.hw.set_vacuum(False))]
    texts.append(str(rig.hw.clear_faults().exception(0)))
    assert texts == [
        f"inflation setpoint 100.0 kPa {why}",
        f"vacuum on {why}",
        f"vacuum off {why}",
        f"clear_faults {why}",
    ]


def test_a_reconnect_while_not_commanding_runs_the_handshake_only() -> None:
    rig, stopped = inflated_then_stopped()
    sent = len(rig.host_frames)
    rig.plugged = False
    rig.wait(0.1)
    rig.plugged = True
    rig.wait(1.0)
    kinds = [f.kind for f in rig.host_frames[sent:] if f.kind != p.Kind.HEARTBEAT]
    assert kinds == ["ID", "VENT", "LIM", "CLR", "RATE"] and rig.hw.connected
    assert commands(rig.host_frames[stopped:], zero_setpoints=False) == []


def test_commanding_again_replays_nothing_from_before() -> None:
    rig, _ = inflated_then_stopped()
    with pytest.raises(NotCommanding):
        rig.hw.set_inflation_target(120.0)  # refused: not remembered for later
    rig.hw.start_commanding()
    sent = len(rig.host_inf)
    rig.wait(0.3)
    assert all(value == 0.0 for value in rig.host_inf[sent:])
    assert rig.board.inflation_setpoint_kpa == 0.0
    user_setpoint(rig, 80.0)  # and commands work again
    rig.wait(0.3)
    assert rig.board.inflation_setpoint_kpa == 80.0


def test_lowering_right_after_a_vent_never_raises_the_setpoint() -> None:
    # After a vent the board's setpoint is not known until the next control step says 0: the
    # lowering sent the new maximum (INF,150.0) into a vented line.
    rig = Rig(control=False)
    user_setpoint(rig, 200.0)
    for t in (0.0, 0.2):
        rig.hw.control_step(t)
    rig.wait(0.3)
    assert rig.board.inflation_setpoint_kpa == 200.0
    sent = len(rig.host_inf)
    rig.hw.vent()
    rig.hw.lower_max_inflation(150.0)
    rig.wait(0.3)
    assert rig.host_inf[sent:] == [0.0]
    assert rig.board.inflation_setpoint_kpa == 0.0
    assert rig.board.envelope.max_inflation_kpa == 150.0


def test_lowering_while_a_rise_is_on_its_way_still_sets_the_boards_limit() -> None:
    # Compared with the last acknowledged setpoint only, a rise still on its way (INF,200) was
    # missed: the LIM went after it, the board refused it (its setpoint above the new maximum)
    # and kept 250 as its own limit.
    rig = Rig(control=False)
    user_setpoint(rig, 200.0)
    rig.hw.control_step(0.0)
    rig.hw.control_step(0.2)  # INF,200.0 submitted, not yet answered
    answer = rig.hw.lower_max_inflation(150.0)
    rig.wait(0.3)
    assert answer.result(0) == "max inflation 150.0 kPa"
    assert rig.host_inf == [200.0, 150.0]
    assert rig.board.envelope.max_inflation_kpa == 150.0
    assert rig.board.inflation_setpoint_kpa == 150.0


def test_a_max_at_or_below_the_dwell_threshold_is_lowered_to_with_the_threshold() -> None:
    rig = Rig()
    answer = rig.hw.lower_max_inflation(15.0)  # at the 20 kPa dwell threshold: it follows
    rig.wait(0.2)
    assert answer.result(0) == "max inflation 15.0 kPa"
    assert rig.hw.envelope.max_inflation_kpa == 15.0
    assert rig.hw.envelope.dwell_threshold_kpa == 7.5
    assert rig.board.envelope.max_inflation_kpa == 15.0


def test_stopping_says_whether_the_board_confirmed_the_vent() -> None:
    boards = SimBoards(SimSettings(scene="empty"), baud=115200)
    hw = GripperHardware(HardwareSettings(), boards)
    hw.start()
    assert hw.wait_connected(5.0)
    board = boards.runners[0]
    board.wire_log = []
    assert hw.stop(confirm_s=2.0) == "vented (the board confirmed)"
    assert b",VENT*" in b"".join(data for _t, data in board.wire_log)
    silent = SimBoards(SimSettings(scene="empty"), baud=115200)
    hw = GripperHardware(HardwareSettings(), silent)
    hw.start()
    assert hw.wait_connected(5.0)
    silent.runners[0].board.faults_injected.frozen = True  # hears nothing, answers nothing
    assert hw.stop(confirm_s=0.3) == "VENT sent, not yet confirmed by the board"
    cut = SimBoards(SimSettings(scene="empty"), baud=115200)
    hw = GripperHardware(HardwareSettings(), cut)
    hw.start()
    assert hw.wait_connected(5.0)
    cut.runners[0].cut_link()
    wait_until(lambda: not hw.connected, 3.0, "the link lost")
    assert hw.stop(confirm_s=2.0) == (
        "not vented (the link is down): the board vents by its own watchdog"
    )


OPERATIONS = st.one_of(
    st.tuples(st.just("setpoint"), st.floats(0.0, 1.2)),  # a share of the maximum
    st.tuples(st.just("vacuum"), st.booleans()),
    st.tuples(st.just("clear_faults")),
    st.tuples(st.just("vent")),
    st.tuples(st.just("lower"), st.floats(0.3, 1.0)),  # the maximum times this
    st.tuples(st.just("wait"), st.floats(0.0, 0.6)),
    st.tuples(st.just("stall"), st.floats(0.3, 0.9)),  # the host freezes: the board's watchdog
    st.tuples(st.just("unplug")),
    st.tuples(st.just("plug")),
    st.tuples(st.just("activate")),
    st.tuples(st.just("deactivate")),
)


@settings(max_examples=examples(120), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(OPERATIONS, min_size=3, max_size=16))
# A maximum lowered while the reconnect's handshake ran: its LIM and RATE go again (the RATE was
# once taken for a command).
@example([("unplug",), ("setpoint", 0.0), ("plug",), ("deactivate",), ("stall", 0.5),
          ("clear_faults",), ("lower", 0.5)])  # fmt: skip
def test_outside_commanding_no_operation_sequence_commands_the_board(sequence: list) -> None:
    rig = Rig()  # commanding, the node's 50 Hz control loop played throughout
    hw = rig.hw
    quiet_from: int | None = None  # frames from here on were sent while not commanding
    for name, *args in sequence:
        match name:
            case "setpoint":
                user_setpoint(rig, hw.envelope.max_inflation_kpa * args[0])
            case "lower":
                hw.lower_max_inflation(max(1.0, round(hw.envelope.max_inflation_kpa * args[0])))
            case "activate":
                hw.start_commanding()
                if quiet_from is not None:
                    assert commands(rig.host_frames[quiet_from:], zero_setpoints=False) == []
                quiet_from = None
            case "deactivate":
                hw.stop_commanding()
                # What was asked before the stop may still be on its way (one request at a
                # time): the wire is judged once it has drained.
                rig.wait(0.1)
                if quiet_from is None:
                    quiet_from = len(rig.host_frames)
            case _:
                assert rig.play(name, *args), name
        rig.wait(0.005)
        rig.check()
        if quiet_from is not None:
            assert commands(rig.host_frames[quiet_from:], zero_setpoints=False) == []
    rig.plugged = True
    rig.wait(1.0)  # whatever was asked last has acted; a pulled cable is back
    rig.check()
    if quiet_from is not None:
        assert commands(rig.host_frames[quiet_from:], zero_setpoints=False) == []
    # The board holds the lowered maximum as its own limit, and nothing above it.
    assert rig.board.envelope.max_inflation_kpa == hw.envelope.max_inflation_kpa
    assert rig.board.inflation_setpoint_kpa <= hw.envelope.max_inflation_kpa
