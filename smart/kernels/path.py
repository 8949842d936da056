"""PATH's update: a flow source along its trajectory, eased when paused.

Parameters: the pause ramp (s), ``W`` (the port's √B), the trajectory's floats
(`smart.kernels.trajectory`).  State: the rate the trajectory's time runs at, the rate it
eases to, the time lost to pauses, the start time, whether it is done.
"""

from __future__ import annotations

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_DIM, PORT_SLOT, PORTS, S_OFF
from smart.kernels.trajectory import SAMPLE_SCRATCH, sample
from smart.modules.path import DONE, LOST, RATE, RATE_TARGET, START
from smart.trajectory import JOINT
from smart.waves import SQRT2

DONE_KEY = 0


def scratch_size(n: int) -> int:
    """The room the update needs in the scratch it is lent, for a port of ``n`` values."""
    return max(2 * n, 18) + SAMPLE_SCRATCH


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    p, s = r[P_OFF], r[S_OFF]
    n = r[PORTS + PORT_DIM]
    rate = S[s + RATE]
    if rate != S[s + RATE_TARGET] or rate < 1.0:
        step = dt_s / P[p]
        rate += min(step, max(-step, S[s + RATE_TARGET] - rate))
        S[s + RATE] = rate
        S[s + LOST] += (1.0 - rate) * dt_s
    tau = t_s - S[s + START] - S[s + LOST]
    T = P[p + 1 + n :]
    joint = int(T[0]) == JOINT
    width = 2 * n if joint else 18
    room = X  # the sample (width), then what `sample` needs
    x = room[:width]
    sample(T, tau, x, room[width:])
    v = x[n:] if joint else x[12:]
    if rate < 1.0:
        v *= rate
    a, b, slot = r[PORTS + PORT_A], r[PORTS + PORT_B], r[PORTS + PORT_SLOT]
    for i in range(n):
        W[b + i] = SQRT2 * P[p + 1 + i] * v[i] - W[a + i]
    for i in range(x.shape[0]):
        R[slot + 1 + i] = x[i]
    R[slot] = 1.0
    flag(S, s + DONE, tau >= T[1], ev, r, DONE_KEY, tau, 0.0)
