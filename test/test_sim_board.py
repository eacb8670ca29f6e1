"""The simulated board's firmware and physics, driven directly (no pty, no threads)."""

from __future__ import annotations

import pytest

from octogripper_ros.link import wire as p
from octogripper_ros.sim.board import BoardConfig, SimBoard
from octogripper_ros.sim.grippers import gripper_params
from octogripper_ros.sim.scene import SceneError, load_scene, scene_from_dict
from octogripper_ros.sim.world import GripperParams, SensorParams, SimWorld


def make_board(scene: str = "sheet", gripper: GripperParams | None = None) -> SimBoard:
    world = SimWorld(
        gripper or GripperParams(),
        load_scene(scene),
        inflation_sensor=SensorParams(noise_kpa=0.0),
        vacuum_sensor=SensorParams(noise_kpa=0.0),
    )
    return SimBoard(world)


class Host:
    """Sends frames to a board and collects its answers, advancing time by hand."""

    def __init__(self, board: SimBoard) -> None:
        self.board, self.now, self.seq = board, 0.0, 0
        self.decoder = p.FrameDecoder()
        self.telemetry: list[p.Telemetry] = []

    @property
    def inflation_kpa(self) -> float:
        """The latest telemetry's inflation reading (this board has both lines)."""
        kpa = self.telemetry[-1].inflation_kpa
        assert kpa is not None
        return kpa

    @property
    def vacuum_kpa(self) -> float:
        kpa = self.telemetry[-1].vacuum_kpa
        assert kpa is not None
        return kpa

    def send(self, kind: str, *fields: str) -> p.Frame:
        self.seq += 1
        self.board.receive(p.encode(p.Frame(self.seq, kind, fields)), self.now)
        answers = [f for f in self.run(0.0) if f.kind in ("OK", "ERR")]
        assert answers and answers[-1].seq == self.seq
        return answers[-1]

    def run(self, seconds: float, heartbeat: bool = True) -> list[p.Frame]:
        out: list[p.Frame] = []
        end = self.now + seconds
        while True:
            data = self.board.tick(self.now)
            for frame in self.decoder.feed(data):
                out.append(frame)
                if frame.kind == "TEL":
                    self.telemetry.append(p.Telemetry.from_frame(frame))
            if self.now >= end:
                return out
            self.now = min(end, self.now + 0.01)
            if heartbeat:
                self.seq += 1
                self.board.receive(p.encode(p.Frame(self.seq, "HB")), self.now)


def test_identify_reports_model_and_lines() -> None:
    host = Host(make_board())
    ident = p.Identity.from_fields(host.send("ID").fields)
    assert ident.model.startswith("octoboard") and ident.lines == {"INF", "VAC"}


def test_inflation_reaches_250_kpa_in_the_published_time() -> None:
    for alpha, fill in ((4.5, 0.3), (9.0, 1.2)):
        host = Host(make_board(gripper=GripperParams(alpha, 3000.0, fill)))
        host.send("INF", "250.0")
        host.run(fill * 0.8)
        assert host.inflation_kpa < 240.0  # not there yet
        host.run(fill * 0.5)
        assert host.inflation_kpa == pytest.approx(250.0, abs=3.0)


def test_vacuum_open_level_then_seal_on_the_sheet() -> None:
    host = Host(make_board("sheet"))
    host.send("VAC", "-80.0")
    host.run(1.9)
    assert host.vacuum_kpa == pytest.approx(-60.0, abs=2.0)
    host.run(0.3)
    assert host.vacuum_kpa == pytest.approx(-80.0, abs=2.0)


def test_vacuum_stays_open_with_nothing_to_seal_on() -> None:
    host = Host(make_board("empty"))
    host.send("VAC", "-80.0")
    host.run(4.0)
    assert host.vacuum_kpa == pytest.approx(-60.0, abs=2.0)


def test_slip_scene_loses_the_object_and_the_vacuum_falls_back() -> None:
    host = Host(make_board("slip"))
    host.send("VAC", "-80.0")
    host.run(2.0)
    assert host.vacuum_kpa < -75.0
    host.run(5.0)
    assert host.vacuum_kpa > -65.0
    assert host.board.world.contact.state == "detached"


