"""KEEP-OUT's update: waves pass through, except that while the held part (a box carried by
the forward pose) closes on the obstacle, the components along its normal are scattered
part-way between passing and a rigid wall (both orthogonal: passive whatever the gap does).

Parameters and state are laid out in `smart.modules.keep_out`.  Ports: ``up`` (UP),
``down`` (DOWN).
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.kmath import mat3, rotate
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORT_WIDTH, PORTS, S_OFF
from smart.kernels.obstacle import box_offsets
from smart.kernels.views import mat
from smart.modules.keep_out import (
    BLOCKING,
    CLEARANCE,
    CORNERS,
    GAP,
    KEEP_OUT_KEY,
    N_CORNERS,
    OBSTACLE,
    PART,
    W_PORT,
    WATCH,
)
from smart.port import TASK_SLOT
from smart.waves import SQRT2

_UP, _DOWN = PORTS, PORTS + PORT_WIDTH


@kernel
def nearest(P, p: int, x_cmd, R_cmd, n_out) -> float:
    """The part's gap to the obstacle at the commanded pose, and the obstacle's outward normal
    there (into ``n_out``)."""
    R_part, x_part = np.empty((3, 3)), np.empty(3)
    mat3(R_cmd, mat(P, p + PART + 3, 3, 3), R_part)
    rotate(R_cmd, P[p + PART : p + PART + 3], x_part)
    for i in range(3):
        x_part[i] += x_cmd[i]
    points = np.empty((N_CORNERS, 3))
    corners = mat(P, p + CORNERS, N_CORNERS, 3)
    for k in range(N_CORNERS):
        rotate(R_part, corners[k], points[k])
        for i in range(3):
            points[k, i] += x_part[i]
    o_p, o_R = P[p + OBSTACLE : p + OBSTACLE + 3], mat(P, p + OBSTACLE + 3, 3, 3)
    half = P[p + OBSTACLE + 12 : p + OBSTACLE + 15]
    local, off = np.empty((N_CORNERS, 3)), np.empty((N_CORNERS, 3))
    box_offsets(points, o_p, o_R, half, local, off)
    best, k = np.inf, 0
    for j in range(N_CORNERS):
        d = sqrt(off[j, 0] ** 2 + off[j, 1] ** 2 + off[j, 2] ** 2)
        if d < best:
            best, k = d, j
    n_local = np.zeros(3)
    if best < 1e-9:  # touching or inside: push out along the axis of least penetration
        axis, least = 0, np.inf
        for i in range(3):
            depth = half[i] - abs(local[k, i])
            if depth < least:
                axis, least = i, depth
        n_local[axis] = 1.0 if local[k, axis] >= 0.0 else -1.0
        rotate(o_R, n_local, n_out)
        return 0.0
    for i in range(3):
        n_local[i] = off[k, i] / best
    rotate(o_R, n_local, n_out)
    return best


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    p, s = r[P_OFF], r[S_OFF]
    ua, ub, us = r[_UP + PORT_A], r[_UP + PORT_B], r[_UP + PORT_SLOT]
    da, db, ds = r[_DOWN + PORT_A], r[_DOWN + PORT_B], r[_DOWN + PORT_SLOT]
    for i in range(6):
        W[db + i] = W[ua + i]
        W[ub + i] = W[da + i]
    blocking = False
    if R[us] != 0.0:
        n = np.empty(3)
        gap = nearest(P, p, R[us + 1 : us + 4], mat(R, us + 4, 3, 3), n)
        S[s + GAP] = gap
        v_n = 0.0
        for i in range(3):
            v_n += n[i] * (W[ua + i] + W[ub + i]) / P[p + W_PORT + i]
        v_n /= SQRT2
        rho = min(1.0, max(0.0, (gap - P[p + CLEARANCE]) / P[p + WATCH]))
        if v_n < 0.0 and rho < 1.0:
            a_up = n[0] * W[ua] + n[1] * W[ua + 1] + n[2] * W[ua + 2]
            a_down = n[0] * W[da] + n[1] * W[da + 1] + n[2] * W[da + 2]
            for i in range(3):
                W[ub + i] += n[i] * (rho * a_down - (1.0 - rho) * a_up - a_down)
                W[db + i] += n[i] * (rho * a_up - (1.0 - rho) * a_down - a_up)
            blocking = rho == 0.0
        for i in range(TASK_SLOT):
            R[ds + i] = R[us + i]
    flag(S, s + BLOCKING, blocking, ev, r, KEEP_OUT_KEY, S[s + GAP], 0.0)
