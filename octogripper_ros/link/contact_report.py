"""The board's contact decisions on the wire: the CON frame (docs/PROTOCOL.md section 15).

A board that names the feature `CON` in its ID runs the contact detector itself and sends one
CON frame per decision, on a counter of its own; `ContactOrder` follows one connection's
counter as `checks.TelemetryOrder` follows TEL's. No I/O.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import wire as p

FEATURE = "CON"  # the ID feature of a board that sends CON frames
DECISIONS = ("READY", "SEALED", "LOST")  # task/contact.py's ContactEventKind, upper-case
RULES = (  # its ContactRule, upper-case
    "SETTLED", "LEARN_TIMEOUT", "DROP", "PULL_DOWN", "VACUUM_ON", "BACK_OPEN", "RISE",
)  # fmt: skip


def _count(text: str, what: str) -> int:
    if not text.isdigit() or len(text) > 10:
        raise p.ProtocolError(f"{what} {text!r} is not a non-negative integer")
    return int(text)


@dataclass(frozen=True)
class ContactReport:
    """One decision of the board's detector, stamped with the board's clock."""

    seq: int
    board_time_ms: int
    decision: str  # one of DECISIONS
    rule: str  # one of RULES
    onset_ms: int
    baseline_kpa: float | None  # None: no open level was learned (sealed at vacuum-on)
    level_kpa: float
    delta_kpa: float
    samples: int

    def to_frame(self) -> p.Frame:
        return p.Frame(
            self.seq,
            p.Kind.CONTACT,
            (
                str(self.board_time_ms), self.decision, self.rule, str(self.onset_ms),
                "" if self.baseline_kpa is None else p.format_kpa(self.baseline_kpa),
                p.format_kpa(self.level_kpa), p.format_kpa(self.delta_kpa), str(self.samples),
            ),
        )  # fmt: skip

    @classmethod
    def from_frame(cls, frame: p.Frame) -> ContactReport:
        if frame.kind != p.Kind.CONTACT or len(frame.fields) != 8:
            raise p.ProtocolError(
                "contact needs 8 fields: time, decision, rule, onset, baseline, level, delta, "
                "samples"
            )
        time_text, decision, rule, onset_text, base, level, delta, samples = frame.fields
        if decision not in DECISIONS:
            raise p.ProtocolError(f"contact decision {decision!r} is none of {DECISIONS}")
        if rule not in RULES:
            raise p.ProtocolError(f"contact rule {rule!r} is none of {RULES}")
        return cls(
            frame.seq,
            _count(time_text, "board time"),
            decision,
            rule,
            _count(onset_text, "onset time"),
            p.parse_optional_kpa(base, "baseline"),
            p.parse_number(level, "level"),
            p.parse_number(delta, "delta"),
            _count(samples, "samples"),
        )


class ContactOrder:
    """One connection's CON frames in the board's order: a fresh report (with how many were
    lost before it), or a repeat or an older one (None).

    Board time orders them, the counter only counts what was lost: a counter that jumps (a
    buggy or hostile frame) must not make every real decision after it look old, and a board
    clock that runs back is a replay (a reboot resets the connection, and this with it)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self._last: ContactReport | None = None

    def judge(self, report: ContactReport) -> int | None:
        last = self._last
        if last is None:
            self._last = report
            return 0
        gap = p.seq_distance(report.seq, last.seq)
        if report.board_time_ms < last.board_time_ms or gap == 0:
            return None
        if report.board_time_ms == last.board_time_ms and gap > p.SEQ_MODULO // 2:
            return None  # one millisecond, two decisions: the counter says which came first
        self._last = report
        # More lost than the board could have decided in the time between (one a millisecond)
        # is a counter that jumped, not decisions lost.
        plausible = gap - 1 <= report.board_time_ms - last.board_time_ms
        return gap - 1 if plausible else 0
