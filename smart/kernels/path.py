"""PATH's update: a flow source along its trajectory, eased when paused.

Its layouts: `PARAMS` (then the trajectory's floats, `smart.kernels.trajectory`), `STATE`; its
scratch, `scratch_size`.  Port: ``out`` (DOWN), of ``n`` values (joints, or 6 in task space).
"""

from __future__ import annotations

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_DIM, PORT_SLOT, PORTS, S_OFF, N, layout
from smart.kernels.trajectory import JOINT, SAMPLE_SCRATCH, sample
from smart.kernels.views import at, size
from smart.waves import SQRT2

PARAMS = layout("PathParams", ramp_s=1, w=N)  # the pause ramp; the port's √B; then the trajectory
STATE = layout(
    "PathState",
    rate=1,  # the rate the trajectory's time runs at
    rate_target=1,  # the rate it eases to
    lost_s=1,  # the time lost to pauses
    start_s=1,
    done=1,
)
DONE_KEY = 0
RATE, RATE_TARGET, LOST, START, DONE = (f.at for f in STATE[:-1])


def scratch_size(n: int) -> int:
    """The room the update needs in the scratch it is lent, for a port of ``n`` values."""
    return max(2 * n, 18) + SAMPLE_SCRATCH


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    p, s = row[P_OFF], row[S_OFF]
    n = row[PORTS + PORT_DIM]
    rate = state[s + RATE]
    if rate != state[s + RATE_TARGET] or rate < 1.0:
        step = dt_s / params[p + PARAMS.ramp_s.at]
        rate += min(step, max(-step, state[s + RATE_TARGET] - rate))
        state[s + RATE] = rate
        state[s + LOST] += (1.0 - rate) * dt_s
    tau = t_s - state[s + START] - state[s + LOST]
    T = params[p + size(PARAMS.total, n) :]
    w = p + at(PARAMS.w, n)
    joint = int(T[0]) == JOINT
    width = 2 * n if joint else 18
    room = scratch  # the sample (width), then what `sample` needs
    x = room[:width]
    sample(T, tau, x, room[width:])
    v = x[n:] if joint else x[12:]
    if rate < 1.0:
        v *= rate
    a, b, slot = row[PORTS + PORT_A], row[PORTS + PORT_B], row[PORTS + PORT_SLOT]
    for i in range(n):
        waves[b + i] = SQRT2 * params[w + i] * v[i] - waves[a + i]
    for i in range(x.shape[0]):  # a joint or a task reference: the flag, then what was sampled
        refs[slot + 1 + i] = x[i]
    refs[slot] = 1.0
    flag(state, s + DONE, tau >= T[1], events, row, DONE_KEY, tau, 0.0)
