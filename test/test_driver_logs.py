"""driver_node's logs and /diagnostics: quiet (a cause once, not per attempt) and honest (now)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from driver_rig import Rig, driver_rig, values
from helpers import wait_until
from ros_helpers import hardware_of, sim_boards
from std_msgs.msg import Float64

pytestmark = pytest.mark.ros
OK, WARN, ERROR, STALE = (
    DiagnosticStatus.OK,
    DiagnosticStatus.WARN,
    DiagnosticStatus.ERROR,
    DiagnosticStatus.STALE,
)


@pytest.fixture
def rig() -> Iterator[Rig]:
    with driver_rig(reconnect_period_s=0.05) as made:
        yield made


def level_is(rig: Rig, part: str, level: bytes, text: str = "") -> bool:
    status = rig.probe.latest_status(part)
    return status is not None and status.level == level and text in status.message


def refused_on_diagnostics(rig: Rig) -> int:
    status = rig.probe.latest_status("pressures")
    return -1 if status is None else int(values(status)["refused_setpoints"])


def test_a_flood_of_bad_setpoints_logs_one_line_and_the_status_clears_after(rig: Rig) -> None:
    hw = hardware_of(rig.driver)
    for batch in range(60):  # 300 bad setpoints, as fast as the driver takes them
        for i in range(5):
            rig.probe.setpoint.publish(Float64(data=260_000.0 + 5 * batch + i))
        wait_until(lambda n=5 * batch + 5: hw.refused_setpoints >= n, 10.0, "the refusals")
    wait_until(lambda: level_is(rig, "pressures", WARN, "refused"), 3.0, "WARN on /diagnostics")
    wait_until(lambda: rig.log.matching("refused inflation_setpoint"), 3.0, "the log line")
    # /diagnostics comes once a second: wait for a status published after the last refusal
    wait_until(lambda: refused_on_diagnostics(rig) >= 300, 5.0, "all 300 on /diagnostics")
    assert refused_on_diagnostics(rig) == 300
    refused = rig.log.matching("refused")
    assert len(refused) == 1, refused
    assert "260000.0 Pa" in refused[0] and "260.0 kPa exceeds max_inflation 250.0" in refused[0]
    wait_until(lambda: level_is(rig, "pressures", OK), 4.0, "OK once the refusals stopped")
    rig.probe.setpoint.publish(Float64(data=-40.0))  # -0.04 kPa, shown as such
    wait_until(lambda: "-0.04 kPa is below 0" in hw.last_refusal, 3.0, "the value as received")
    assert hw.last_refusal.startswith("inflation_setpoint -40.0 Pa: ")


def test_a_stopped_stream_is_stale_and_ok_again_once_it_flows(rig: Rig) -> None:
    wait_until(lambda: level_is(rig, "pressures", OK), 3.0, "OK while streaming")
    rig.board.publish_rate_hz = 0.0  # the board keeps answering but stops streaming
    wait_until(lambda: level_is(rig, "pressures", STALE, "no inflation readings"), 4.0, "STALE")
    assert level_is(rig, "link", OK)  # the link itself is fine: the status says which part
    rig.board.publish_rate_hz = 100.0
    wait_until(lambda: level_is(rig, "pressures", OK), 4.0, "OK again")


def test_a_pulled_cable_is_logged_once_and_the_headline_names_the_cause(rig: Rig) -> None:
    runner = sim_boards(rig.driver)[0]
    runner.cut_link()
    wait_until(
        lambda: (
            (s := rig.probe.latest_status("link")) is not None
            and int(values(s).get("failed_attempts", "0")) >= 20
        ),
        5.0,
        "20 failed reconnect attempts",
    )
    with rig.probe.lock:
        headlines = [
            s.message
            for a in rig.probe.diagnostics[-3:]
            for s in a.status
            if s.name.endswith(": link")
        ]
    assert headlines and all("does not exist" in h and "retrying every" in h for h in headlines)
    errors = rig.log.matching("", "error")
    assert len(errors) <= 2, errors  # the loss, then its cause: not one per attempt
    runner.restore_link()
    wait_until(lambda: level_is(rig, "link", OK), 5.0, "reconnected")
    wait_until(lambda: rig.log.matching("cleared after"), 3.0, "the all-clear")
    assert "does not exist" in rig.log.matching("cleared after")[0]
