"""KEEP-OUT's update: waves pass through, except that while the held part (a box carried by
the forward pose) closes on the obstacle, the components along its normal are scattered
part-way between passing and a rigid wall (both orthogonal: passive whatever the gap does).

Parameters and state are laid out in `smart.modules.keep_out`.  Ports: ``up`` (UP),
``down`` (DOWN).
"""

from __future__ import annotations

from itertools import product
from math import sqrt

import numpy as np

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.kmath import mat3, rotate
from smart.kernels.layout import (
    P_OFF,
    PORT_A,
    PORT_B,
    PORT_SLOT,
    PORT_WIDTH,
    PORTS,
    POSE_SIZE,
    S_OFF,
    TASK_REF,
    layout,
)
from smart.kernels.obstacle import box_offsets
from smart.kernels.views import mat
from smart.waves import SQRT2

# The part's corners, edge and face centres, in units of its half sizes.
SURFACE = np.array([p for p in product((-1.0, 0.0, 1.0), repeat=3) if any(p)])
N_CORNERS = len(SURFACE)
PARAMS = layout(
    "KeepOutParams",
    part=POSE_SIZE,  # the part's pose in the commanded frame
    corners=3 * N_CORNERS,  # in its own frame
    obstacle=POSE_SIZE,  # the obstacle's centre pose
    half=3,  # and half sizes
    clearance=1,
    watch=1,  # the distance within which it starts to block
    w=6,  # √B of the ports
)
STATE = layout("KeepOutState", gap=1, blocking=1)
KEEP_OUT_KEY = 0
PART, CORNERS, OBSTACLE, HALF = PARAMS.part.at, PARAMS.corners.at, PARAMS.obstacle.at, PARAMS.half.at
CLEARANCE, WATCH, W_PORT = PARAMS.clearance.at, PARAMS.watch.at, PARAMS.w.at
GAP, BLOCKING = STATE.gap.at, STATE.blocking.at
TASK_SLOT = TASK_REF.total.size
_UP, _DOWN = PORTS, PORTS + PORT_WIDTH


@kernel
def nearest(params, p: int, x_cmd, R_cmd, n_out) -> float:
    """The part's gap to the obstacle at the commanded pose, and the obstacle's outward normal
    there (into ``n_out``)."""
    R_part, x_part = np.empty((3, 3)), np.empty(3)
    mat3(R_cmd, mat(params, p + PART + 3, 3, 3), R_part)
    rotate(R_cmd, params[p + PART : p + PART + 3], x_part)
    for i in range(3):
        x_part[i] += x_cmd[i]
    points = np.empty((N_CORNERS, 3))
    corners = mat(params, p + CORNERS, N_CORNERS, 3)
    for k in range(N_CORNERS):
        rotate(R_part, corners[k], points[k])
        for i in range(3):
            points[k, i] += x_part[i]
    o_p, o_R = params[p + OBSTACLE : p + OBSTACLE + 3], mat(params, p + OBSTACLE + 3, 3, 3)
    half = params[p + HALF : p + HALF + 3]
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
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    p, s = row[P_OFF], row[S_OFF]
    ua, ub, us = row[_UP + PORT_A], row[_UP + PORT_B], row[_UP + PORT_SLOT]
    da, db, ds = row[_DOWN + PORT_A], row[_DOWN + PORT_B], row[_DOWN + PORT_SLOT]
    for i in range(6):
        waves[db + i] = waves[ua + i]
        waves[ub + i] = waves[da + i]
    blocking = False
    if refs[us] != 0.0:
        n = np.empty(3)
        gap = nearest(
            params,
            p,
            refs[us + TASK_REF.p.at : us + TASK_REF.p.at + 3],
            mat(refs, us + TASK_REF.R.at, 3, 3),
            n,
        )
        state[s + GAP] = gap
        v_n = 0.0
        for i in range(3):
            v_n += n[i] * (waves[ua + i] + waves[ub + i]) / params[p + W_PORT + i]
        v_n /= SQRT2
        rho = min(1.0, max(0.0, (gap - params[p + CLEARANCE]) / params[p + WATCH]))
        if v_n < 0.0 and rho < 1.0:
            a_up = n[0] * waves[ua] + n[1] * waves[ua + 1] + n[2] * waves[ua + 2]
            a_down = n[0] * waves[da] + n[1] * waves[da + 1] + n[2] * waves[da + 2]
            for i in range(3):
                waves[ub + i] += n[i] * (rho * a_down - (1.0 - rho) * a_up - a_down)
                waves[db + i] += n[i] * (rho * a_up - (1.0 - rho) * a_down - a_up)
            blocking = rho == 0.0
        for i in range(TASK_SLOT):  # the reference passes as it is
            refs[ds + i] = refs[us + i]
    flag(state, s + BLOCKING, blocking, events, row, KEEP_OUT_KEY, state[s + GAP], 0.0)
