"""Vocabulary of the task machine: phases, reason codes, its status snapshot, input events and
output actions.

Inputs are what the node observes (contact events come from `contact.ContactEvent`); actions are
what the node must do, in list order. All are small frozen dataclasses; enums are StrEnums so the
node can publish `.value`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum


class Phase(StrEnum):
    IDLE = "idle"
    ATTACH = "attach"  # vacuum on, waiting for the seal (and its settle time)
    LIFT = "lift"  # arm motion
    WRAP = "wrap"  # inflating to the wrap pressure
    TRANSPORT = "transport"  # arm motion
    DELIVER = "deliver"  # arm motion to the drop pose (0 s in the sheet task)
    RELEASE = "release"  # vacuum off, inflation vented, waiting for ambient
    HOLD = "hold"  # grip done: holding until release/abort
    FAULT = "fault"  # a failure made the gripper safe; stays until the next request


ACTIVE_PHASES = frozenset(Phase) - {Phase.IDLE, Phase.FAULT}


class Flow(StrEnum):
    TASK = "task"  # start_task: attach, lift, wrap, transport, deliver, release
    GRIP = "grip"  # grip: attach, (wrap), hold; release ends it


class TaskRequest(StrEnum):
    """What a user asks of the task machine; each is a service of the task node (its value)."""

    GRIP = "grip"
    RELEASE = "release"
    START_TASK = "start_task"
    ABORT = "abort"


class Reason(StrEnum):
    """Machine-readable codes carried by phase changes, decisions and results."""

    # progress
    STARTED = "started"  # the machine was just created (idle)
    GRIP_REQUESTED = "grip_requested"
    TASK_STARTED = "task_started"
    SEALED = "sealed"
    ARM_DONE = "arm_done"  # arm service answered success
    TIME_ELAPSED = "time_elapsed"  # timed arm phase over
    WRAP_REACHED = "wrap_reached"
    RELEASE_REQUESTED = "release_requested"
    VENTED = "vented"  # release finished (readings near ambient, or release_s elapsed)
    # failures (phase -> fault)
    ATTACH_TIMEOUT = "attach_timeout"
    OBJECT_LOST = "object_lost"
    DRIVER_FAULT = "driver_fault"
    LINK_LOST = "link_lost"
    ARM_FAILED = "arm_failed"
    ARM_TIMEOUT = "arm_timeout"
    WRAP_TIMEOUT = "wrap_timeout"
    # abort (any phase -> idle)
    ABORTED = "aborted"
    # refusals (nothing changes)
    BUSY = "busy"
    NOTHING_TO_RELEASE = "nothing_to_release"
    LINK_DOWN = "link_down"
    NOT_READY = "not_ready"  # the node has no readings or driver services yet


FAILURES = frozenset(
    {
        Reason.ATTACH_TIMEOUT,
        Reason.OBJECT_LOST,
        Reason.DRIVER_FAULT,
        Reason.LINK_LOST,
        Reason.ARM_FAILED,
        Reason.ARM_TIMEOUT,
        Reason.WRAP_TIMEOUT,
    }
)


class Outcome(StrEnum):
    HELD = "held"  # grip attempt: object attached (and wrapped), now in hold
    DELIVERED = "delivered"  # task attempt: released at the end, back in idle
    FAILED = "failed"  # see reason; the machine is in fault
    ABORTED = "aborted"  # abort request; the machine is in idle


@dataclass(frozen=True)
class TaskStatus:
    """The task machine's snapshot, for diagnostics and for answering service calls."""

    phase: Phase
    flow: Flow | None
    attempt_id: int  # last attempt started (0: none yet)
    reason: Reason  # why the machine is in this phase
    text: str
    since: float  # time the phase was entered
    vacuum_on: bool  # as last commanded
    inflation_setpoint_kpa: float  # as last commanded
    link_ok: bool
    attempt_open: bool  # the last attempt has not finished yet (no `Finished` for it so far)


# ---- inputs ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Pressures:
    """Latest line readings in kPa gauge (None: this sample does not carry that line)."""

    inflation_kpa: float | None = None
    vacuum_kpa: float | None = None


@dataclass(frozen=True)
class ArmResult:
    """Answer of an arm service call; `call_id` is the one from the `CallArm` action."""

    call_id: int
    success: bool
    message: str = ""


@dataclass(frozen=True)
class DriverFault:
    text: str = "driver fault"


@dataclass(frozen=True)
class LinkLost:
    text: str = "link to the board lost"


@dataclass(frozen=True)
class LinkRestored:
    pass


# ---- actions -----------------------------------------------------------------------------
@dataclass(frozen=True)
class SetVacuum:
    on: bool


@dataclass(frozen=True)
class SetInflation:
    kpa: float  # setpoint, gauge


@dataclass(frozen=True)
class Vent:
    """Open the inflation line to ambient (the driver's vent). Always follows SetInflation(0)."""


@dataclass(frozen=True)
class CallArm:
    """Call the arm service `service` (std_srvs/Trigger) and feed back `ArmResult(call_id, ...)`.

    The machine times the call out itself after `timeout_s`; a late answer is ignored.
    """

    motion: str  # "lift" / "transport" / "deliver"
    service: str
    call_id: int
    timeout_s: float


@dataclass(frozen=True)
class PhaseChanged:
    """Publish `phase.value` (latched); `reason`/`text` say why (log, diagnostics)."""

    phase: Phase
    previous: Phase
    reason: Reason
    text: str


@dataclass(frozen=True)
class Finished:
    """An attempt (grip or task) reached its end: answer the pending request for `attempt_id`."""

    attempt_id: int
    flow: Flow
    outcome: Outcome
    reason: Reason
    text: str

    @property
    def success(self) -> bool:
        return self.outcome in (Outcome.HELD, Outcome.DELIVERED)


@dataclass(frozen=True)
class Log:
    level: str  # "info" / "warn"
    text: str


Action = SetVacuum | SetInflation | Vent | CallArm | PhaseChanged | Finished | Log


@dataclass(frozen=True)
class Decision:
    """Answer to a request. Refused: `actions` is empty and the machine did not change."""

    accepted: bool
    reason: Reason
    text: str
    attempt_id: int | None = None  # grip / start_task: match it with `Finished.attempt_id`
    actions: list[Action] = field(default_factory=list)
