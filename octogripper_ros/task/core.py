"""Detector and machine wired together, so the task node only does I/O.

    core = TaskCore(task_cfg, contact_cfg, now)
    decision = core.request(TaskRequest.GRIP, now)           # service callbacks, the action
    actions  = core.on_pressures(t, inflation_kpa, vacuum_kpa)  # every telemetry sample
    actions  = core.on_event(ArmResult(...) | DriverFault(...) | LinkLost() | ..., now)
    actions  = core.tick(now)                                 # a timer, e.g. 20 Hz

The core starts the detector whenever the machine switches the vacuum on and stops it when the
vacuum goes off, feeds every vacuum sample through it and hands its events to the machine. The
node executes the returned actions in order (SetVacuum/SetInflation/Vent to the driver, CallArm
to the arm, PhaseChanged to the latched phase topic, Finished to a pending grip/start_task call).
"""

from __future__ import annotations

import math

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
    SetVacuum,
    TaskRequest,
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
        # Latest reading of each line (kPa gauge) and how many samples of each came in, so a
        # caller can tell a reading taken after some moment from an older one.
        self.readings = Pressures()
        self.sample_counts = (0, 0)  # (inflation, vacuum)

    def request(self, request: TaskRequest, now: float, wrap_kpa: float | None = None) -> Decision:
        decision = self.machine.request(request, now, wrap_kpa)
        self._follow(decision.actions, now)
        return decision

    def on_pressures(
        self, t: float, inflation_kpa: float | None, vacuum_kpa: float | None
    ) -> list[Action]:
        """One telemetry sample (either reading may be None), timestamped on the node clock."""
        actions: list[Action] = []
        self._remember(inflation_kpa, vacuum_kpa)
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

    def _remember(self, inflation_kpa: float | None, vacuum_kpa: float | None) -> None:
        n_inf, n_vac = self.sample_counts
        if inflation_kpa is not None and math.isfinite(inflation_kpa):
            self.readings = Pressures(inflation_kpa, self.readings.vacuum_kpa)
            n_inf += 1
        if vacuum_kpa is not None and math.isfinite(vacuum_kpa):
            self.readings = Pressures(self.readings.inflation_kpa, vacuum_kpa)
            n_vac += 1
        self.sample_counts = (n_inf, n_vac)

    def _follow(self, actions: list[Action], now: float) -> list[Action]:
        """Keep the detector in step with the vacuum the machine commands."""
        for action in actions:
            if isinstance(action, SetVacuum):
                if action.on:
                    self.detector.start(now)  # (re)learn the open level from vacuum-on
                else:
                    self.detector.stop()
        return actions
