"""The driver's settings: one typed object from its parameters to the links (no ROS).

Every field is named after the parameter that sets it, so the parameters map onto the
dataclasses by name, never copied field by field, and a concept keeps one name from the
parameter file to the wire. A port a board plug-in serves (link/ports.py: the simulated board's
'sim', the emulated firmware's 'emulated') gets that plug-in's settings, read by the plug-in
itself (the simulated board's parameters take a `sim_` prefix): nothing here knows a board.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .hardware_types import HardwareSettings
from .link import LinkSettings, PortRouter, SerialPorts, TransportFactory
from .link.ports import PORTS, BoardPlugin, PortRegistry
from .safety import EnvelopeError, SafetyEnvelope, dwell_threshold_for
from .settings import SettingsError, from_mapping


@dataclass(frozen=True)
class DriverSettings:
    hardware: HardwareSettings
    # The settings of each board plug-in a port names, by the plug-in's name ('sim').
    boards: Mapping[str, object] = field(default_factory=dict)


def driver_settings(values: Mapping[str, Any], registry: PortRegistry = PORTS) -> DriverSettings:
    """Build and cross-check the settings; raise SettingsError naming the culprit. `registry`
    says which port names are boards a plug-in starts."""
    # The dwell threshold is no parameter: it follows the maximum (safety.dwell_threshold_for),
    # so no maximum in the parameter's range is refused for it.
    default_max = SafetyEnvelope().max_inflation_kpa
    threshold = dwell_threshold_for(values.get("max_inflation_kpa", default_max))
    try:
        envelope = from_mapping(SafetyEnvelope, values, shared=True, dwell_threshold_kpa=threshold)
    except EnvelopeError as exc:
        raise SettingsError(f"parameter {exc}") from exc
    link = from_mapping(LinkSettings, values, shared=True)
    hardware = from_mapping(HardwareSettings, values, shared=True, link=link, envelope=envelope)
    if link.heartbeat_period_s * 1000.0 >= hardware.watchdog_timeout_ms / 2:
        raise SettingsError(
            f"parameter 'heartbeat_period_s' ({link.heartbeat_period_s!r} s) must be under half "
            f"of 'watchdog_timeout_ms' ({hardware.watchdog_timeout_ms!r} ms): one lost heartbeat "
            "must not trip the board's watchdog"
        )
    try:
        envelope.check_vacuum(hardware.vacuum_level_kpa)
    except EnvelopeError as exc:
        raise SettingsError(f"parameter 'vacuum_level_kpa': {exc}") from exc
    plugins: dict[str, BoardPlugin] = {}
    for port in (hardware.port, hardware.vacuum_port):
        if port and (plugin := registry.plugin_for(port)) is not None:
            plugins[plugin.name] = plugin
    port, plugin = hardware.port, registry.plugin_for(hardware.port)
    shared = plugin.shared_ports if plugin is not None else frozenset()
    if hardware.vacuum_port and hardware.vacuum_port == port and port not in shared:
        raise SettingsError("parameter 'vacuum_port' names the same port as 'port'; leave it ''")
    boards = {name: plugin.settings(values) for name, plugin in sorted(plugins.items())}
    return DriverSettings(hardware, boards)


def transports_for(settings: DriverSettings, registry: PortRegistry = PORTS) -> TransportFactory:
    """Serial ports, with each port a board plug-in serves routed to the boards it starts."""
    serial_ports = SerialPorts(settings.hardware.link.baud)
    if not settings.boards:
        return serial_ports
    routes: dict[str, TransportFactory] = {}
    for name, board_settings in settings.boards.items():
        plugin = registry.plugin(name)
        factory = plugin.factory(board_settings, serial_ports.baud)
        routes.update(dict.fromkeys(plugin.ports, factory))
    return PortRouter(routes, serial_ports)
