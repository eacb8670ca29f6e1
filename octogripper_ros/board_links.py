"""The link(s) GripperHardware (hardware.py) holds to its board(s), as a set (no ROS, no lock).

One board carrying both lines, or the regulator and the vacuum generator on ports of their own:
built from the settings on the transports of the caller's factory, seen as one LinkView each,
the worst of them named, and stopped with a VENT each, in words for a log line.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future, wait
from dataclasses import replace

from .hardware_types import WIRE_LINE, HardwareSettings, Line, LinkCallback, LinkView
from .link import LinkClient, LinkState, TransportFactory
from .link import wire as p

# link.TelemetryCallback with the port in front, so one callback serves both boards.
PortTelemetryCallback = Callable[[str, p.Telemetry, float], None]  # (port, telemetry, host time)

_LINK_ORDER = (LinkState.DISCONNECTED, LinkState.CONNECTING, LinkState.CONNECTED)


def build_links(
    settings: HardwareSettings,
    transports: TransportFactory,
    on_telemetry: PortTelemetryCallback,
    on_state: LinkCallback,
    clock: Callable[[], float],
) -> dict[Line, LinkClient]:
    """Line -> the link that carries it (one link for both when there is no vacuum_port)."""

    def client(port: str, lines: frozenset[str]) -> LinkClient:
        transport = transports.transport(port, lines)
        name = transport.name
        return LinkClient(
            transport,
            settings.link,
            settings.board_limits,
            lines,
            on_telemetry=lambda tel, t: on_telemetry(name, tel, t),
            on_state=lambda state, message: on_state(name, state, message),
            clock=clock,
        )

    if not settings.vacuum_port:  # one board carries both lines
        return dict.fromkeys(Line, client(settings.port, frozenset(WIRE_LINE.values())))
    return {
        line: client(port, frozenset({WIRE_LINE[line]}))
        for line, port in ((Line.INFLATION, settings.port), (Line.VACUUM, settings.vacuum_port))
    }


def unique(clients: dict[Line, LinkClient]) -> list[LinkClient]:
    """Each link once, in line order."""
    return list({id(c): c for c in clients.values()}.values())


def worst(clients: list[LinkClient]) -> LinkClient:
    """The link furthest from connected (the first of them)."""
    return min(clients, key=lambda c: _LINK_ORDER.index(c.state))


def link_views(clients: dict[Line, LinkClient], faults: dict[str, p.Fault]) -> list[LinkView]:
    """Each link as it is now; `faults`: port -> what its board has latched."""
    return [
        LinkView(
            client.port,
            tuple(line for line, c in clients.items() if c is client),
            client.state,
            client.state_message,
            replace(client.stats),  # copies: the counters go on on the I/O thread
            replace(client.decoder_stats),
            faults[client.port],
            client.identity,
        )
        for client in unique(clients)
    ]


def vent_and_stop(clients: list[LinkClient], transports: TransportFactory, confirm_s: float) -> str:
    """VENT each link, await the answers up to `confirm_s`, stop the links, close the ports;
    say what became of each VENT."""
    # Each link as it was, and its VENT (failed at once where the link is not up).
    links = [(client, client.state, client.vent()) for client in clients]
    wait([vent for _client, _state, vent in links], timeout=confirm_s)
    outcomes = [(client.port, vent_outcome(vent, state)) for client, state, vent in links]
    for client, state, _vent in links:
        # A connected link's VENT above is queued: it goes before the port closes. One
        # still in its handshake gets its VENT from the engine as it stops.
        client.stop(vent=state is not LinkState.CONNECTED)
    transports.close()
    if len(outcomes) == 1:
        return outcomes[0][1]
    return "; ".join(f"{port}: {outcome}" for port, outcome in outcomes)


def vent_outcome(vent: Future[p.Frame], link: LinkState) -> str:
    """What became of a stop's VENT on a link that was `link`, in words for a log line."""
    if link is LinkState.CONNECTING:
        return "VENT sent during the link's handshake, not confirmed"
    if link is LinkState.DISCONNECTED:
        return "not vented (the link is down): the board vents by its own watchdog"
    if not vent.done():
        return "VENT sent, not yet confirmed by the board"
    if (error := vent.exception()) is not None:
        return f"VENT sent, not confirmed ({error})"
    return "vented (the board confirmed)"


__all__ = [
    "PortTelemetryCallback",
    "build_links",
    "link_views",
    "unique",
    "vent_and_stop",
    "vent_outcome",
    "worst",
]