def test_out_of_envelope_is_refused_and_changes_nothing() -> None:
    host = Host(make_board())
    host.send("INF", "100.0")
    answer = host.send("INF", "301.0")
    assert answer.kind == "ERR" and answer.fields[0] == "RANGE"
    assert host.board.inflation_setpoint_kpa == 100.0
    assert host.send("VAC", "-95.0").kind == "ERR"
    assert host.send("INF", "abc").fields[0] == "ARGS"
    assert host.send("NOPE").fields[0] == "UNKNOWN"


def test_host_may_tighten_limits_but_not_loosen() -> None:
    host = Host(make_board())
    assert host.send("LIM", "200", "500", "60", "500").kind == "OK"
    assert host.send("INF", "210.0").kind == "ERR"
    assert host.send("LIM", "200", "6000", "60", "500").kind == "ERR"


def test_watchdog_vents_both_lines_and_latches_until_cleared() -> None:
    host = Host(make_board())
    host.send("INF", "150.0")
    host.send("VAC", "-80.0")
    host.run(0.5)
    host.run(1.0, heartbeat=False)
    assert p.Fault.WATCHDOG in host.telemetry[-1].faults
    assert host.inflation_kpa < 5.0 and host.vacuum_kpa > -5.0
    assert host.send("INF", "100.0").fields[0] == "FAULT"
    assert host.send("CLR").fields == ("CLR", "02")
    assert host.send("INF", "100.0").kind == "OK"


def test_dwell_limit_vents_inflation() -> None:
    host = Host(make_board())
    host.send("LIM", "250", "1000", "1", "500")
    host.send("INF", "200.0")
    host.run(1.5)
    assert p.Fault.DWELL in host.telemetry[-1].faults
    assert host.board.inflation_setpoint_kpa == 0.0


def test_board_without_a_line_refuses_it_and_leaves_its_field_empty() -> None:
    world = SimWorld(GripperParams(), load_scene("sheet"))
    host = Host(SimBoard(world, BoardConfig(lines=frozenset({"VAC"}))))
    assert host.send("INF", "10.0").fields[0] == "NOLINE"
    host.run(0.05)
    tel = host.telemetry[-1]
    assert tel.inflation_kpa is None and tel.vacuum_kpa is not None


def test_telemetry_rate_is_what_was_asked() -> None:
    host = Host(make_board())
    host.send("RATE", "50")
    host.run(1.0)
    assert 48 <= len(host.telemetry) <= 52


@pytest.mark.parametrize(
    "data, match",
    [
        ({"object": {"surface": "velvet"}}, "surface"),
        ({"object": {"weight_n": "heavy"}}, "weight_n"),
        ({"objekt": {}}, "unknown key"),
        ([1, 2], "mapping"),
        ({"object": {"disturbance": {"load_n": 1}}}, "disturbance"),
    ],
)
def test_bad_scene_names_the_field(data: object, match: str) -> None:
    with pytest.raises(SceneError, match=match):
        scene_from_dict(data, "bad.yaml")


def test_missing_scene_file_is_named() -> None:
    with pytest.raises(SceneError, match="does not exist"):
        load_scene("no_such_scene")


@pytest.mark.parametrize("name, fill", [("alpha_4_5", 0.3), ("alpha_9", 1.2)])
def test_ballooning_chamber_fills_in_the_published_time_fast_first_slow_last(
    name: str, fill: float
) -> None:
    gripper = gripper_params(name)
    assert gripper.volume_ratio(250.0) > 5 * gripper.volume_ratio(0.0)  # the wall balloons
    world = SimWorld(gripper, load_scene("empty"), inflation_sensor=SensorParams(noise_kpa=0.0))
    host = Host(SimBoard(world))
    host.send("INF", "250.0")
    host.run(fill / 2)
    half = host.inflation_kpa
    host.run(fill * 0.45)
    assert host.inflation_kpa < 245.0
    host.run(fill * 0.2)
    assert host.inflation_kpa == pytest.approx(250.0, abs=3.0)
    # The gas needed per kPa grows as the chamber balloons: well past half way at half time.
    assert half > 160.0
