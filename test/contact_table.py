"""The contact detector's shared test table (test/data/contact_cases.yaml): its streams, what a
detector made of one, and the checks, for every port of the detector alike.

A case's stream is built here once, as ms-stamped samples and detector starts and stops (the
board's clock is whole milliseconds), and every port consumes the same stream: task/contact.py
(`python`) and the firmware's firmware/src/core/contact.c through the host build
(`firmware_core`). What a port decided is an `Outcome`; `check_expected` holds it to the table
and `check_agree` holds two ports to each other within the case's `agree` tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from synthetic_vacuum import Step, first_order_levels

TABLE = Path(__file__).resolve().parent / "data" / "contact_cases.yaml"

SAMPLE, START, STOP = 0, 1, 2  # the ops of a stream

# Step kinds: (what the detector is told, default level, default time constant)
STEP_KINDS: dict[str, tuple[int | None, float | None, float]] = {
    "vacuum_on": (START, -60.0, 0.3),
    "touch": (None, -80.0, 0.01),
    "slip": (None, -60.0, 0.01),
    "vent": (STOP, 0.0, 0.05),
    "level": (None, None, 0.01),
    "start": (START, None, 0.0),  # the detector only, the line unchanged
    "stop": (STOP, None, 0.0),
}
PART_KEYS = {
    "rate_hz", "end_s", "t0_s", "noise_kpa", "seed", "offset_kpa", "drift_kpa_s", "start_kpa",
    "steps", "samples", "inject", "holes_s",
}  # fmt: skip
CASE_KEYS = {"name", "why", "config", "stream", "each", "expect", "agree"}
EVENT_KEYS = {
    "kind", "rule", "after", "within_ms", "onset_ms", "baseline_kpa", "level_kpa", "delta_kpa",
    "samples",
}  # fmt: skip
FINAL_KEYS = {
    "state", "baseline_kpa", "noise_kpa", "sealed_level_kpa", "seal_threshold_kpa", "stats",
}  # fmt: skip


@dataclass(frozen=True)
class Stream:
    """Ops in order: `code` SAMPLE (t_ms, kpa), START (t_ms) or STOP; `marks` name -> t_ms."""

    code: np.ndarray
    t_ms: np.ndarray
    kpa: np.ndarray
    marks: dict[str, int]


@dataclass(frozen=True)
class Decision:
    """A detector's event, as every port reports it."""

    kind: str
    rule: str
    t_ms: int
    onset_ms: int
    baseline_kpa: float | None
    level_kpa: float
    delta_kpa: float
    samples: int


@dataclass(frozen=True)
class Outcome:
    events: list[Decision]
    state: str
    baseline_kpa: float | None
    noise_kpa: float | None
    sealed_level_kpa: float | None
    seal_threshold_kpa: float
    stats: dict[str, int]


@dataclass(frozen=True)
class Agree:
    """How close two ports must come: decision times in ms, levels in kPa."""

    ms: int = 0
    kpa: float = 0.01


@dataclass(frozen=True)
class Case:
    name: str
    why: str
    config: dict[str, Any]
    stream: Stream
    expect: dict[str, Any]
    agree: Agree = field(default_factory=Agree)


def _ms(t_s: float) -> int:
    return round(t_s * 1000.0)


def _unknown(what: str, data: Mapping[str, Any], allowed: set[str]) -> None:
    extra = set(data) - allowed
    if extra:
        raise ValueError(f"{what}: unknown keys {sorted(extra)}")


