"""BoardFaults: each board's latched faults as its telemetry last said, and what is new."""

from __future__ import annotations

import pytest

from octogripper_ros.board_faults import BoardFaults, vented_by_itself
from octogripper_ros.link import wire as p

F = p.Fault


def test_a_report_returns_only_the_bits_not_latched_before() -> None:
    faults = BoardFaults(["inf", "vac"])
    assert faults.report("inf", F.DWELL) == F.DWELL
    assert faults.report("inf", F.DWELL) == F(0)  # the next frame says it again: not news
    assert faults.report("inf", F.DWELL | F.WATCHDOG) == F.WATCHDOG
    assert faults.of("inf") == F.DWELL | F.WATCHDOG and faults.of("vac") == F(0)


def test_latched_is_every_board_together_and_clear_is_per_board() -> None:
    faults = BoardFaults(["inf"])
    faults.add("vac")
    faults.report("inf", F.DWELL)
    faults.report("vac", F.OVERPRESSURE)
    assert faults.latched == F.DWELL | F.OVERPRESSURE
    faults.clear("inf")
    assert faults.by_port() == {"inf": F(0), "vac": F.OVERPRESSURE}
    assert faults.report("inf", F.DWELL) == F.DWELL  # latched again after a clear: news again


def test_a_port_it_does_not_know_is_an_error_not_a_new_record() -> None:
    faults = BoardFaults(["inf"])
    for call in (faults.clear, faults.of, lambda port: faults.report(port, F.DWELL)):
        with pytest.raises(KeyError, match="vac"):  # the error names the port
            call("vac")
    assert faults.by_port() == {"inf": F(0)}


def test_by_port_is_a_copy() -> None:
    faults = BoardFaults(["inf"])
    faults.by_port()["inf"] = F.DWELL
    assert faults.latched == F(0)


def test_the_venting_faults_are_the_ones_whose_board_action_vents() -> None:
    for bit in (F.WATCHDOG, F.OVERPRESSURE, F.DWELL):
        assert vented_by_itself(bit) and vented_by_itself(bit | F(0))
    others = [bit for bit in F if bit not in (F.WATCHDOG, F.OVERPRESSURE, F.DWELL)]
    assert all(not vented_by_itself(bit) for bit in others)
    assert not vented_by_itself(F(0))


def test_a_board_added_has_nothing_latched_even_where_one_had_before() -> None:
    faults = BoardFaults()
    faults.add("inf")
    assert faults.of("inf") == F(0) and faults.latched == F(0)
    every = F(0)
    for flag in F:
        every |= flag
    assert faults.report("inf", every) == every  # each bit news: none was taken as latched
    faults.add("inf")  # the board on that port again (a reconnect): a fresh record
    assert faults.of("inf") == F(0)
