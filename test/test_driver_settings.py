"""The driver's parameters: one typed settings object, every declared parameter doing its job.

Defaults are declared once (the settings dataclasses), config/driver.yaml repeats them, every
parameter reaches what it sets, and every range is what the board itself accepts.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml
from test_sim_board import Host

from octogripper_ros.driver_settings import DriverSettings, driver_settings
from octogripper_ros.hardware_types import HardwareSettings
from octogripper_ros.link import wire as p
from octogripper_ros.nodes.driver_params import PARAMS
from octogripper_ros.parameters import Param
from octogripper_ros.settings import SettingsError
from octogripper_ros.sim.board import MAX_ERROR_TEXT, SimBoard, fit_text
from octogripper_ros.sim.factory import SimSettings

ROOT = Path(__file__).resolve().parents[1]
SPECS = {spec.name: spec for spec in PARAMS}
DEFAULTS = {spec.name: spec.default for spec in PARAMS}
# Parameters the node itself uses (publishing, the marker, start-up), not the hardware.
NODE_ONLY = {
    "control_rate_hz",
    "ambient_pressure_pa",
    "pressure_variance_pa2",
    "frame_id",
    "autostart",
    "arm_taper_deg",
    "shape_rate_hz",
    "wrap_kpa",
    "log_reminder_s",
}
OTHER_STRINGS = {"sim_scene": "empty", "sim_link_path": "/tmp/elsewhere", "port": "/dev/ttyX"}


def test_every_default_in_driver_yaml_equals_the_declared_default() -> None:
    data = yaml.safe_load((ROOT / "config" / "driver.yaml").read_text())
    values = data["/**"]["ros__parameters"]
    assert set(values) == set(DEFAULTS), set(values) ^ set(DEFAULTS)
    for name, value in values.items():
        assert value == DEFAULTS[name] and type(value) is type(DEFAULTS[name]), name


def test_the_declared_defaults_are_the_settings_defaults() -> None:
    settings = driver_settings(DEFAULTS)
    assert settings == DriverSettings(HardwareSettings(), {"sim": SimSettings()})


def other_value(spec: Param) -> Any:
    """A legal value different from the default."""
    if isinstance(spec.default, bool):
        return not spec.default
    if spec.choices:
        return next(c for c in spec.choices if c != spec.default)
    if isinstance(spec.default, str):
        return OTHER_STRINGS.get(spec.name, spec.default + "x")
    assert spec.low is not None and spec.high is not None
    if spec.default > spec.low:
        value = spec.low + (spec.default - spec.low) / 2
    else:
        value = (spec.default + spec.high) / 2
    return type(spec.default)(value)


@pytest.mark.parametrize("name", sorted(set(DEFAULTS) - NODE_ONLY))
def test_every_parameter_reaches_the_settings(name: str) -> None:
    # sim_seed and sim_leak_per_s were declared and never reached the board (issue 10).
    changed = driver_settings({**DEFAULTS, name: other_value(SPECS[name])})
    assert changed != driver_settings(DEFAULTS), f"parameter '{name}' changes nothing"


def test_node_only_parameters_are_declared() -> None:
    assert set(DEFAULTS) >= NODE_ONLY


def readings(settings: DriverSettings, n: int = 20) -> list[float]:
    sim = settings.boards["sim"]
    assert isinstance(sim, SimSettings)
    world = sim.world()
    return [world.read_vacuum_kpa() for _ in range(n)]


def test_sim_seed_makes_the_simulated_noise_repeatable() -> None:
    seeded = driver_settings({**DEFAULTS, "sim_seed": 7})
    assert readings(seeded) == readings(seeded)
    assert readings(seeded) != readings(driver_settings({**DEFAULTS, "sim_seed": 8}))
    assert readings(driver_settings(DEFAULTS)) != readings(driver_settings(DEFAULTS))


def held_pressure(settings: DriverSettings) -> float:
    sim = settings.boards["sim"]
    assert isinstance(sim, SimSettings)
    host = Host(SimBoard(sim.world()))
    host.send("INF", "100.0")
    host.run(1.0)
    return host.board.world.inflation.pressure_kpa


def test_sim_leak_reaches_the_simulated_chamber() -> None:
    tight = held_pressure(driver_settings(DEFAULTS))
    leaky = held_pressure(driver_settings({**DEFAULTS, "sim_leak_per_s": 5.0}))
    assert tight == pytest.approx(100.0, abs=0.5) and leaky < tight - 1.0


@pytest.mark.parametrize("end", ["low", "high"])
def test_the_vacuum_level_range_is_what_the_board_accepts(end: str) -> None:
    spec = SPECS["vacuum_level_kpa"]
    host = Host(SimBoard(SimSettings(noise_kpa=0.0).world()))
    assert spec.low is not None and spec.high is not None
    level = spec.low if end == "low" else spec.high
    assert host.send("VAC", p.format_kpa(level)).kind == p.Kind.OK
    if end == "low":  # just past the declared range the board refuses: so does the node
        answer = host.send("VAC", p.format_kpa(level - 0.1))
        assert answer.kind == p.Kind.ERROR and answer.fields[0] == "RANGE"
        assert (
            answer.fields[1] == f"VAC {level - 0.1:.1f} kPa is deeper than the floor {level:g} kPa"
        )


def test_a_setting_the_board_would_refuse_names_the_parameter() -> None:
    with pytest.raises(SettingsError, match="'vacuum_level_kpa'"):
        driver_settings({**DEFAULTS, "vacuum_level_kpa": -85.0})
    with pytest.raises(SettingsError, match="'heartbeat_period_s'"):
        driver_settings({**DEFAULTS, "heartbeat_period_s": 0.3})


def test_board_refusal_texts_fit_the_frame_and_are_never_cut_mid_word() -> None:
    host = Host(SimBoard(SimSettings(noise_kpa=0.0).world()))
    for fields in (("INF", "1e308"), ("INF", "-1e-37"), ("VAC", "-85.0"), ("LIM", "1", "2", "3")):
        answer = host.send(*fields)
        assert answer.kind == p.Kind.ERROR
        text = answer.fields[1]
        assert len(text) <= MAX_ERROR_TEXT, text
        assert not text.endswith(("kP", "setpo", "exce")), text
    long = "inflation setpoint 123456789.123456789 kPa exceeds max_inflation 250.0 by far"
    short = fit_text(long)
    assert len(short) <= MAX_ERROR_TEXT and short.endswith(" ~")
    assert long.startswith(short[:-2]) and long[len(short) - 2] == " "  # ends on a word