def _part(part: Mapping[str, Any], where: str) -> tuple[list[tuple[int, int, float]], dict]:
    """One part of a stream: ops (code, t_ms, kpa) and its marks."""
    _unknown(where, part, PART_KEYS)
    steps: list[tuple[str, str, int, float | None, float]] = []  # kind, name, t_ms, kpa, tau
    for step in part.get("steps", []):
        kinds = [k for k in step if k in STEP_KINDS]
        if len(kinds) != 1:
            raise ValueError(f"{where}: a step names one of {sorted(STEP_KINDS)}: {step}")
        kind = kinds[0]
        _unknown(f"{where} step", step, {kind, "to_kpa", "tau_s", "name"})
        _, level, tau = STEP_KINDS[kind]
        steps.append(
            (kind, step.get("name", kind), _ms(step[kind]), step.get("to_kpa", level),
             step.get("tau_s", tau))
        )  # fmt: skip
    marks = {name: t for _, name, t, _, _ in steps}
    if len(marks) != len(steps):
        raise ValueError(f"{where}: two steps share a name; give one a `name:`")
    if "samples" in part:  # explicit: [t_s, kpa], or [t_s, start|stop] for an op in place
        listed = [(_ms(t), v) for t, v in part["samples"]]
        if "steps" not in part:
            return [_listed_op(t, v, where) for t, v in listed], marks
        t_ms = np.array([t for t, _ in listed], dtype=np.int64)
        kpa = np.array([float(v) for _, v in listed])
    else:
        rate = float(part.get("rate_hz", 1000.0))
        if 1000.0 % rate:
            raise ValueError(f"{where}: rate_hz {rate} does not divide the board's 1 ms")
        t0, end = float(part.get("t0_s", 0.0)), float(part["end_s"])
        t_ms = _ms(t0) + np.arange(round((end - t0) * rate)) * round(1000.0 / rate)
        t = t_ms / 1000.0
        level_steps = [Step(ms / 1000.0, k, tau) for _, _, ms, k, tau in steps if k is not None]
        line = first_order_levels(t, level_steps, start_kpa=float(part.get("start_kpa", 0.0)))
        vacuum_on = [ms / 1000.0 for kind, _, ms, _, _ in steps if kind == "vacuum_on"]
        drift = float(part.get("drift_kpa_s", 0.0))
        if vacuum_on and drift:
            line += np.where(t >= vacuum_on[0], (t - vacuum_on[0]) * drift, 0.0)
        rng = np.random.default_rng(int(part.get("seed", 0)))
        noise = rng.normal(0.0, float(part.get("noise_kpa", 0.3)), size=t.size)
        kpa = line + float(part.get("offset_kpa", 0.0)) + noise
        keep = np.ones(t.size, dtype=bool)
        for a, b in part.get("holes_s", []):  # no samples in [a, b): a hole in the data
            keep &= (t_ms < _ms(a)) | (t_ms >= _ms(b))
        t_ms, kpa = t_ms[keep], kpa[keep]
    actions: list[tuple[int, int]] = []  # (t_ms, START or STOP), in time order
    for kind, _, ms, _, _ in steps:
        code = STEP_KINDS[kind][0]
        if code is not None:
            actions.append((ms, code))
    actions.sort(key=lambda a: a[0])
    inject = part.get("inject", [])
    for rule in inject:
        _unknown(f"{where} inject", rule, {"every", "before", "after_dt_ms"})
    ops: list[tuple[int, int, float]] = []
    detector_on = False
    for i, (ti, vi) in enumerate(zip(t_ms.tolist(), kpa.tolist(), strict=True)):
        while actions and actions[0][0] <= ti:
            ms, action = actions.pop(0)
            ops.append((action, ms, 0.0))
            detector_on = action == START
        hit = [r for r in inject if detector_on and i % int(r["every"]) == 0]
        ops += [(SAMPLE, ti, float(v)) for r in hit for v in r.get("before", [])]
        ops.append((SAMPLE, ti, vi))
        ops += [(SAMPLE, ti + int(d), vi) for r in hit for d in r.get("after_dt_ms", [])]
    ops += [(action, ms, 0.0) for ms, action in actions]
    return ops, marks


def _listed_op(t_ms: int, value: Any, where: str) -> tuple[int, int, float]:
    if value in ("start", "stop"):
        return (START if value == "start" else STOP, t_ms, 0.0)
    if isinstance(value, str):
        raise ValueError(f"{where}: {value!r} is neither a level nor start/stop")
    return (SAMPLE, t_ms, float(value))


def build_stream(parts: Sequence[Mapping[str, Any]], where: str) -> Stream:
    ops: list[tuple[int, int, float]] = []
    marks: dict[str, int] = {}
    for i, part in enumerate(parts):
        part_ops, part_marks = _part(part, f"{where} part {i}")
        if set(part_marks) & set(marks):
            raise ValueError(f"{where}: marks {sorted(set(part_marks) & set(marks))} repeat")
        ops += part_ops
        marks |= part_marks
    code, t_ms, kpa = zip(*ops, strict=True) if ops else ((), (), ())
    return Stream(
        np.array(code, dtype=np.uint8), np.array(t_ms, dtype=np.int64), np.array(kpa), marks
    )


