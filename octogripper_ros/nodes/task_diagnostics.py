"""task_node's /diagnostics status: the machine's phase and why, the detector, the driver."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

from ..task import Phase, TaskCore


def task_status(
    node_name: str, core: TaskCore, link_ok: bool, last_driver_error: str, profile: str
) -> DiagnosticStatus:
    """WARN while the machine is in its fault phase, else OK; call with the core's lock held."""
    status = core.machine.status()
    detector = core.detector
    last = core.machine.last_finished
    values = {
        "phase": status.phase.value,
        "reason": status.reason.value,
        "text": status.text,
        "attempt": str(status.attempt_id),
        "last_outcome": last.outcome.value if last else "",
        "contact_state": detector.state.value,
        "vacuum_baseline_kpa": ""
        if detector.baseline_kpa is None
        else f"{detector.baseline_kpa:.1f}",
        "link_ok": str(link_ok),
        "last_driver_error": last_driver_error,
        "profile": profile,
    }
    diag = DiagnosticStatus(name=f"{node_name}: task", hardware_id=profile)
    if status.phase is Phase.FAULT:
        diag.level, diag.message = DiagnosticStatus.WARN, f"fault: {status.text}"
    else:
        diag.level, diag.message = DiagnosticStatus.OK, f"{status.phase.value}: {status.text}"
    diag.values = [KeyValue(key=k, value=v) for k, v in values.items()]
    return diag
