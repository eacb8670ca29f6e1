"""Port names resolve through a registry of board plug-ins: the driver's settings and the link
know no simulated or emulated board, which plug in through entry points."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest

from octogripper_ros.driver_settings import driver_settings, transports_for
from octogripper_ros.link import (
    PortRouter,
    SerialPorts,
    SerialTransport,
    Transport,
    TransportFactory,
)
from octogripper_ros.link.ports import PORTS, BoardPlugin, PortRegistry
from octogripper_ros.nodes.driver_params import DRIVER_PARAMS, PARAMS, with_boards
from octogripper_ros.parameters import Change, Param
from octogripper_ros.settings import SettingsError


class BenchBoards:
    """A plug-in's factory: hands out transports to boards named 'bench'."""

    def __init__(self, settings: object, baud: int) -> None:
        self.settings, self.baud, self.closed = settings, baud, False

    def transport(self, port: str, lines: frozenset[str]) -> Transport:
        return SerialTransport(port, self.baud, device=lambda: None)

    def close(self) -> None:
        self.closed = True


def bench_settings(values: Mapping[str, Any]) -> object:
    if values.get("bench_fail"):
        raise SettingsError("parameter 'bench_fail': asked to fail")
    return ("bench", values.get("bench_rate", 1))


def bench_factory(settings: object, baud: int) -> TransportFactory:
    return BenchBoards(settings, baud)


BENCH_RATE = Param("bench_rate", 1, "rate of the bench board", 1, 10, change=Change.CONFIGURE)
BENCH = BoardPlugin(
    "bench", frozenset({"bench"}), bench_settings, bench_factory, parameters=(BENCH_RATE,)
)
SIM_PARAMETERS = {
    "sim_scene", "sim_gripper", "sim_noise_kpa", "sim_link_path", "sim_seed", "sim_leak_per_s"
}  # fmt: skip


def test_the_installed_plugins_serve_the_simulated_and_emulated_ports() -> None:
    for port in ("sim", "emulated", "emulated-proportional"):
        assert PORTS.serves(port), port
    assert not PORTS.serves("/dev/ttyACM0")
    assert PORTS.plugin("sim").ports == {"sim"}


def test_without_plugins_every_port_is_a_serial_device() -> None:
    bare = PortRegistry(group=None)
    settings = driver_settings({"port": "sim"}, bare)
    assert settings.boards == {}
    assert isinstance(transports_for(settings, bare), SerialPorts)


def test_a_registered_plugin_gets_its_port_its_settings_and_routes() -> None:
    registry = PortRegistry(group=None)
    registry.register(BENCH)
    settings = driver_settings({"port": "bench", "bench_rate": 5}, registry)
    assert settings.boards == {"bench": ("bench", 5)}
    transports = transports_for(settings, registry)
    assert isinstance(transports, PortRouter)
    boards = transports.factory_for("bench")
    assert isinstance(boards, BenchBoards) and boards.settings == ("bench", 5)
    assert isinstance(transports.factory_for("/dev/ttyUSB0"), SerialPorts)
    transports.close()
    assert boards.closed


def test_a_plugins_refusal_names_its_parameter() -> None:
    registry = PortRegistry(group=None)
    registry.register(BENCH)
    with pytest.raises(SettingsError, match="parameter 'bench_fail': asked to fail"):
        driver_settings({"port": "bench", "bench_fail": True}, registry)


def test_one_port_for_both_lines_only_where_the_plugin_allows_it() -> None:
    registry = PortRegistry(group=None)
    registry.register(BENCH)
    with pytest.raises(SettingsError, match="'vacuum_port' names the same port"):
        driver_settings({"port": "bench", "vacuum_port": "bench"}, registry)
    driver_settings({"port": "sim", "vacuum_port": "sim"})  # two simulated boards, one world
    with pytest.raises(SettingsError, match="'vacuum_port' names the same port"):
        driver_settings({"port": "emulated", "vacuum_port": "emulated"})


