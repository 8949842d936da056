"""Bumpless hand-over: a jump seen when a module's neighbours change, faded out over time."""

from __future__ import annotations

import numpy as np


class Handover:
    """Adds back what a signal jumped by at a rewiring, then lets that offset fade away.

    The offset is a bounded store that decays, so the module it serves stays
    passive over any horizon longer than the hand-over.
    """

    __slots__ = ("offset", "pending")

    def __init__(self) -> None:
        self.pending = False
        self.offset: np.ndarray | None = None

    def arm(self) -> None:
        """The next `apply` compares the new signal with where the old one was heading."""
        self.pending = True

    def apply(self, value: np.ndarray, expected: np.ndarray | None, dt_s: float, time_s: float) -> np.ndarray:
        """``value`` plus the fading offset; ``expected`` is the value had nothing changed."""
        if self.pending and expected is not None:
            self.offset = expected - value
        self.pending = False
        if self.offset is None:
            return value
        self.offset = self.offset * max(0.0, 1.0 - dt_s / time_s)
        return value + self.offset
