"""A wire made worse on purpose, to try a link before it is real: every message that comes in
is held for ``delay_s`` (± up to ``jitter_s``) or lost with probability ``loss``, seeded.

It wraps the receiving side of any `Wire` (``--link-delay 50ms --link-jitter 10ms --link-loss
1%`` on either side's command line adds it to that side's incoming direction).
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass

import numpy as np

from smart.links.wire import Wire, WireError


@dataclass(frozen=True)
class Impairment:
    """How much worse: a delay (s), its jitter (s, uniform ±), the share of messages lost."""

    delay_s: float = 0.0
    jitter_s: float = 0.0
    loss: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not (0.0 <= self.delay_s < 10.0 and 0.0 <= self.jitter_s <= self.delay_s + 1e-12):
            raise WireError(f"a link delay is 0–10 s and its jitter at most the delay (got {self})")
        if not 0.0 <= self.loss < 1.0:
            raise WireError(f"a link's loss is a share in [0, 1), got {self.loss}")


class HeldBack:
    """What has come, held back as ``impairment`` says: `hold` keeps an item for the delay (±
    up to the jitter), `pop_due` gives back the earliest whose time has come, `lost` draws
    whether a message is lost.  One seeded draw sequence for both, in the order they are asked."""

    def __init__(self, impairment: Impairment) -> None:
        self.impairment = impairment
        self._rng = np.random.default_rng(impairment.seed)
        self._held: list[tuple[float, int, object]] = []  # (due, order, item)
        self._count = 0

    def lost(self) -> bool:
        return bool(self.impairment.loss) and self._rng.random() < self.impairment.loss

    def hold(self, item) -> None:
        imp = self.impairment
        jitter = self._rng.uniform(-1.0, 1.0) * imp.jitter_s if imp.jitter_s else 0.0
        heapq.heappush(self._held, (time.monotonic() + imp.delay_s + jitter, self._count, item))
        self._count += 1

    def next_due_s(self) -> float | None:
        """How long until the earliest item is due (None: nothing held)."""
        return self._held[0][0] - time.monotonic() if self._held else None

    def pop_due(self):
        """The earliest item whose time has come, or None."""
        if self._held and self._held[0][0] <= time.monotonic():
            return heapq.heappop(self._held)[2]
        return None


class ImpairedWire:
    """``wire``, its incoming messages held, jittered and lost as ``impairment`` says."""

    def __init__(self, wire: Wire, impairment: Impairment) -> None:
        self.wire = wire
        self.impairment = impairment
        self._held = HeldBack(impairment)

    def send(self, message: np.ndarray) -> None:
        self.wire.send(message)

    def receive(self, timeout_s: float | None) -> np.ndarray | None:
        end = time.monotonic() + (timeout_s or 0.0)
        while True:
            self._take_in()
            if (due := self._held.pop_due()) is not None:
                return due
            left = end - time.monotonic()
            if left <= 0:
                return None
            later = self._held.next_due_s()
            got = self.wire.receive(max(left if later is None else min(left, later), 1e-4))
            if got is not None:
                self._hold(got)

    def _take_in(self) -> None:
        while (got := self.wire.receive(None)) is not None:
            self._hold(got)

    def _hold(self, message: np.ndarray) -> None:
        if not self._held.lost():
            self._held.hold(message)
