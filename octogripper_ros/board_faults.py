"""BoardFaults: what each board has latched, per port, as its telemetry last said (no ROS, no
I/O, no lock: its owner serialises the calls).

    faults = BoardFaults(["inf", "vac"])
    new = faults.report("inf", telemetry.faults)   # the bits latched since the last report
    faults.of("inf"), faults.latched                # one board's; every board's together
    faults.clear("inf")                            # its clear_faults answered, or a handshake

A board that latched a venting fault (VENTING_FAULTS) has vented a line by itself: whatever the
host asked it before is void, and it refuses to inflate until its faults are cleared.
"""

from __future__ import annotations

from collections.abc import Iterable

from .link import wire as p

# Faults whose board action vents a line: whatever the host asked before is void.
VENTING_FAULTS = p.Fault.WATCHDOG | p.Fault.OVERPRESSURE | p.Fault.DWELL


class BoardFaults:
    def __init__(self, ports: Iterable[str] = ()) -> None:
        self._by_port: dict[str, p.Fault] = dict.fromkeys(ports, p.Fault(0))

    def add(self, port: str) -> None:
        """A board on `port`, nothing latched yet."""
        self._by_port[port] = p.Fault(0)

    def report(self, port: str, faults: p.Fault) -> p.Fault:
        """The board's telemetry says `faults` are latched; return the bits that are new."""
        new = faults & ~self._by_port[port]
        self._by_port[port] = faults
        return new

    def clear(self, port: str) -> None:
        """Nothing latched on `port` any more (its clear_faults answered, or a handshake).
        KeyError for a port it does not know, as report and of: nothing is cleared silently."""
        if port not in self._by_port:
            raise KeyError(port)
        self._by_port[port] = p.Fault(0)

    def of(self, port: str) -> p.Fault:
        return self._by_port[port]

    @property
    def latched(self) -> p.Fault:
        """Every board's latched faults together."""
        faults = p.Fault(0)
        for bits in self._by_port.values():
            faults |= bits
        return faults

    def by_port(self) -> dict[str, p.Fault]:
        """A copy: port -> latched faults."""
        return dict(self._by_port)


def vented_by_itself(new: p.Fault) -> bool:
    """Newly latched `new` faults mean the board vented a line on its own."""
    return bool(new & VENTING_FAULTS)


__all__ = ["VENTING_FAULTS", "BoardFaults", "vented_by_itself"]