def test_the_installed_plugins_carry_the_sim_parameters_once() -> None:
    # The simulated board and the emulated firmware's rig read the same sim_* parameters.
    assert {p.name for p in PORTS.plugin("sim").parameters} == SIM_PARAMETERS
    assert PORTS.plugin("emulated").parameters == PORTS.plugin("sim").parameters
    assert sorted(p.name for p in PORTS.parameters()) == sorted(SIM_PARAMETERS)


def test_the_driver_declares_its_own_parameters_and_the_plugins() -> None:
    assert [*DRIVER_PARAMS, *PORTS.parameters()] == PARAMS
    assert not SIM_PARAMETERS & {p.name for p in DRIVER_PARAMS}  # it names no board itself
    registry = PortRegistry(group=None)
    assert with_boards(DRIVER_PARAMS, registry) == DRIVER_PARAMS
    registry.register(BENCH)
    assert with_boards(DRIVER_PARAMS, registry) == [*DRIVER_PARAMS, BENCH_RATE]


def test_a_plugin_parameter_named_like_the_drivers_own_is_refused() -> None:
    registry = PortRegistry(group=None)
    baud = Param("baud", 9600, "the bench's own baud rate")
    registry.register(
        BoardPlugin("x", frozenset({"x"}), bench_settings, bench_factory, parameters=(baud,))
    )
    with pytest.raises(ValueError, match="the driver's own parameter 'baud'"):
        with_boards(DRIVER_PARAMS, registry)


def test_two_plugins_share_a_parameter_only_if_they_describe_it_alike() -> None:
    registry = PortRegistry(group=None)
    registry.register(BENCH)
    same = BoardPlugin(
        "twin", frozenset({"twin"}), bench_settings, bench_factory, parameters=(BENCH_RATE,)
    )
    registry.register(same)
    assert registry.parameters() == (BENCH_RATE,)
    other_range = Param("bench_rate", 1, "rate of the bench board", 1, 20, change=Change.CONFIGURE)
    registry.register(
        BoardPlugin(
            "odd", frozenset({"odd"}), bench_settings, bench_factory, parameters=(other_range,)
        )
    )
    with pytest.raises(ValueError, match="'bench' and 'odd' describe parameter 'bench_rate'"):
        registry.parameters()


def test_a_broken_entry_point_is_named_every_time_it_is_asked_for(tmp_path: Path) -> None:
    """A plug-in installed beside this package whose module fails to import."""
    dist = tmp_path / "broken_boards-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-boards\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[octogripper_test.boards]\nbad = no_such_module:X\n")
    sys.path.insert(0, str(tmp_path))
    try:
        registry = PortRegistry("octogripper_test.boards")
        for _ in range(2):
            with pytest.raises(ImportError, match=r"'bad = no_such_module:X'.*cannot be loaded"):
                registry.serves("bad")
    finally:
        sys.path.remove(str(tmp_path))


def test_two_plugins_cannot_claim_one_port() -> None:
    registry = PortRegistry(group=None)
    registry.register(BENCH)
    registry.register(BENCH)  # the same one again (found on two paths): no change
    other = BoardPlugin("other", frozenset({"bench", "x"}), bench_settings, bench_factory)
    with pytest.raises(ValueError, match="port bench of plug-in 'other' is served by 'bench'"):
        registry.register(other)
    assert not registry.serves("x")


BOARDS = ("octogripper_ros.sim", "octogripper_ros.emulated")
BOARD_MODULES = f"sorted(m for m in sys.modules if m.startswith({BOARDS!r}))"


def imported_boards(code: str) -> str:
    """The board modules a fresh interpreter holds after `code`."""
    script = f"import sys\n{code}\nprint({BOARD_MODULES})"
    return subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    ).stdout.strip()


def test_the_driver_logic_and_the_link_import_no_board() -> None:
    modules = "octogripper_ros.driver_settings, octogripper_ros.hardware, octogripper_ros.link"
    assert imported_boards(f"import {modules}") == "[]"
    # The boards load as plug-ins when a port name is looked up, not before.
    looked_up = imported_boards(f"import {modules}\noctogripper_ros.link.ports.PORTS.serves('sim')")
    assert "octogripper_ros.sim.factory" in looked_up
