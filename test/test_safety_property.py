"""No sequence of user commands makes the simulated board exceed max_inflation or the hard cap.

GripperHardware (the driver's logic, exactly as driver_node uses it) runs in front of a SimBoard
in simulated time (sim_rig.py): real LinkClients and LinkEngines, in-memory wires, the I/O
loops and the node's 50 Hz control timer played on one clock. The verdict comes from the
board's side: the regulated pressure at every physics sub-step, its own max_inflation_seen_kpa,
its setpoint at every tick, every INF it accepted and every INF the host put on the wire.
"""

from __future__ import annotations

import math

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from hypothesis_profiles import examples
from sim_rig import Rig

from octogripper_ros.hardware_types import FaultLatched, Line, NotCommanding
from octogripper_ros.link import LinkError, LinkState
from octogripper_ros.safety import EnvelopeError, SafetyEnvelope


def user_setpoint(rig: Rig, kpa: float) -> None:
    """What driver_node does with a setpoint message: accept it, or refuse it and count."""
    # The envelope in force: the rig's, or lower if the test lowered the maximum since.
    inside = math.isfinite(kpa) and 0.0 <= kpa <= rig.hw.envelope.max_inflation_kpa
    try:
        rig.hw.set_inflation_target(kpa)
    except EnvelopeError as exc:
        assert not inside, f"{kpa} refused though inside the envelope"
        rig.hw.refuse(str(exc))
    except FaultLatched as exc:
        assert rig.hw.latched_faults, "refused for a fault the host has not seen"
        rig.hw.refuse(str(exc))
    except NotCommanding:
        assert not rig.hw.commanding, "refused as not commanding while commanding"
    except LinkError:
        assert rig.hw.clients[Line.INFLATION].state is not LinkState.CONNECTED
    else:
        assert inside, f"setpoint {kpa} accepted"


kpa = st.one_of(
    st.floats(-50.0, 350.0),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf, -0.0, 300.0, 300.05, 300.1, 1e9]),
)
commands = st.one_of(
    st.tuples(st.just("setpoint"), kpa),
    st.tuples(st.just("setpoint_max"), st.floats(-0.2, 0.2)),  # at and just around the max
    st.tuples(st.just("setpoint_share"), st.floats(0.0, 1.3)),  # mostly inside the envelope
    st.tuples(st.just("hold"), st.floats(0.8, 1.0), st.floats(0.3, 1.0)),  # inflate, wait
    st.tuples(st.just("hold"), st.just(1.0), st.floats(0.3, 1.0)),
    st.tuples(st.just("vacuum"), st.booleans()),
    st.tuples(st.just("vent")),
    st.tuples(st.just("clear_faults")),
    st.tuples(st.just("wait"), st.floats(0.0, 1.0)),
    st.tuples(st.just("stall"), st.floats(0.3, 0.9)),  # the host stops: the board's watchdog
    st.tuples(st.just("unplug")),
    st.tuples(st.just("plug")),
)
envelopes = st.builds(
    SafetyEnvelope,
    max_inflation_kpa=st.one_of(
        st.sampled_from([250.0, 300.0, 100.0, 40.0]), st.floats(25.0, 300.0)
    ),
    ramp_kpa_per_s=st.sampled_from([1000.0, 400.0, 100.0]),
    max_dwell_s=st.sampled_from([120.0, 1.0, 0.4]),
)


@settings(max_examples=examples(150), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(envelopes, st.sampled_from([0.3, 1.2]), st.lists(commands, min_size=4, max_size=14))
def test_no_command_sequence_drives_the_board_past_its_limits(
    envelope: SafetyEnvelope, fill_time_s: float, sequence: list[tuple]
) -> None:
    rig = Rig(envelope, fill_time_s)
    hw = rig.hw
    for name, *args in sequence:
        match name:
            case "setpoint":
                user_setpoint(rig, args[0])
            case "setpoint_max":
                user_setpoint(rig, envelope.max_inflation_kpa + args[0])
            case "setpoint_share":
                user_setpoint(rig, envelope.max_inflation_kpa * args[0])
            case "hold":
                user_setpoint(rig, envelope.max_inflation_kpa * args[0])
                rig.wait(args[1])
            case _:
                assert rig.play(name, *args), name
        rig.wait(0.005)  # the I/O loops run between two user commands
        rig.check()
    rig.wait(0.5)  # whatever was commanded last has time to act
    rig.check()
    # What the examples reached, for --hypothesis-show-statistics.
    share = rig.peak_kpa / envelope.max_inflation_kpa
    event(f"peak {'> 99' if share > 0.99 else '> 80' if share > 0.8 else '<= 80'} % of max")
    for fault in rig.faults_seen:
        event(f"board latched {fault.name}")
    event(f"connects {hw.unique_clients[0].stats.connects}")


def test_rig_reaches_the_max_and_the_board_trace_sees_it() -> None:
    # The rig must be able to fail: a held setpoint at the max really gets there.
    rig = Rig(SafetyEnvelope(max_inflation_kpa=120.0), 0.3)
    user_setpoint(rig, 120.0)
    rig.wait(1.0)
    assert rig.peak_kpa > 119.0 and rig.board_inf[-1] == 120.0
    assert rig.board.envelope.max_inflation_kpa == 120.0  # the handshake's LIM
    rig.check()


def test_a_max_off_the_wire_grid_is_reached_not_refused() -> None:
    # INF travels as %.1f: a target of 100.06 went out as 100.1, above the board's LIM 100.06,
    # and was refused at every control step: stuck at the last ramp step, warning at 50 Hz.
    rig = Rig(SafetyEnvelope(max_inflation_kpa=100.06), 0.3)
    user_setpoint(rig, 100.06)
    rig.wait(1.0)
    assert rig.board_inf[-1] == 100.0 and rig.peak_kpa > 99.9
    assert not [e for e in rig.events if "refused" in e[1] or "not sent" in e[1]]
    rig.check()
