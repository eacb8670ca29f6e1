"""The link stack: how the host reaches one controller board and talks to it.

Layers, each a module named by its job (docs/PROTOCOL.md describes the wire):

    wire       frames, CRC-16, the stream decoder, typed Telemetry and Identity (no I/O)
    checks     what the engine judges without state of its own: telemetry order, identity
    contact_report  the CON frame: a board's own contact decision, and its order (no I/O)
    events     the words the engine speaks: Request in; Write, Open, Close, ... Resolve out
    handshake  ID, VENT, LIM, CLR, RATE on every (re)connect, without I/O (the engine drives it)
    engine     LinkEngine: the host side of the protocol as a state machine without I/O
    client     LinkClient: a LinkEngine and a Transport on one I/O thread; callers get Futures
    transport  Transport and TransportFactory; serial ports; PortRouter
    ports      the registry that maps port names ('sim', 'emulated') to boards a process
               starts itself, brought by plug-ins (entry points): the link knows no board
    errors, settings, status   the words the layers share

The names below are the package's public surface; the rest is internal to it.
"""

from . import wire
from .client import ContactCallback, LinkClient, StateCallback, TelemetryCallback
from .contact_report import FEATURE as CONTACT_FEATURE
from .contact_report import ContactReport
from .engine import LinkEngine
from .errors import (
    LinkDown,
    LinkError,
    NoAnswer,
    RequestRefused,
    Superseded,
    WrongDevice,
    describe_open_error,
)
from .events import (
    Close,
    ContactReceived,
    Event,
    Open,
    Request,
    Resolve,
    StateChanged,
    TelemetryReceived,
    Write,
)
from .settings import BoardLimits, LinkSettings
from .status import LinkState, LinkStats
from .transport import (
    LOCK_SUFFIX,
    PortRouter,
    SerialPorts,
    SerialTransport,
    Transport,
    TransportError,
    TransportFactory,
    link_path_problem,
    not_a_serial_port,
    present_ports,
)

__all__ = [
    "CONTACT_FEATURE",
    "LOCK_SUFFIX",
    "BoardLimits",
    "Close",
    "ContactCallback",
    "ContactReceived",
    "ContactReport",
    "Event",
    "LinkClient",
    "LinkDown",
    "LinkEngine",
    "LinkError",
    "LinkSettings",
    "LinkState",
    "LinkStats",
    "NoAnswer",
    "Open",
    "PortRouter",
    "Request",
    "RequestRefused",
    "Resolve",
    "SerialPorts",
    "SerialTransport",
    "StateCallback",
    "StateChanged",
    "Superseded",
    "TelemetryCallback",
    "TelemetryReceived",
    "Transport",
    "TransportError",
    "TransportFactory",
    "Write",
    "WrongDevice",
    "describe_open_error",
    "link_path_problem",
    "not_a_serial_port",
    "present_ports",
    "wire",
]
