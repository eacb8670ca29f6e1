"""The ports of the contact detector that the shared table runs: each takes a ContactConfig and a
table `Stream` and returns the `Outcome`. `python` is task/contact.py, the specification."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict

from contact_table import SAMPLE, START, Decision, Outcome, Stream

from octogripper_ros.task.contact import ContactConfig, ContactDetector, ContactEvent


def _decision(e: ContactEvent) -> Decision:
    assert e.rule is not None, "the detector names the rule of every decision"
    return Decision(
        e.kind.value, e.rule.value, round(e.t * 1000.0), round(e.onset_t * 1000.0),
        e.baseline_kpa, e.level_kpa, e.delta_kpa, e.samples,
    )  # fmt: skip


def run_python(config: ContactConfig, stream: Stream) -> Outcome:
    det = ContactDetector(config)
    events = []
    for code, t_ms, kpa in zip(
        stream.code.tolist(), stream.t_ms.tolist(), stream.kpa.tolist(), strict=True
    ):
        if code == SAMPLE:
            ev = det.update(t_ms / 1000.0, kpa)
            if ev is not None:
                events.append(_decision(ev))
        elif code == START:
            det.start(t_ms / 1000.0)
        else:
            det.stop()
    stats = asdict(det.stats)
    return Outcome(
        events, det.state.value, det.baseline_kpa, det.noise_kpa, det.sealed_level_kpa,
        det.seal_threshold_kpa, stats,
    )  # fmt: skip


PORTS: dict[str, Callable[[ContactConfig, Stream], Outcome]] = {"python": run_python}
