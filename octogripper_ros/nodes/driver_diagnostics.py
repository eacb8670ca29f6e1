"""driver_node's /diagnostics: each status says what is true now, and why when it is not OK."""

from __future__ import annotations

import threading
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

from ..hardware import GripperHardware
from ..hardware_types import Line, LinkView
from ..link import LinkState
from ..link import wire as p
from ..reporting import CauseLog

OK, WARN, ERROR, STALE = (
    DiagnosticStatus.OK,
    DiagnosticStatus.WARN,
    DiagnosticStatus.ERROR,
    DiagnosticStatus.STALE,
)
SLOW_SHARE = 0.5  # a stream below half its rate is reported
MIN_WINDOW_S = 0.5  # shorter counting windows say nothing about a rate


@dataclass(frozen=True)
class Period:
    """What happened since the last report."""

    seconds: float
    samples: dict[Line, int]
    refused: int  # setpoints refused in this period


class SampleWindow:
    """Counts samples (from the I/O threads) and refused setpoints between two reports."""

    def __init__(self, now: float) -> None:
        self._lock = threading.Lock()
        self.period: Period | None = None  # the last complete window
        self.restart(now, 0)

    def count(self, line: Line) -> None:
        with self._lock:
            self._samples[line] += 1

    def restart(self, now: float, refused: int) -> None:
        """Count afresh (at configure, when a link connects): the gap says nothing."""
        with self._lock:
            self._samples = dict.fromkeys(Line, 0)
            self._start, self._refused_at_start = now, refused
            self.period = None

    def close(self, now: float, refused: int) -> None:
        """End the window if it is long enough to judge a rate; a new one starts."""
        with self._lock:
            seconds = now - self._start
            if seconds < MIN_WINDOW_S:
                return
            self.period = Period(
                seconds, dict(self._samples), max(0, refused - self._refused_at_start)
            )
            self._samples = dict.fromkeys(Line, 0)
            self._start, self._refused_at_start = now, refused


def status(
    node: str, part: str, level: bytes, hardware_id: str, message: str, values: dict[str, str]
) -> DiagnosticStatus:
    return DiagnosticStatus(
        level=level,
        name=f"{node}: {part}",
        hardware_id=hardware_id,
        message=message,
        values=[KeyValue(key=k, value=str(v)) for k, v in values.items()],
    )


def unconfigured_status(
    node: str, port: str, cause: str, failed: int, retry_s: float | None
) -> DiagnosticStatus:
    """The link while there is none: why configure failed (ERROR), or simply not configured."""
    values = {"failed_attempts": str(failed)}
    if not cause:
        return status(node, "link", WARN, port, "unconfigured: configure to open the port", values)
    retry = f"; retrying configure every {retry_s:g} s" if retry_s else ""
    return status(node, "link", ERROR, port, f"{cause}{retry}", values)


def link_values(link: LinkView) -> dict[str, str]:
    """A link's key/values, as its diagnostics status carries them."""
    st, dec = link.stats, link.decoder
    return {
        "port": link.port,
        "lines": "+".join(line.value for line in link.lines),
        "state": link.state.value,
        "message": link.message,
        "frames_ok": str(dec.frames_ok),
        "frames_rejected": str(dec.rejected),
        "rejected_checksum": str(dec.rejected_checksum),
        "rejected_malformed": str(dec.rejected_malformed),
        "stale_frames": str(st.stale_frames),
        "telemetry_frames": str(st.telemetry_frames),
        "telemetry_dropped": str(st.telemetry_dropped),
        "timeouts": str(st.timeouts),
        "retries": str(st.retries),
        "superseded": str(st.superseded),
        "board_restarts": str(st.restarts),
        "reconnects": str(max(0, st.connects - 1)),
        "faults": p.flag_names(link.faults),
        "last_error": st.last_error,
        "callback_errors": str(st.callback_errors),
        "last_callback_error": st.last_callback_error,
        "board": link.identity.model if link.identity else "",
    }


def link_status(node: str, link: LinkView, causes: CauseLog, retry_s: float) -> DiagnosticStatus:
    """One link: OK while connected, else ERROR headed by the cause of the last failure."""
    key = f"link {link.port}"
    cause, failed = causes.active(key), causes.count(key)
    values = {**link_values(link), "failed_attempts": str(failed)}
    if link.state is LinkState.CONNECTED:
        return status(node, "link", OK, link.port, link.message, values)
    if cause:
        message = f"{cause} (retrying every {retry_s:g} s, {failed} failed)"
    else:
        message = f"{link.state.value}: {link.message}"
    return status(node, "link", ERROR, link.port, message, values)


def pressures_status(
    node: str, port: str, hw: GripperHardware, period: Period | None, expected_hz: float
) -> DiagnosticStatus:
    """Board faults, the telemetry streams' present rates, refusals in the last period
    (`period` None: too soon after (re)connecting to judge a rate)."""
    faults = hw.latched_faults  # per board, as each board's telemetry last said
    if period is None:
        period = Period(1.0, {}, 0)
    rates = {line: n / period.seconds for line, n in period.samples.items()}
    problems: list[tuple[bytes, str]] = []
    if faults:
        problems.append((ERROR, f"board faults: {p.flag_names(faults)}"))
    for line, rate in rates.items():
        if period.samples[line] == 0:
            problems.append((STALE, f"no {line.value} readings for {period.seconds:.1f} s"))
        elif rate < SLOW_SHARE * expected_hz:
            problems.append(
                (WARN, f"{line.value} readings at {rate:.0f} Hz, expected {expected_hz:g}")
            )
    if period.refused:
        problems.append(
            (
                WARN,
                f"{period.refused} setpoint(s) refused in the last {period.seconds:.1f} s: "
                f"{hw.last_refusal}",
            )
        )
    level = max((lvl for lvl, _ in problems), default=OK)
    message = "; ".join(text for _, text in problems) or "ok"
    values = {
        "board_faults": p.flag_names(faults),
        "inflation_target_kpa": f"{hw.inflation_target_kpa:.1f}",
        "vacuum_on": str(hw.vacuum_on),
        "refused_setpoints": str(hw.refused_setpoints),
        "last_refusal": hw.last_refusal,
        "dwell_trips": str(hw.dwell_trips),
        "inflation_rate_hz": f"{rates.get(Line.INFLATION, float('nan')):.1f}",
        "vacuum_rate_hz": f"{rates.get(Line.VACUUM, float('nan')):.1f}",
        "expected_rate_hz": f"{expected_hz:g}",
        "max_inflation_kpa": f"{hw.envelope.max_inflation_kpa:.1f}",
    }
    return status(node, "pressures", level, port, message, values)
