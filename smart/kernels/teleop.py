"""TELEOP's update: the operator's input as a twist (dead-band, scale, rate limit, dead-man),
slowed by the push the operator feels, imposed on the port; the operated pose goes forward.

Parameters and state are laid out in `smart.modules.teleop`.  Port: ``out`` (DOWN).
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.kmath import PLUS_SCRATCH, plus
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORTS, S_OFF
from smart.kernels.views import mat
from smart.modules.teleop import (
    ACCEL,
    DEADBAND,
    DEADMAN,
    DEADMAN_KEY,
    FEEDBACK,
    FEEL,
    HAS_INPUT,
    IDLE,
    INPUT,
    LAST_INPUT,
    POSE,
    PUSH,
    SCALE,
    V_CMD,
    W_OUT,
)
from smart.waves import SQRT2


@kernel
def slowed(P, p: int, feedback, v, part: int, out) -> None:
    """The commanded velocity ``v`` (``part`` 0) or turn (1), slowed by the push felt against
    it: free up to the first push threshold, stopped at the second."""
    speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    scale = 1.0
    if speed != 0.0:
        f = feedback[3 * part : 3 * part + 3]
        against = -(f[0] * v[0] + f[1] * v[1] + f[2] * v[2]) / speed
        free, stall = P[p + PUSH + 2 * part], P[p + PUSH + 2 * part + 1]
        scale = min(1.0, max(0.0, (stall - against) / (stall - free)))
    for i in range(3):
        out[i] = v[i] * scale


SCRATCH = 12 + PLUS_SCRATCH  # the room the update needs in the scratch it is lent


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    p, s = r[P_OFF], r[S_OFF]
    a, b, slot = r[PORTS + PORT_A], r[PORTS + PORT_B], r[PORTS + PORT_SLOT]
    v_cmd, feedback = S[s + V_CMD : s + V_CMD + 6], S[s + FEEDBACK : s + FEEDBACK + 6]
    idle = S[s + HAS_INPUT] == 0.0 or t_s - S[s + LAST_INPUT] > P[p + DEADMAN]
    flag(S, s + IDLE, idle, ev, r, DEADMAN_KEY, 0.0, 0.0)
    d = P[p + DEADBAND]
    for i in range(6):
        want = 0.0
        u = S[s + INPUT + i]
        if not idle and abs(u) > d:
            want = (abs(u) - d) / (1.0 - d) * np.sign(u) * P[p + SCALE + i]
        step = P[p + ACCEL + i] * dt_s
        v_cmd[i] += min(step, max(-step, want - v_cmd[i]))
    # What the network pushes back with: the incoming wave as a force, f + B·v = √2·W·a
    # (zero while the chain follows freely), smoothed to what a hand can feel.
    k = min(1.0, dt_s / P[p + FEEL])
    for i in range(6):
        feedback[i] += k * (SQRT2 * P[p + W_OUT + i] * W[a + i] - feedback[i])
    room = X  # v, the move, then what `plus` needs
    v = room[0:6]
    slowed(P, p, feedback, v_cmd[:3], 0, v[:3])
    slowed(P, p, feedback, v_cmd[3:], 1, v[3:])
    for i in range(6):  # the port moves at v, as a PATH does
        W[b + i] = SQRT2 * P[p + W_OUT + i] * v[i] - W[a + i]
    X_p, X_R = S[s + POSE : s + POSE + 3], mat(S, s + POSE + 3, 3, 3)
    move = room[6:12]
    for i in range(6):
        move[i] = v[i] * dt_s
    plus(X_p, X_R, move, X_p, X_R, room[12:])
    for i in range(12):
        R[slot + 1 + i] = S[s + POSE + i]
    for i in range(6):
        R[slot + 13 + i] = v[i]
    R[slot] = 1.0