def load_cases(path: Path = TABLE) -> list[Case]:
    """Every case of the table, a case with `each` once per entry (its stream keys overridden)."""
    data = yaml.safe_load(path.read_text())
    cases: list[Case] = []
    for raw in data["cases"]:
        _unknown(f"case {raw.get('name')}", raw, CASE_KEYS)
        parts = raw["stream"] if isinstance(raw["stream"], list) else [raw["stream"]]
        variants = raw.get("each", [{}])
        for over in variants:
            name = raw["name"] + (
                "[" + ",".join(f"{k}={v}" for k, v in over.items()) + "]" if over else ""
            )
            stream = build_stream([{**p, **over} for p in parts], name)
            expect = raw.get("expect", {})
            _unknown(f"case {name} expect", expect, FINAL_KEYS | {"events"})
            for ev in expect.get("events", []):
                _unknown(f"case {name} event", ev, EVENT_KEYS)
            cases.append(
                Case(name, raw.get("why", ""), raw.get("config", {}), stream, expect,
                     Agree(**raw.get("agree", {})))
            )  # fmt: skip
    names = [c.name for c in cases]
    if len(set(names)) != len(names):
        raise ValueError(f"{path}: case names repeat")
    return cases


# ---- checks -------------------------------------------------------------------------------------
def _within(value: float | None, bounds: Any, what: str) -> None:
    if bounds is None:
        assert value is None, f"{what}: {value}, expected none"
        return
    assert value is not None, f"{what}: none, expected {bounds}"
    if isinstance(bounds, list):
        lo, hi = bounds
        assert lo <= value <= hi, f"{what}: {value} outside [{lo}, {hi}]"
    else:
        assert value == bounds, f"{what}: {value}, expected {bounds}"


def check_expected(case: Case, out: Outcome) -> None:
    """The outcome holds to every expectation the case states (and to nothing it does not)."""
    expect = case.expect
    want = expect.get("events", [])
    got = [f"{e.kind}/{e.rule}@{e.t_ms}" for e in out.events]
    assert [w["kind"] for w in want] == [e.kind for e in out.events], got
    first = min(case.stream.marks.values(), default=0)
    for i, (w, e) in enumerate(zip(want, out.events, strict=True)):
        what = f"event {i} ({e.kind})"
        mark = case.stream.marks[w["after"]] if "after" in w else first
        if "rule" in w:
            assert e.rule == w["rule"], f"{what}: rule {e.rule}, expected {w['rule']}"
        for key, value in (("within_ms", e.t_ms - mark), ("onset_ms", e.onset_ms - mark)):
            if key in w:
                _within(value, w[key], f"{what} {key} after {w.get('after', 'the first mark')}")
        for key in ("baseline_kpa", "level_kpa", "delta_kpa", "samples"):
            if key in w:
                _within(getattr(e, key), w[key], f"{what} {key}")
    if "state" in expect:
        assert out.state == expect["state"], f"state {out.state}, expected {expect['state']}"
    for key in ("baseline_kpa", "noise_kpa", "sealed_level_kpa", "seal_threshold_kpa"):
        if key in expect:
            _within(getattr(out, key), expect[key], key)
    for key, n in expect.get("stats", {}).items():
        assert out.stats[key] == n, f"stats {key}: {out.stats[key]}, expected {n}"


def _close(a: float | None, b: float | None, tol: float, what: str) -> None:
    assert (a is None) == (b is None), f"{what}: {a} against {b}"
    if a is not None and b is not None:
        assert math.isclose(a, b, abs_tol=tol), f"{what}: {a} against {b} (tolerance {tol})"


def check_agree(case: Case, a: Outcome, b: Outcome) -> None:
    """Two ports made the same decisions, by the same rules, within the case's tolerance."""
    tol = case.agree
    assert [(e.kind, e.rule) for e in a.events] == [(e.kind, e.rule) for e in b.events]
    for i, (x, y) in enumerate(zip(a.events, b.events, strict=True)):
        what = f"event {i} ({x.kind})"
        assert abs(x.t_ms - y.t_ms) <= tol.ms, f"{what}: at {x.t_ms} against {y.t_ms} ms"
        assert abs(x.onset_ms - y.onset_ms) <= tol.ms, f"{what}: onset {x.onset_ms}, {y.onset_ms}"
        if tol.ms == 0:
            assert x.samples == y.samples, f"{what}: {x.samples} against {y.samples} samples"
        for key in ("baseline_kpa", "level_kpa", "delta_kpa"):
            _close(getattr(x, key), getattr(y, key), tol.kpa, f"{what} {key}")
    assert a.state == b.state
    for key in ("baseline_kpa", "noise_kpa", "sealed_level_kpa", "seal_threshold_kpa"):
        _close(getattr(a, key), getattr(b, key), tol.kpa, key)
    assert a.stats == b.stats
