"""The simulated board's own contact detector (docs/PROTOCOL.md section 15).

`task/contact.py`, the detector's specification, run on the board's 1 ms samples of its vacuum
sensor, as the reference firmware runs its port (firmware/src/core/contact.c) on its 1 kHz
control cycle: started on the first sample with the vacuum setpoint below 0, stopped on the
first with it back at 0, each decision a CON frame stamped with the board's ms on a counter of
its own. The board advances its world sample by sample up to the time it is asked about.
"""

from __future__ import annotations

import math

from ..link import CONTACT_FEATURE, ContactReport
from ..link import wire as p
from ..task.contact import ContactDetector, ContactEvent, ContactState
from .world import SimWorld

FEATURE = CONTACT_FEATURE  # what the board's ID names while it runs this


class BoardContact:
    def __init__(self) -> None:
        self.detector = ContactDetector()  # the defaults, as on the reference firmware
        self._seq = 0
        self._next_ms: int | None = None  # the next sample's board ms
        self._running = False

    @property
    def sealed(self) -> bool:
        """The detector holds a seal: TEL's SEALED bit."""
        return self._running and self.detector.state is ContactState.SEALED

    def run_to(
        self, now: float, world: SimWorld, vacuum_on: bool, before: bool = False
    ) -> list[p.Frame]:
        """Every sample due up to `now` (`before`: the ones before it, as a request arriving at
        `now` acts from the sample at `now` on), with the vacuum on (its setpoint below 0) or
        off as it has been since the last call; the CON frames of the decisions they made."""
        last_ms = math.ceil(now * 1000) - 1 if before else math.floor(now * 1000)
        if self._next_ms is None:
            self._next_ms = last_ms + 1 if before else last_ms
        frames: list[p.Frame] = []
        while self._next_ms <= last_ms:
            ms = self._next_ms
            self._next_ms += 1
            if not vacuum_on:
                if self._running:
                    self.detector.stop()
                    self._running = False
                continue
            if not self._running:
                self.detector.start(ms / 1000.0)
                self._running = True
            world.advance_to(ms / 1000.0)
            event = self.detector.update(ms / 1000.0, world.read_vacuum_kpa())
            if event is not None:
                frames.append(self._report(ms, event).to_frame())
        return frames

    def _report(self, ms: int, event: ContactEvent) -> ContactReport:
        assert event.rule is not None  # the detector names the rule of each decision
        report = ContactReport(
            self._seq, ms, event.kind.value.upper(), event.rule.value.upper(),
            round(event.onset_t * 1000.0), event.baseline_kpa, event.level_kpa,
            event.delta_kpa, event.samples,
        )  # fmt: skip
        self._seq = p.next_seq(self._seq)
        return report
