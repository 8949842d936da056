"""TELEOP's update: the operator's input as a twist (dead-band, scale, rate limit, dead-man),
slowed by the push the operator feels, imposed on the port; the operated pose goes forward.

Its layouts: `PARAMS`, `STATE`, `SCRATCH`.  Port: ``out`` (DOWN).
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.kmath import PLUS_SCRATCH, plus
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORTS, POSE_SIZE, S_OFF, TASK_REF, layout
from smart.kernels.views import mat
from smart.waves import SQRT2

PARAMS = layout(
    "TeleopParams",
    w_out=6,  # the port's √B
    scale=6,  # the speed at full input
    accel=6,  # the rate limit
    deadband=1,
    deadman_s=1,
    feel_s=1,  # the felt push's time constant
    push=4,  # the push thresholds: free and stall, then the same for turning
)
STATE = layout(
    "TeleopState",
    pose=POSE_SIZE,  # the operated pose
    v_cmd=6,  # the commanded twist
    feedback=6,  # the felt wrench
    input=6,
    last_input=1,  # when the last input came
    has_input=1,
    idle=1,  # the dead-man rule holds
)
SCRATCH = layout("TeleopScratch", v=6, move=6, kmath=PLUS_SCRATCH)
DEADMAN_KEY = 0
W_OUT, SCALE, ACCEL, DEADBAND, DEADMAN, FEEL, PUSH = (f.at for f in PARAMS[:-1])
POSE, V_CMD, FEEDBACK, INPUT, LAST_INPUT, HAS_INPUT, IDLE = (f.at for f in STATE[:-1])
_V, _MOVE, _KMATH = SCRATCH.v.at, SCRATCH.move.at, SCRATCH.kmath.at


@kernel
def slowed(params, p: int, feedback, v, part: int, out) -> None:
    """The commanded velocity ``v`` (``part`` 0) or turn (1), slowed by the push felt against
    it: free up to the first push threshold, stopped at the second."""
    speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    scale = 1.0
    if speed != 0.0:
        f = feedback[3 * part : 3 * part + 3]
        against = -(f[0] * v[0] + f[1] * v[1] + f[2] * v[2]) / speed
        free, stall = params[p + PUSH + 2 * part], params[p + PUSH + 2 * part + 1]
        scale = min(1.0, max(0.0, (stall - against) / (stall - free)))
    for i in range(3):
        out[i] = v[i] * scale


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    p, s = row[P_OFF], row[S_OFF]
    a, b, slot = row[PORTS + PORT_A], row[PORTS + PORT_B], row[PORTS + PORT_SLOT]
    v_cmd, feedback = state[s + V_CMD : s + V_CMD + 6], state[s + FEEDBACK : s + FEEDBACK + 6]
    idle = state[s + HAS_INPUT] == 0.0 or t_s - state[s + LAST_INPUT] > params[p + DEADMAN]
    flag(state, s + IDLE, idle, events, row, DEADMAN_KEY, 0.0, 0.0)
    d = params[p + DEADBAND]
    for i in range(6):
        want = 0.0
        u = state[s + INPUT + i]
        if not idle and abs(u) > d:
            want = (abs(u) - d) / (1.0 - d) * np.sign(u) * params[p + SCALE + i]
        step = params[p + ACCEL + i] * dt_s
        v_cmd[i] += min(step, max(-step, want - v_cmd[i]))
    # What the network pushes back with: the incoming wave as a force, f + B·v = √2·W·a
    # (zero while the chain follows freely), smoothed to what a hand can feel.
    k = min(1.0, dt_s / params[p + FEEL])
    for i in range(6):
        feedback[i] += k * (SQRT2 * params[p + W_OUT + i] * waves[a + i] - feedback[i])
    room = scratch
    v = room[_V : _V + 6]
    slowed(params, p, feedback, v_cmd[:3], 0, v[:3])
    slowed(params, p, feedback, v_cmd[3:], 1, v[3:])
    for i in range(6):  # the port moves at v, as a PATH does
        waves[b + i] = SQRT2 * params[p + W_OUT + i] * v[i] - waves[a + i]
    X_p, X_R = state[s + POSE : s + POSE + 3], mat(state, s + POSE + 3, 3, 3)
    move = room[_MOVE : _MOVE + 6]
    for i in range(6):
        move[i] = v[i] * dt_s
    plus(X_p, X_R, move, X_p, X_R, room[_KMATH:])
    for i in range(POSE_SIZE):  # the operated pose and its twist go forward
        refs[slot + TASK_REF.p.at + i] = state[s + POSE + i]
    for i in range(6):
        refs[slot + TASK_REF.twist.at + i] = v[i]
    refs[slot] = 1.0
