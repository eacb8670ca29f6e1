"""Detector and machine wired together, so the task node only does I/O.

    core = TaskCore(task_cfg, contact_cfg, now)
    decision = core.request(Request.GRIP, now)               # service callbacks
    actions  = core.on_pressures(t, inflation_kpa, vacuum_kpa)  # every telemetry sample
    actions  = core.on_event(ArmResult(...) | DriverFault(...) | LinkLost() | ..., now)
    actions  = core.tick(now)                                 # a timer, e.g. 20 Hz

The core starts the detector whenever the machine switches the vacuum on and stops it when the
vacuum goes off, feeds every vacuum sample through it and hands its events to the machine. The
node executes the returned actions in order (SetVacuum/SetInflation/Vent to the driver, CallArm
to the arm, PhaseChanged to the latched phase topic, Finished to a pending grip/start_task call).
"""

from __future__ import annotations

from octogripper_ros.task.config import TaskConfig
from octogripper_ros.task.contact import ContactConfig, ContactDetector, ContactEvent
from octogripper_ros.task.events import (
    Action,
    ArmResult,
    Decision,
    DriverFault,
    LinkLost,
    LinkRestored,
    Pressures,
    Request,
    SetVacuum,
)
from octogripper_ros.task.machine import TaskMachine


class TaskCore:
    def __init__(
        self,
        task: TaskConfig | None = None,
        contact: ContactConfig | None = None,
        now: float = 0.0,
    ) -> None:
        self.machine = TaskMachine(task, now)
        self.detector = ContactDetector(contact)
        self.last_contact: ContactEvent | None = None

    def request(self, request: Request, now: float) -> Decision:
        decision = self.machine.request(request, now)
        self._follow(decision.actions, now)
        return decision

    def on_pressures(
        self, t: float, inflation_kpa: float | None, vacuum_kpa: float | None
    ) -> list[Action]:
        """One telemetry sample (either reading may be None), timestamped on the node clock."""
        actions: list[Action] = []
        if vacuum_kpa is not None:
            event = self.detector.update(t, vacuum_kpa)
            if event is not None:
                self.last_contact = event
                actions += self._follow(self.machine.handle(event, t), t)
        actions += self._follow(self.machine.handle(Pressures(inflation_kpa, vacuum_kpa), t), t)
        return actions

    def on_event(
        self, event: ArmResult | DriverFault | LinkLost | LinkRestored, now: float
    ) -> list[Action]:
        return self._follow(self.machine.handle(event, now), now)

    def tick(self, now: float) -> list[Action]:
        return self._follow(self.machine.tick(now), now)

    def _follow(self, actions: list[Action], now: float) -> list[Action]:
        """Keep the detector in step with the vacuum the machine commands."""
        for action in actions:
            if isinstance(action, SetVacuum):
                if action.on:
                    self.detector.start(now)  # (re)learn the open level from vacuum-on
                else:
                    self.detector.stop()
        return actions
