"""A link that loses or delays its waves for a while (a faulty network), and its watchdog.

When no new wave arrives, the reader gets the last one again, fading linearly
to zero over ``stale_ticks`` (a gap of a tick or two is bridged, a dead link
ends as a matched termination, never as a step); each direction never delivers
more energy than was sent into it, so the link stays passive whatever is lost
or late.  Each wave is delivered at most once and never after a newer one:
when a delay ends, the waves still in flight are dropped, not bunched up.
The reference last delivered stays, as a controller keeps its last setpoint.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from enum import Enum

import numpy as np

from smart.events import Event, EventKind
from smart.port import Port, Reference, Role

STALE_TICKS = 10  # a wave older than this (10 ms at 1 kHz) is a link fault


class LinkMode(Enum):
    HEALTHY = "healthy"
    DROP = "drop"  # nothing arrives
    DELAY = "delay"  # waves arrive ``delay_ticks`` late


@dataclass
class LinkImpairment:
    """What is wrong with one link now (both directions); the injector changes it."""

    mode: LinkMode = LinkMode.HEALTHY
    delay_ticks: int = 1
    stale_ticks: int = STALE_TICKS
    flagged: bool = False  # the watchdog has raised its fault for this episode

    @property
    def max_delay(self) -> int:
        return max(self.delay_ticks, 1)


class FaultyLine:
    """One direction of an impaired link, a transfer run at the start of every tick.

    Healthy, it delivers the writer's last output (one tick late, like a one-tick
    `DelayLine`).  Its watchdog raises FAULT once the newest wave delivered is
    older than ``stale_ticks``.
    """

    __slots__ = (
        "_budget",
        "_history",
        "_last",
        "_last_sent",
        "delay",
        "dt_s",
        "fresh",
        "impairment",
        "reader",
        "sink",
        "writer",
    )

    def __init__(
        self, writer: Port, reader: Port, impairment: LinkImpairment, sink: list[Event], dt_s: float
    ) -> None:
        self.writer = writer
        self.dt_s = dt_s
        self.reader = reader
        self.impairment = impairment
        self.sink = sink
        self.delay = 1  # when healthy, as `DelayLine` counts it
        self.fresh = True
        self._history: deque[tuple[int, np.ndarray, Reference | None]] = deque(maxlen=1024)
        self._last_sent = -1
        self._last = writer.b.copy()  # the last wave delivered: what the reader had so far
        self._budget = 0.0  # energy sent in minus energy delivered (J), never below zero

    @property
    def with_reference(self) -> bool:
        """References travel forward only: into an UP port."""
        return self.reader.spec.role is Role.UP

    def serves(self, writer: Port, reader: Port, impairment: object) -> bool:
        return self.writer is writer and self.reader is reader and self.impairment is impairment

    def prime(self) -> None:
        """Nothing in flight: the first tick delivers the writer's present output."""

    def run(self, tick: int) -> None:
        imp = self.impairment
        b_in = self.writer.b.copy()
        ref = self.writer.fwd.value if self.with_reference else None
        self._history.append((tick, b_in, ref))
        half_dt = 0.5 * self.dt_s
        self._budget += half_dt * float(b_in @ b_in)
        if self._last_sent < 0:
            self._last_sent = tick - 1
        delivered = None
        if imp.mode is not LinkMode.DROP:
            back = imp.max_delay if imp.mode is LinkMode.DELAY else 1
            if len(self._history) >= back:
                sent, b, r = self._history[-back]
                if sent > self._last_sent:
                    delivered, self._last_sent = (b, r), sent
        if delivered is None:
            missing = tick - self._last_sent - 1
            a = max(0.0, 1.0 - missing / imp.stale_ticks) * self._last
        else:
            a = delivered[0]
            self._last = a
            if self.with_reference and delivered[1] is not None:
                self.reader.fwd.value = delivered[1]
        e = half_dt * float(a @ a)
        if e > self._budget:
            a = a * (self._budget / e) ** 0.5
            e = self._budget
        self._budget -= e
        self.reader.a[:] = a
        self._watch(tick)

    def _watch(self, tick: int) -> None:
        imp = self.impairment
        age = tick - self._last_sent
        if age > imp.stale_ticks and not imp.flagged:
            imp.flagged = True
            self.sink.append(
                Event(
                    EventKind.FAULT,
                    self.reader.module.name,
                    tick * self.dt_s,
                    f"link {self.writer.path} -> {self.reader.path}: no new wave for {age} ticks "
                    f"(limit {imp.stale_ticks}); the last wave bridged the gap, fading to zero",
                    float(age),
                )
            )
        elif imp.mode is LinkMode.HEALTHY and age <= 1:
            imp.flagged = False
