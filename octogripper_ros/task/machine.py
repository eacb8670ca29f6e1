"""The grip-task state machine: pure transition logic, clock injected, no ROS.

    decision = m.request(TaskRequest.START_TASK, now)  # accept/refuse, with actions
    actions = m.handle(event, now)                     # contact / pressure / arm / fault events
    actions = m.tick(now)                              # timeouts and timed phases

The node executes the returned actions in order. Flows (see `_NEXT`):

    task: idle -> attach -> lift -> wrap -> transport -> deliver -> release -> idle
    grip: idle -> attach -> wrap (if grip_wraps) -> hold --release--> release -> idle

Failures go to `fault`, not to `idle`: the phase topic is latched, so a user who looks later
still sees that the last attempt failed, and `status()` keeps the reason. Entering `fault` always
sets inflation 0 and vents; the vacuum is switched off unless the failure is listed in
`TaskConfig.hold_vacuum_on` (arm stopped mid-motion: keep the object rather than drop it).
`fault` is a resting phase like `idle`: a new grip/start_task leaves it, release lets go of a
held object (through `release`), abort acknowledges it (to `idle`). A `release` that ends no
attempt (after hold or a fault) is letting go, not work: a new grip/start_task cuts it short
with a fresh attach. Abort is accepted in every phase, makes everything safe and lands in
`idle` at once.

A driver fault or link loss comes as one event when it starts or changes (the node logs the
cause itself); in a resting phase the machine speaks only when it acts on one (a vacuum kept
on is switched off).
"""

from __future__ import annotations

import math

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactEvent, ContactEventKind
from octogripper_ros.task.events import (
    ACTIVE_PHASES,
    Action,
    ArmResult,
    CallArm,
    Decision,
    DriverFault,
    Finished,
    Flow,
    LinkLost,
    LinkRestored,
    Log,
    Outcome,
    Phase,
    PhaseChanged,
    Pressures,
    Reason,
    SetInflation,
    SetVacuum,
    TaskRequest,
    TaskStatus,
    Vent,
)

__all__ = ["TaskInput", "TaskMachine", "TaskStatus"]

# What `handle` takes: the detector's decisions, readings, arm answers and driver news.
TaskInput = ContactEvent | Pressures | ArmResult | DriverFault | LinkLost | LinkRestored

# Where a flow goes when a phase's work is done. HOLD leaves only on a request.
_NEXT: dict[Flow, dict[Phase, Phase]] = {
    Flow.TASK: {
        Phase.ATTACH: Phase.LIFT,
        Phase.LIFT: Phase.WRAP,
        Phase.WRAP: Phase.TRANSPORT,
        Phase.TRANSPORT: Phase.DELIVER,
        Phase.DELIVER: Phase.RELEASE,
        Phase.RELEASE: Phase.IDLE,
    },
    Flow.GRIP: {
        Phase.ATTACH: Phase.WRAP,  # HOLD directly when grip_wraps is off
        Phase.WRAP: Phase.HOLD,
        Phase.RELEASE: Phase.IDLE,
    },
}
# Phases in which each failure ends the attempt (elsewhere it is logged only).
_FAILS_IN: dict[Reason, frozenset[Phase]] = {
    # In attach a lost seal just means "wait for the next one"; in release it is expected.
    Reason.OBJECT_LOST: frozenset(
        {Phase.LIFT, Phase.WRAP, Phase.TRANSPORT, Phase.DELIVER, Phase.HOLD}
    ),
    Reason.DRIVER_FAULT: ACTIVE_PHASES,
    Reason.LINK_LOST: ACTIVE_PHASES,
}
# Phases in which each request is accepted; everywhere else it is refused and changes nothing.
_ACCEPTS: dict[TaskRequest, frozenset[Phase]] = {
    TaskRequest.GRIP: frozenset({Phase.IDLE, Phase.FAULT}),
    TaskRequest.START_TASK: frozenset({Phase.IDLE, Phase.FAULT}),
    TaskRequest.RELEASE: frozenset({Phase.HOLD, Phase.FAULT}),
    TaskRequest.ABORT: frozenset(Phase),
}
_ARM_MOTION = {Phase.LIFT: "lift", Phase.TRANSPORT: "transport", Phase.DELIVER: "deliver"}
_EPS = 1e-9  # s


