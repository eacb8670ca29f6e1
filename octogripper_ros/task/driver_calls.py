"""The task's commands to the driver's vent and set_vacuum services, in the order the machine
gave them (no ROS).

    calls = DriverCalls()
    send = calls.vent(now) / calls.vacuum(on, now)   # the calls to make now
    send, failure = calls.answered(call_id, ok, text, now)
    send, failures = calls.tick(now)                 # calls that never answered

Each service call is its own request, so two calls made one after the other can reach the
driver in either order. The driver's link lets a VENT void a vacuum-on still queued behind it
(nothing but the vent may follow a vent): a release and a grip at once (vent, vacuum off,
vacuum on) could then end with the grip's vacuum-on "overtaken by VENT", and the fresh attempt
failed on a fault of its own making. So:

- a vent goes out at once, always (a vent never waits);
- set_vacuum calls go one at a time, in order, and only the latest wish waits: a storm of
  goals turns into the last state asked for, not a queue;
- a vacuum-on waits until every vent sent before it has answered;
- a failed call is a failure (to report) only if nothing newer has replaced it; a call that has
  not answered within `answer_timeout_s` has failed, and its late answer is ignored.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum


class CallKind(StrEnum):
    VENT = "vent"
    VACUUM = "set_vacuum"


@dataclass(frozen=True)
class Call:
    """Make this service call; feed its answer back with `call_id`."""

    call_id: int
    kind: CallKind
    on: bool = False  # set_vacuum's data


class DriverCalls:
    def __init__(self, answer_timeout_s: float = 5.0) -> None:
        self.answer_timeout_s = answer_timeout_s
        self._next_id = 0
        self._in_flight: dict[int, tuple[Call, float]] = {}  # call -> (call, sent at)
        self._wanted: bool | None = None  # a vacuum state not sent yet
        self.stats = {"sent": 0, "coalesced": 0, "moot_failures": 0, "timeouts": 0}

    def vent(self, now: float) -> list[Call]:
        return [self._send(CallKind.VENT, False, now)]

    def vacuum(self, on: bool, now: float) -> list[Call]:
        if self._wanted is not None:
            self.stats["coalesced"] += 1
        self._wanted = on
        return self._pump(now)

    def answered(self, call_id: int, ok: bool, text: str, now: float) -> tuple[list[Call], str]:
        """The answer to `call_id`: the calls to make now, and the failure to report ('' if
        none: it succeeded, was replaced by a newer wish, or had already timed out)."""
        entry = self._in_flight.pop(call_id, None)
        if entry is None:
            return [], ""  # timed out before: already reported
        call = entry[0]
        failure = "" if ok else f"driver {call.kind} failed: {text}"
        if failure and call.kind is CallKind.VACUUM and self._wanted is not None:
            self.stats["moot_failures"] += 1
            failure = ""  # a newer wish goes out next: this one's fate no longer matters
        return self._pump(now), failure

    def tick(self, now: float) -> tuple[list[Call], list[str]]:
        late = [c for c, t in self._in_flight.values() if now - t >= self.answer_timeout_s]
        calls: list[Call] = []
        failures: list[str] = []
        for call in late:
            self.stats["timeouts"] += 1
            text = f"no answer within {self.answer_timeout_s:g} s"
            sent, failure = self.answered(call.call_id, False, text, now)
            calls += sent
            failures += [failure] if failure else []
        return calls, failures

    @property
    def idle(self) -> bool:
        """Nothing in flight and nothing waiting."""
        return not self._in_flight and self._wanted is None

    def _pump(self, now: float) -> list[Call]:
        wanted = self._wanted
        if wanted is None:
            return []
        kinds = [c.kind for c, _ in self._in_flight.values()]
        if CallKind.VACUUM in kinds or (wanted and CallKind.VENT in kinds):
            return []  # one set_vacuum at a time; a vacuum-on after the vents before it
        self._wanted = None
        return [self._send(CallKind.VACUUM, wanted, now)]

    def _send(self, kind: CallKind, on: bool, now: float) -> Call:
        self._next_id += 1
        self.stats["sent"] += 1
        call = Call(self._next_id, kind, on)
        self._in_flight[call.call_id] = (call, now)
        return call
