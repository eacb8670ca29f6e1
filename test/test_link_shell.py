"""The link's shell owns its engine: the engine hands completed requests back as events instead
of running callers' callbacks, and callers' threads reach the engine only through the inbox."""

from __future__ import annotations

from concurrent.futures import Future

from fuzz_harness import board_answer, frames_written
from link_wire import Wire

from octogripper_ros.link import (
    BoardLimits,
    LinkClient,
    LinkDown,
    LinkSettings,
    LinkState,
    Request,
    Resolve,
)
from octogripper_ros.link import wire as p


class AnsweringPort:
    """A port with a well-behaved board behind it, in memory: every frame written is answered."""

    name = "memory"

    def __init__(self) -> None:
        self.sent: list[p.Frame] = []
        self._replies = b""

    def open(self) -> None:
        pass

    def close(self) -> None:
        pass

    def read(self, timeout: float) -> bytes:
        data, self._replies = self._replies, b""
        return data

    def write(self, data: bytes) -> None:
        for frame in p.FrameDecoder().feed(data):
            self.sent.append(frame)
            self._replies += p.encode(board_answer(frame))

    def wake(self) -> None:
        pass


def test_an_answer_is_handed_back_and_its_future_completes_only_when_the_shell_applies_it() -> None:
    wire = Wire()
    wire.connect()
    generation = wire.engine.connected_generation
    assert generation is not None
    request = Request(p.Kind.CLEAR_FAULTS, generation=generation)
    done: list[str] = []
    request.future.add_done_callback(lambda _f: done.append("callback"))
    assert wire.engine.submit(request) == []
    [frame] = frames_written(wire.engine.poll(wire.now + 0.001))
    events = wire.engine.feed(p.encode(board_answer(frame)), wire.now + 0.002)
    assert not request.future.done() and done == []  # no caller's callback ran inside feed()
    [resolve] = [e for e in events if isinstance(e, Resolve)]
    resolve.apply()
    assert request.future.result(timeout=0).fields[0] == p.Kind.CLEAR_FAULTS
    assert done == ["callback"]


def test_a_refused_submit_is_handed_back_too() -> None:
    wire = Wire()
    early = Request(p.Kind.SET_INFLATION, ("10.0",))
    [resolve] = wire.engine.submit(early)  # not connected: refused, as an event
    assert isinstance(resolve, Resolve) and not early.future.done()
    resolve.apply()
    assert isinstance(early.future.exception(timeout=0), LinkDown)


def test_a_future_its_caller_cancelled_is_left_cancelled() -> None:
    future: Future[p.Frame] = Future()
    assert future.cancel()
    Resolve(future, error=LinkDown("gone")).apply()
    assert future.cancelled()


def test_a_future_its_caller_completed_is_left_as_it_is_and_the_shell_goes_on() -> None:
    future: Future[p.Frame] = Future()  # submit() hands callers the request's own future
    mine = p.Frame(1, p.Kind.OK, (p.Kind.VENT,))
    future.set_result(mine)
    Resolve(future, error=LinkDown("gone")).apply()  # must not raise on the I/O thread
    assert future.result(timeout=0) is mine


def test_set_limits_reaches_the_engine_on_the_io_loop_and_the_next_handshake_sends_them() -> None:
    port = AnsweringPort()
    now = [0.0]
    client = LinkClient(port, LinkSettings(), BoardLimits(), clock=lambda: now[0])
    lowered = BoardLimits(max_inflation_kpa=120.0)
    refused = client.set_limits(lowered)  # the link is down: the LIM itself fails at once
    assert isinstance(refused.exception(timeout=0), LinkDown)
    assert client.engine.limits == BoardLimits()  # the caller's thread wrote no engine state
    for _ in range(12):  # the I/O loop's turns: it takes the limits, then opens and handshakes
        client.step()
        now[0] += 0.001
    assert client.engine.limits == lowered
    assert client.state is LinkState.CONNECTED, client.state_message
    [lim] = [f for f in port.sent if f.kind == p.Kind.SET_LIMITS]
    assert lim.fields == lowered.to_fields()
    client.stop(vent=False)
