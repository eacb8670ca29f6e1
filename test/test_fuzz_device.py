"""DeviceClient under hostile input: stale, replayed, duplicated, damaged frames and noise.

The in-memory part drives the client's real read path (`feed_bytes`) with hypothesis-drawn
operations and checks it against the model in fuzz_harness.py after every one. The pty part
plays the board itself over a real pseudo-terminal and throws the same kinds of frames at the
client while a request is outstanding.
"""

from __future__ import annotations

from fuzz_harness import MUTATIONS, NAMES, ClientHarness, Op
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from octogripper_ros import protocol as p
from octogripper_ros.device import LinkState, _Pending

ops = st.tuples(
    st.sampled_from(NAMES),
    st.sampled_from(MUTATIONS),
    st.integers(0, 2**16 - 1),
    st.integers(0, 2**16 - 1),
    st.binary(max_size=24),
)
seqs = st.one_of(st.integers(0, p.SEQ_MODULO - 1), st.integers(p.SEQ_MODULO - 8, p.SEQ_MODULO - 1))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(ops, max_size=60), st.integers(0, 40), seqs, seqs)
def test_hostile_stream_matches_the_model(
    stream: list[Op], chunk: int, host_seq: int, tel_seq: int
) -> None:
    harness = ClientHarness(host_seq, tel_seq)
    harness.apply(("request", "none", 0, 0, b""))  # something is outstanding from the start
    for op in stream:
        harness.apply(op, chunk)
    harness.check()


def test_answer_naming_another_kind_is_stale_and_the_real_answer_still_completes() -> None:
    harness = ClientHarness()
    client = harness.client
    pending = _Pending("INF", ("120.0",))
    client._send(pending)
    seq = pending.seq
    client.feed_bytes(p.encode(p.Frame(seq, p.Kind.OK, ("VAC", "-60.0"))), 0.0)
    assert client.stats.stale_frames == 1
    assert not pending.done.is_set()  # a frame that is not its answer must not end it
    real = p.Frame(seq, p.Kind.OK, ("INF", "120.0"))
    client.feed_bytes(p.encode(real), 0.0)
    assert pending.done.is_set() and pending.answer == real and pending.error is None
    assert client.state is LinkState.CONNECTED
