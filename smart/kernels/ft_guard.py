"""The wrist sensor's plausibility check, compiled (`smart.sim.ft_guard` says what it means)."""

from __future__ import annotations

from math import isfinite, sqrt

from smart.kernels.jit import kernel

OK, NOT_FINITE, JUMPED = 0, 1, 2


@kernel
def check(raw, good, state, jump_N: float, persist_ticks: int) -> int:
    """Take one reading: keep it as the good one if plausible; the fault found this tick
    (``NOT_FINITE`` or ``JUMPED``), else ``OK``.  ``state``: implausible readings in a row,
    whether the fault was raised, and the last jump (N)."""
    j2 = 0.0
    for i in range(3):
        d = raw[i] - good[i]
        j2 += d * d
    for i in range(3, 6):
        j2 += 0.0 * raw[i] * raw[i]  # NaN or Inf anywhere shows here
    if not isfinite(j2):
        return _implausible(state, 1, NOT_FINITE)
    jump = sqrt(j2)
    state[2] = jump
    if jump > jump_N:
        return _implausible(state, persist_ticks, JUMPED)
    for i in range(6):
        good[i] = raw[i]
    state[0] = 0.0
    state[1] = 0.0
    return OK


@kernel
def _implausible(state, after: int, what: int) -> int:
    state[0] += 1.0
    if state[1] != 0.0 or state[0] < after:
        return OK
    state[1] = 1.0
    return what