class TaskMachine:
    def __init__(self, config: TaskConfig | None = None, now: float = 0.0) -> None:
        self.config = config or TaskConfig()
        self._next = {flow: dict(table) for flow, table in _NEXT.items()}
        if not self.config.grip_wraps:
            self._next[Flow.GRIP][Phase.ATTACH] = Phase.HOLD
        self._now = now if math.isfinite(now) else 0.0
        self._phase = Phase.IDLE
        self._flow: Flow | None = None
        self._reason = Reason.STARTED
        self._text = "ready"
        self._entered = self._now
        self._attempt = 0
        self._attempt_open = False  # Finished not emitted yet for the current attempt
        self._last_finished: Finished | None = None
        self._vacuum_on = False
        self._inflation_sp = 0.0
        self._link_ok = True
        self._link_text = ""  # the last LinkLost's words: why an attempt is refused
        self._call_id = 0
        self._arm_call: int | None = None  # call the current arm phase waits for
        self._sealed_at: float | None = None
        self._ready_seen = False
        self._wrap_reached_at: float | None = None
        self._wrap_kpa = self.config.wrap_kpa  # this attempt's wrap target (see request)
        self._inflation: tuple[float, float] | None = None  # (time, kPa) latest reading
        self._vacuum: tuple[float, float] | None = None

    # -- queries --------------------------------------------------------------------------
    @property
    def phase(self) -> Phase:
        return self._phase

    @property
    def last_finished(self) -> Finished | None:
        """The most recent attempt result (also emitted as a `Finished` action)."""
        return self._last_finished

    def status(self) -> TaskStatus:
        return TaskStatus(
            self._phase, self._flow, self._attempt, self._reason, self._text, self._entered,
            self._vacuum_on, self._inflation_sp, self._link_ok, self._attempt_open,
        )  # fmt: skip

    def can(self, request: TaskRequest) -> bool:
        """Would `request` be accepted now?"""
        needs_link = request in (TaskRequest.GRIP, TaskRequest.START_TASK)
        return self._accepts(request) and (self._link_ok or not needs_link)

    def _accepts(self, request: TaskRequest) -> bool:
        if self._phase in _ACCEPTS[request]:
            return True
        # Letting go after hold or a fault is no attempt's work: a new attempt cuts it short.
        new_attempt = request in (TaskRequest.GRIP, TaskRequest.START_TASK)
        return new_attempt and self._phase is Phase.RELEASE and not self._attempt_open

    # -- inputs ---------------------------------------------------------------------------
    def request(self, request: TaskRequest, now: float, wrap_kpa: float | None = None) -> Decision:
        """Accept or refuse a user request. Refused: no actions, nothing changed.

        Requests act on the current phase; call `tick` regularly so timeouts are current.
        `wrap_kpa` lowers the wrap pressure of the attempt a grip/start_task starts (an effort
        cap); None wraps at the profile's `wrap_kpa`, which it may never exceed.
        """
        now = self._clock(now)
        if wrap_kpa is not None and not 0.0 < wrap_kpa <= self.config.wrap_kpa:
            raise ValueError(
                f"wrap_kpa must be in (0, {self.config.wrap_kpa}] kPa (got {wrap_kpa!r})"
            )
        if request is TaskRequest.ABORT:
            return self._abort(now)
        if not self._accepts(request):
            code = Reason.NOTHING_TO_RELEASE if request is TaskRequest.RELEASE else Reason.BUSY
            what = "busy"
            if request is TaskRequest.RELEASE:
                releasing = self._phase is Phase.RELEASE
                what = "already releasing" if releasing else "nothing is held"
            return Decision(False, code, f"{request.value} refused in phase {self._phase}: {what}")
        if request is TaskRequest.RELEASE:
            actions = self._enter(Phase.RELEASE, Reason.RELEASE_REQUESTED, "release requested", now)
            return Decision(
                True, Reason.RELEASE_REQUESTED, "releasing", None, actions + self._poll(now)
            )
        if not self._link_ok:
            return Decision(False, Reason.LINK_DOWN, f"{request.value} refused: {self._link_text}")
        flow = Flow.GRIP if request is TaskRequest.GRIP else Flow.TASK
        code = Reason.GRIP_REQUESTED if flow is Flow.GRIP else Reason.TASK_STARTED
        self._wrap_kpa = self.config.wrap_kpa if wrap_kpa is None else wrap_kpa
        self._attempt += 1
        self._attempt_open = True
        self._flow = flow
        actions = self._enter(Phase.ATTACH, code, f"{flow.value} attempt {self._attempt}", now)
        return Decision(True, code, f"{flow.value} attempt {self._attempt} started", self._attempt,
                        actions + self._poll(now))  # fmt: skip

    def tick(self, now: float) -> list[Action]:
        """Advance timed phases and fire timeouts due at `now`."""
        return self._poll(self._clock(now))

    def handle(self, event: TaskInput, now: float) -> list[Action]:
        """Process one observed event (timeouts due at `now` are processed first)."""
        now = self._clock(now)
        actions = self._poll(now)
        actions += self._dispatch(event, now)
        return actions + self._poll(now)

    # -- event dispatch -------------------------------------------------------------------
    def _dispatch(self, event: TaskInput, now: float) -> list[Action]:
        phase = self._phase
        if isinstance(event, Pressures):
            self._pressures(event, now)
            return []
        if isinstance(event, ContactEvent):
            return self._contact(event, now)
        if isinstance(event, ArmResult):
            if phase not in _ARM_MOTION or event.call_id != self._arm_call:
                return [Log("info", f"ignored arm result for call {event.call_id} in {phase}")]
            motion = _ARM_MOTION[phase]
            if event.success:
                return self._advance(Reason.ARM_DONE, f"{motion} done: {event.message}", now)
            return self._fail(Reason.ARM_FAILED, f"{motion} failed: {event.message}", now)
        if isinstance(event, DriverFault):
            return self._external_fault(Reason.DRIVER_FAULT, event.text, now)
        if isinstance(event, LinkLost):
            self._link_ok, self._link_text = False, event.text
            return self._external_fault(Reason.LINK_LOST, event.text, now)
        if isinstance(event, LinkRestored):
            self._link_ok = True
            return []
        raise TypeError(f"TaskMachine cannot handle {type(event).__name__}")

    def _pressures(self, p: Pressures, now: float) -> None:
        if p.inflation_kpa is not None and math.isfinite(p.inflation_kpa):
            self._inflation = (now, p.inflation_kpa)
            reached = p.inflation_kpa >= self.config.wrap_reached_fraction * self._wrap_kpa
            if self._phase is Phase.WRAP and reached and self._wrap_reached_at is None:
                self._wrap_reached_at = now
        if p.vacuum_kpa is not None and math.isfinite(p.vacuum_kpa):
            self._vacuum = (now, p.vacuum_kpa)

    def _contact(self, ev: ContactEvent, now: float) -> list[Action]:
        phase = self._phase
        if ev.kind is ContactEventKind.READY:
            if phase is Phase.ATTACH:
                self._ready_seen = True
                return [Log("info", ev.evidence)]
            return []
        if ev.kind is ContactEventKind.SEALED:
            if phase is Phase.ATTACH and self._sealed_at is None:
                self._sealed_at = now
                return [Log("info", f"sealed: {ev.evidence}")]
            return []
        # lost
        if phase in _FAILS_IN[Reason.OBJECT_LOST]:
            return self._fail(Reason.OBJECT_LOST, f"object lost in {phase}: {ev.evidence}", now)
        if phase is Phase.ATTACH and self._sealed_at is not None:
            self._sealed_at = None  # let go while settling: wait for the next seal
            return [Log("warn", f"seal lost while settling, waiting again: {ev.evidence}")]
        return []

    def _external_fault(self, reason: Reason, text: str, now: float) -> list[Action]:
        if self._phase in _FAILS_IN[reason]:
            return self._fail(reason, text, now)
        if not self._vacuum_on:
            return []  # nothing to do; the node has logged the cause
        # A vacuum kept on through a fault is pointless once the driver/link cannot be
        # trusted (the board's watchdog vents anyway): switch it off too.
        text = f"{reason.value} in {self._phase}: {text}; vacuum switched off"
        return [Log("warn", text), *self._make_safe(vacuum_off=True)]

    # -- phase logic ----------------------------------------------------------------------
    def _poll(self, now: float) -> list[Action]:
        """Apply every transition that is due; timed phases of 0 s pass straight through."""
        actions: list[Action] = []
        for _ in range(len(Phase) + 1):
            step = self._due(now)
            if not step:
                break
            actions += step
        return actions

    def _due(self, now: float) -> list[Action]:
        cfg, phase = self.config, self._phase
        # A hair of slack so that 4.1 - 2.6 counts as 1.5 s: durations hit exactly on a tick.
        elapsed = now - self._entered + _EPS
        if phase is Phase.ATTACH:
            if self._sealed_at is not None:
                if now - self._sealed_at + _EPS >= cfg.seal_settle_s:
                    return self._advance(Reason.SEALED, "suckers sealed", now)
            elif elapsed >= cfg.attach_timeout_s:
                why = (
                    "open-sucker level learned, no seal"
                    if self._ready_seen
                    else "the vacuum line never settled (vacuum not developing?)"
                )
                return self._fail(
                    Reason.ATTACH_TIMEOUT, f"no contact within {cfg.attach_timeout_s} s: {why}", now
                )
        elif phase in _ARM_MOTION:
            motion = _ARM_MOTION[phase]
            wait_s, service = cfg.arm(motion)
            if service and elapsed >= cfg.arm_timeout_s:
                return self._fail(
                    Reason.ARM_TIMEOUT,
                    f"{motion}: {service} did not answer within {cfg.arm_timeout_s} s",
                    now,
                )
            if not service and elapsed >= wait_s:
                return self._advance(Reason.TIME_ELAPSED, f"{motion}: {wait_s} s elapsed", now)
        elif phase is Phase.WRAP:
            reached = not cfg.wrap_require_pressure or self._wrap_reached_at is not None
            if reached and elapsed >= cfg.wrap_s:
                return self._advance(Reason.WRAP_REACHED, f"wrapped at {self._wrap_kpa} kPa", now)
            if elapsed >= cfg.wrap_timeout_s:
                last = f"{self._inflation[1]:.1f} kPa" if self._inflation else "no reading"
                return self._fail(
                    Reason.WRAP_TIMEOUT,
                    f"inflation did not reach {cfg.wrap_reached_fraction:.0%} of "
                    f"{self._wrap_kpa} kPa within {cfg.wrap_timeout_s} s (last: {last})",
                    now,
                )
        elif phase is Phase.RELEASE:
            if self._ambient():
                return self._advance(Reason.VENTED, "both lines near ambient", now)
            if elapsed >= cfg.release_s:
                return self._advance(
                    Reason.VENTED,
                    f"release time {cfg.release_s} s over (ambient not confirmed)",
                    now,
                )
        return []

    def _ambient(self) -> bool:
        tol = self.config.ambient_tol_kpa
        # Only readings taken after the vent was commanded count.
        fresh = [r for r in (self._inflation, self._vacuum) if r and r[0] > self._entered]
        return len(fresh) == 2 and all(abs(r[1]) <= tol for r in fresh)

    def _advance(self, reason: Reason, text: str, now: float) -> list[Action]:
        assert self._flow is not None, "a working phase always belongs to a flow"
        return self._enter(self._next[self._flow][self._phase], reason, text, now)

    def _enter(self, phase: Phase, reason: Reason, text: str, now: float) -> list[Action]:
        """Switch phase and return its entry actions, commands first, then the phase change."""
        cfg = self.config
        actions: list[Action] = []
        self._arm_call = None
        if phase is Phase.ATTACH:
            self._sealed_at = None
            self._ready_seen = False
            if self._inflation_sp != 0.0:
                actions += [SetInflation(0.0), Vent()]
                self._inflation_sp = 0.0
            actions.append(SetVacuum(True))
            self._vacuum_on = True
        elif phase in _ARM_MOTION:
            motion = _ARM_MOTION[phase]
            _, service = cfg.arm(motion)
            if service:
                self._call_id += 1
                self._arm_call = self._call_id
                actions.append(CallArm(motion, service, self._call_id, cfg.arm_timeout_s))
        elif phase is Phase.WRAP:
            self._wrap_reached_at = None
            actions.append(SetInflation(self._wrap_kpa))
            self._inflation_sp = self._wrap_kpa
        elif phase is Phase.RELEASE:
            actions += self._make_safe(vacuum_off=True)
        previous = self._phase
        self._phase, self._reason, self._text, self._entered = phase, reason, text, now
        actions.append(PhaseChanged(phase, previous, reason, text))
        if phase is Phase.HOLD:
            actions += self._finish(Outcome.HELD, reason, "object held")
        elif phase is Phase.IDLE:
            if self._flow is Flow.TASK:
                actions += self._finish(Outcome.DELIVERED, reason, "object delivered")
            self._flow = None
        return actions

    def _make_safe(self, vacuum_off: bool) -> list[Action]:
        actions: list[Action] = [SetInflation(0.0), Vent()]
        self._inflation_sp = 0.0
        if vacuum_off:
            actions.append(SetVacuum(False))
            self._vacuum_on = False
        return actions

    def _fail(self, reason: Reason, text: str, now: float) -> list[Action]:
        keep = self._vacuum_on and reason.value in self.config.hold_vacuum_on
        if keep:
            text += "; vacuum kept on to hold the object (release or abort to let go)"
        actions = self._make_safe(vacuum_off=not keep)
        previous = self._phase
        self._phase, self._reason, self._text, self._entered = Phase.FAULT, reason, text, now
        self._arm_call = None
        actions.append(PhaseChanged(Phase.FAULT, previous, reason, text))
        return actions + self._finish(Outcome.FAILED, reason, text)

    def _abort(self, now: float) -> Decision:
        actions = self._make_safe(vacuum_off=True)
        previous = self._phase
        text = f"aborted in {previous}"
        if previous is not Phase.IDLE:
            self._phase, self._reason, self._text, self._entered = (
                Phase.IDLE, Reason.ABORTED, text, now,
            )  # fmt: skip
            actions.append(PhaseChanged(Phase.IDLE, previous, Reason.ABORTED, text))
        actions += self._finish(Outcome.ABORTED, Reason.ABORTED, text)
        self._flow = None
        self._arm_call = None
        return Decision(True, Reason.ABORTED, text + "; gripper vented", None, actions)

    def _finish(self, outcome: Outcome, reason: Reason, text: str) -> list[Action]:
        if not self._attempt_open or self._flow is None:
            return []
        self._attempt_open = False
        self._last_finished = Finished(self._attempt, self._flow, outcome, reason, text)
        return [self._last_finished]

    def _clock(self, now: float) -> float:
        # A clock that jumps back (sim time reset) or is NaN must not rewind the timers.
        if math.isfinite(now) and now > self._now:
            self._now = now
        return self._now
