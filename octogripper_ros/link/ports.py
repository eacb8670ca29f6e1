"""Port names that are not device paths: boards a process starts itself, brought by plug-ins.

The link and the driver know no simulated or emulated board. A plug-in (`BoardPlugin`) names the
ports it serves ('sim', 'emulated'), carries the specs of the driver parameters it reads (which
the driver declares, whichever port it opens), reads its own settings from them and builds the
transport factory for those ports. Plug-ins come from the `octogripper_ros.boards`
entry point group (setup.py registers the simulated board and the emulated firmware there), or
from `PORTS.register(plugin)` at a program's edge; every other port name is a serial device.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any

from ..parameters import Param
from .transport import TransportFactory

ENTRY_POINTS = "octogripper_ros.boards"


@dataclass(frozen=True)
class BoardPlugin:
    name: str  # the key of its settings in the driver's settings ('sim')
    ports: frozenset[str]  # the port names it serves
    # The driver's parameters -> its typed settings (settings.SettingsError naming the culprit).
    settings: Callable[[Mapping[str, Any]], object]
    # Its settings and the baud rate -> the transports to its ports (boards start on demand).
    factory: Callable[[object, int], TransportFactory]
    # Ports that may name the regulator and the vacuum board at once (two boards, one rig).
    shared_ports: frozenset[str] = frozenset()
    # The driver parameters `settings` reads: the driver declares them whichever port it opens
    # (a parameters file may set them). Plug-ins that read the same ones carry equal specs.
    parameters: tuple[Param, ...] = ()


class PortRegistry:
    """Which plug-in serves a port name; the entry points are read at the first question."""

    def __init__(self, group: str | None = ENTRY_POINTS) -> None:
        """`group`: the entry point group to load plug-ins from (None: only registered ones)."""
        self._group = group
        self._plugins: dict[str, BoardPlugin] = {}
        self._lock = threading.Lock()
        self._loaded = group is None

    def register(self, plugin: BoardPlugin) -> None:
        """Add a plug-in; ValueError if another one already serves one of its ports."""
        with self._lock:
            self._add(plugin)

    def plugin(self, name: str) -> BoardPlugin:
        """The plug-in of this name (KeyError if none)."""
        return self._all()[name]

    def plugin_for(self, port: str) -> BoardPlugin | None:
        """The plug-in that serves `port`, None for a serial device."""
        return next((p for p in self._all().values() if port in p.ports), None)

    def serves(self, port: str) -> bool:
        return self.plugin_for(port) is not None

    def parameters(self) -> tuple[Param, ...]:
        """Every plug-in's parameters, each once (plug-ins by name); ValueError if two plug-ins
        describe one parameter differently."""
        found: dict[str, tuple[str, Param]] = {}
        for name, plugin in sorted(self._all().items()):
            for spec in plugin.parameters:
                first, known = found.setdefault(spec.name, (name, spec))
                if known != spec:
                    raise ValueError(
                        f"board plug-ins '{first}' and '{name}' describe parameter "
                        f"'{spec.name}' differently"
                    )
        return tuple(spec for _name, spec in found.values())

    def _all(self) -> dict[str, BoardPlugin]:
        with self._lock:
            if not self._loaded:
                assert self._group is not None
                for point in entry_points(group=self._group):
                    self._add(_load(point.name, point.value, point.load))
                self._loaded = True  # only once all loaded: a broken one says so every time
            return dict(self._plugins)

    def _add(self, plugin: BoardPlugin) -> None:
        if self._plugins.get(plugin.name) == plugin:
            return  # the same plug-in twice (an entry point found on two paths)
        if plugin.name in self._plugins:
            raise ValueError(f"a board plug-in named '{plugin.name}' is registered already")
        for other in self._plugins.values():
            if taken := plugin.ports & other.ports:
                raise ValueError(
                    f"port {', '.join(sorted(taken))} of plug-in '{plugin.name}' is served by "
                    f"'{other.name}' already"
                )
        self._plugins[plugin.name] = plugin


def _load(name: str, value: str, load: Callable[[], object]) -> BoardPlugin:
    """An entry point's plug-in, or an error naming the entry point and what went wrong."""
    where = f"board plug-in entry point '{name} = {value}' ({ENTRY_POINTS})"
    try:
        plugin = load()
    except Exception as exc:
        raise ImportError(f"{where} cannot be loaded: {type(exc).__name__}: {exc}") from exc
    if not isinstance(plugin, BoardPlugin):
        raise TypeError(f"{where} is a {type(plugin).__name__}, not a BoardPlugin")
    return plugin


PORTS = PortRegistry()  # the process's registry: the driver's ports resolve here
