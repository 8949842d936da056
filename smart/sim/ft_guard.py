"""A wrist force/torque sensor's plausibility check: readings that cannot be real are held out."""

from __future__ import annotations

from dataclasses import dataclass
from math import isfinite, sqrt

import numpy as np


@dataclass(frozen=True)
class FtLimits:
    """A reading is implausible when it is not finite, or its force jumps by more than
    ``jump_N`` from the last plausible one in one tick (a held part's weight moves over
    in 0.3 s; a jump of 500 N in 1 ms is a broken sensor or a crash).  NaN or Inf is a
    fault at once; a jump is one after ``persist_ticks`` implausible readings in a row."""

    jump_N: float = 500.0
    persist_ticks: int = 3


class FtGuard:
    """Passes plausible readings; otherwise keeps the last plausible one and counts."""

    def __init__(self, first: np.ndarray, limits: FtLimits = FtLimits()) -> None:
        self.limits = limits
        self.good = np.where(np.isfinite(first), first, 0.0)
        self._bad = 0
        self.faulty = False  # raised its fault and not yet back to plausible readings

    def check(self, raw: np.ndarray) -> str:
        """Take one reading; return a fault message the tick a fault is found, else ''."""
        d = raw[:3] - self.good[:3]
        jump2 = float(d @ d) + 0.0 * float(raw[3:] @ raw[3:])  # NaN or Inf anywhere shows here
        if not isfinite(jump2):
            return self._implausible("is not finite", 1)
        jump = sqrt(jump2)
        if jump > self.limits.jump_N:
            return self._implausible(f"jumped {jump:.0f} N in one tick", self.limits.persist_ticks)
        self.good = raw
        self._bad = 0
        self.faulty = False
        return ""

    def _implausible(self, what: str, after: int) -> str:
        self._bad += 1
        if self.faulty or self._bad < after:
            return ""
        self.faulty = True
        return (
            f"wrist force/torque reading {what} ({self._bad} implausible in a row); "
            "using the last plausible one"
        )
