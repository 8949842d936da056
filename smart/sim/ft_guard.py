"""A wrist force/torque sensor's plausibility check: readings that cannot be real are held out."""

from __future__ import annotations

from dataclasses import dataclass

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
    """Passes plausible readings; otherwise keeps the last plausible one and counts
    (`smart.kernels.ft_guard`)."""

    def __init__(self, first: np.ndarray, limits: FtLimits = FtLimits()) -> None:
        self.limits = limits
        self.good = np.where(np.isfinite(first), first, 0.0)
        self._state = np.zeros(3)  # implausible in a row, fault raised, last jump
        from smart.kernels import ft_guard  # here, not at the top: `smart check` never loads numba
        from smart.kernels.jit import Bound

        self._kernel = ft_guard
        self._check = Bound(ft_guard.check)

    @property
    def faulty(self) -> bool:
        """Raised its fault and not yet back to plausible readings."""
        return bool(self._state[1])

    def check(self, raw: np.ndarray) -> str:
        """Take one reading; return a fault message the tick a fault is found, else ''."""
        return self.message(self._check.call(np.asarray(raw, dtype=float), *self.arrays))

    @property
    def arrays(self) -> tuple:
        """What the compiled check takes after the reading: the good reading, the state, limits."""
        return self.good, self._state, self.limits.jump_N, self.limits.persist_ticks

    def message(self, found: int) -> str:
        """The fault message for what the compiled check found ('' for nothing)."""
        k = self._kernel
        if found == k.OK:
            return ""
        what = f"jumped {self._state[2]:.0f} N in one tick" if found == k.JUMPED else "is not finite"
        return (
            f"wrist force/torque reading {what} ({int(self._state[0])} implausible in a row); "
            "using the last plausible one"
        )
