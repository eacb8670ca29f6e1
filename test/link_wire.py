"""A LinkEngine driven by hand: an injected clock and a board answering each frame."""

from __future__ import annotations

from fuzz_harness import board_answer, frames_written

from octogripper_ros.link import (
    BoardLimits,
    Event,
    LinkEngine,
    LinkSettings,
    LinkState,
    Open,
    Request,
    Resolve,
)
from octogripper_ros.link import wire as p

SETTINGS = LinkSettings(ack_timeout_s=0.2, retries=2, reconnect_period_s=0.5, publish_rate_hz=50)
LIMITS = BoardLimits(200.0, 900.0, 30.0, 400.0)
BOTH = frozenset({"INF", "VAC"})


def tel(seq: int, ms: int) -> bytes:
    return p.encode(p.Telemetry(seq, ms, 1.0, 0.0, p.Status(0), p.Fault(0)).to_frame())


class Wire:
    """A board at the other end of an engine, answering by hand."""

    def __init__(self, engine: LinkEngine | None = None) -> None:
        self.engine = engine or LinkEngine("test", SETTINGS, LIMITS, BOTH)
        self.now = 0.0
        self.sent: list[p.Frame] = []
        self.events: list[Event] = []

    def run(self, events: list[Event]) -> list[p.Frame]:
        """Carry out events as the link's shell does: complete futures, collect the frames."""
        self.events += events
        for event in events:
            if isinstance(event, Resolve):
                event.apply()
        frames = frames_written(events)
        self.sent += frames
        return frames

    def poll(self, dt: float = 0.0) -> list[p.Frame]:
        self.now += dt
        return self.run(self.engine.poll(self.now))

    def answer(self, frame: p.Frame, reply: p.Frame | None = None) -> list[p.Frame]:
        data = p.encode(reply or board_answer(frame))
        return self.run(self.engine.feed(data, self.now))

    def connect(self, asked: bool = False) -> list[p.Frame]:
        """Open when the engine asks (`asked`: it has already) and answer the handshake."""
        assert asked or self.engine.poll(self.now) == [Open()]
        first = len(self.sent)
        frames = self.run(self.engine.opened(self.now))
        while frames:
            frames = self.answer(frames[0])
        assert self.engine.state is LinkState.CONNECTED, self.engine.state_message
        return self.sent[first:]

    def request(self, kind: str, *fields: str, urgent: bool = False) -> Request:
        generation = self.engine.connected_generation
        assert generation is not None
        request = Request(kind, fields, generation=generation, urgent=urgent)
        self.run(self.engine.submit(request))
        return request
