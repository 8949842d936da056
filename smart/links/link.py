"""Links: a DOWN port joined to an UP port, with a delay in ticks for each direction."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smart.port import Port, Reference


@dataclass(frozen=True)
class LinkSpec:
    """``down`` and ``up`` are ``module.port`` paths.

    ``delay_fwd`` delays what travels from the DOWN port to the UP port (its
    wave and its reference); ``delay_back`` the wave coming back.  A zero delay
    means "the latest value": this tick's if the writer already ran, else the
    previous tick's, as in any sequential schedule.
    """

    down: str
    up: str
    delay_fwd: int = 0
    delay_back: int = 0

    def __post_init__(self) -> None:
        for d in (self.delay_fwd, self.delay_back):
            if not isinstance(d, int) or d < 0:
                raise ValueError(f"link {self.down} -> {self.up}: delays are ticks ≥ 0, got {d}")


class DelayLine:
    """Exactly ``d ≥ 1`` ticks of delay from a writer port to a reader's own ``a``."""

    __slots__ = ("_head", "_refs", "_ring", "delay", "fresh", "reader", "with_reference", "writer")

    def __init__(self, writer: Port, reader: Port, delay: int, with_reference: bool) -> None:
        self.writer = writer
        self.reader = reader
        self.delay = delay
        self.with_reference = with_reference
        self._ring = np.zeros((delay, writer.dim))
        self._refs: list[Reference | None] = [None] * delay
        self._head = 0
        self.fresh = True  # primed when the network starts it

    def serves(self, writer: Port, reader: Port, delay: object) -> bool:
        return self.writer is writer and self.reader is reader and self.delay == delay

    def prime(self) -> None:
        """Fill the line with the writer's present output: a steady state in flight."""
        self._ring[:] = self.writer.b
        self._refs = [self.writer.fwd.value] * self.delay

    def run(self, tick: int) -> None:
        """At the start of a tick: push the writer's last output, deliver the oldest."""
        h = self._head
        self._ring[h] = self.writer.b
        if self.with_reference:
            self._refs[h] = self.writer.fwd.value
        h = (h + 1) % self.delay
        self._head = h
        self.reader.a[:] = self._ring[h]
        if self.with_reference:
            self.reader.fwd.value = self._refs[h]
