"""ROBOT-KIN's update: the orthogonal task ↔ joint scattering at the measured joints, and one
damped-least-squares step toward the forward pose (the joint reference).

Its layouts, which grow with the joint count ``n``: `PARAMS`, `STATE`, `SCRATCH`.  Ports:
``task`` (UP), ``joint`` (DOWN).
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from smart.kernels.handover import blend
from smart.kernels.jit import kernel
from smart.kernels.kmath import MINUS_SCRATCH, dls, minus, solve, tool_kinematics
from smart.kernels.layout import (
    JOINT_REF,
    P_OFF,
    PORT_A,
    PORT_B,
    PORT_DIM,
    PORT_SLOT,
    PORT_WIDTH,
    PORTS,
    S_OFF,
    TASK_REF,
    N,
    layout,
)
from smart.kernels.views import at, mat, part

PARAMS = layout(
    "RobotKinParams",
    w_task=6,  # √B of the task port
    w_joint=N,  # of the joint port
    lam2=1,  # the IK damping, squared
    q_min=N,
    q_max=N,
    bumpless_s=1,  # the hand-over time
    tool=12 + N,  # the tool frame on its joint (`RobotModel.tool_placement`)
)
STATE = layout(
    "RobotKinState",
    q=N,  # the joints measured
    H=12,  # the tool pose as the rows of [R | p]
    J=6 * N,  # the Jacobian there
    prev=6,  # the last task wave
    has_prev=1,
    handover=8,  # armed, fading, offset (6)
    Jw=6 * N,  # gathered from Pinocchio (`RobotModel.kinematics_sources`): the world-frame Jacobian,
    R_i=9,  # the tool joint's rotation
    p_i=3,  # and position
    gap=2,  # how far the tool was from its forward pose (m, rad)
)


SCRATCH = layout(
    "RobotKinScratch",
    X_R=9,  # the tool pose
    X_p=3,
    a1=6,  # the task wave, handed over
    err=6,  # the tool's error to its forward pose
    Jn=6 * N,  # J̃, the normalized Jacobian
    M=N * N,  # the n×n system
    y=N,  # and its right-hand side
    rhs=12,  # the IK step's right-hand side (error, twist)
    step=2 * N,  # and its result
    room=max(48, MINUS_SCRATCH),  # what `dls` (6·8) or `minus` need
)


_TASK, _JOINT = PORTS, PORTS + PORT_WIDTH
_REF_P, _REF_R, _REF_V = TASK_REF.p.at, TASK_REF.R.at, TASK_REF.twist.at


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    p, s = row[P_OFF], row[S_OFF]
    n = row[_JOINT + PORT_DIM]
    pW_TASK, pW_JOINT, pLAM2 = at(PARAMS.w_task, n), at(PARAMS.w_joint, n), at(PARAMS.lam2, n)
    pQ_MIN, pQ_MAX, pBUMPLESS = at(PARAMS.q_min, n), at(PARAMS.q_max, n), at(PARAMS.bumpless_s, n)
    pTOOL = at(PARAMS.tool, n)
    sQ, sH, sJ, sPREV = at(STATE.q, n), at(STATE.H, n), at(STATE.J, n), at(STATE.prev, n)
    sHAS_PREV, sHANDOVER, sJW = at(STATE.has_prev, n), at(STATE.handover, n), at(STATE.Jw, n)
    sRI, sPI, sGAP = at(STATE.R_i, n), at(STATE.p_i, n), at(STATE.gap, n)
    Wt, Wj = params[p + pW_TASK : p + pW_TASK + 6], params[p + pW_JOINT : p + pW_JOINT + n]
    lam2 = params[p + pLAM2]
    q_min, q_max = params[p + pQ_MIN : p + pQ_MIN + n], params[p + pQ_MAX : p + pQ_MAX + n]
    q = state[s + sQ : s + sQ + n]
    H, J = mat(state, s + sH, 3, 4), mat(state, s + sJ, 6, n)  # the tool pose, [R | p], and Jacobian
    tool = params[p + pTOOL : p + pTOOL + 12 + n]
    tool_kinematics(
        mat(state, s + sJW, 6, n), mat(state, s + sRI, 3, 3), state[s + sPI : s + sPI + 3], tool, H, J
    )
    T = scratch
    X_R, X_p = mat(T, at(SCRATCH.X_R, n), 3, 3), part(T, 0, SCRATCH.X_p, n)
    a1, err = part(T, 0, SCRATCH.a1, n), part(T, 0, SCRATCH.err, n)
    Jn, M = mat(T, at(SCRATCH.Jn, n), 6, n), mat(T, at(SCRATCH.M, n), n, n)
    y = mat(T, at(SCRATCH.y, n), n, 1)
    rhs, step = mat(T, at(SCRATCH.rhs, n), 6, 2), mat(T, at(SCRATCH.step, n), n, 2)
    rest = part(T, 0, SCRATCH.room, n)
    for i in range(3):
        X_p[i] = H[i, 3]
        for j in range(3):
            X_R[i, j] = H[i, j]
    ta, tb, ts = row[_TASK + PORT_A], row[_TASK + PORT_B], row[_TASK + PORT_SLOT]
    ja, jb, js = row[_JOINT + PORT_A], row[_JOINT + PORT_B], row[_JOINT + PORT_SLOT]
    prev = state[s + sPREV : s + sPREV + 6]
    has_prev = state[s + sHAS_PREV] != 0.0
    blend(waves[ta : ta + 6], prev, has_prev, state[s + sHANDOVER :], dt_s, params[p + pBUMPLESS], a1)
    for i in range(6):
        prev[i] = a1[i]
    state[s + sHAS_PREV] = 1.0
    for i in range(6):
        for j in range(n):
            Jn[i, j] = Wt[i] * J[i, j] / Wj[j]
    # b₂ = (I + J̃ᵀJ̃)⁻¹(2J̃ᵀa₁ − (J̃ᵀJ̃ − I)a₂) = 2y − a₂ with y = (I + J̃ᵀJ̃)⁻¹(J̃ᵀa₁ + a₂)
    for i in range(n):
        for j in range(i, n):  # symmetric: each product once, the same sums
            acc = 0.0
            for x in range(6):
                acc += Jn[x, i] * Jn[x, j]
            M[i, j] = M[j, i] = acc
        M[i, i] += 1.0
        acc = waves[ja + i]
        for x in range(6):
            acc += Jn[x, i] * a1[x]
        y[i, 0] = acc
    solve(M, y)
    for i in range(n):
        waves[jb + i] = 2.0 * y[i, 0] - waves[ja + i]
    for i in range(6):
        acc = 0.0
        for j in range(n):
            acc += Jn[i, j] * 2.0 * y[j, 0]
        waves[tb + i] = acc - a1[i]
    if refs[ts] == 0.0:
        return
    minus(refs[ts + _REF_P : ts + _REF_P + 3], mat(refs, ts + _REF_R, 3, 3), X_p, X_R, err, rest)
    state[s + sGAP] = sqrt(err[0] * err[0] + err[1] * err[1] + err[2] * err[2])  # as `kmath.gap` has it
    state[s + sGAP + 1] = sqrt(err[3] * err[3] + err[4] * err[4] + err[5] * err[5])
    for i in range(6):
        rhs[i, 0], rhs[i, 1] = err[i], refs[ts + _REF_V + i]
    dls(J, rhs, lam2, step, rest)
    clamp = False
    for j in range(n):
        qr = q[j] + step[j, 0]
        clamp = clamp or qr > q_max[j] or qr < q_min[j]
    if clamp:  # the joints that would pass a limit held at it: the best pose the robot can reach
        over = np.zeros(n, dtype=np.bool_)
        for j in range(n):
            qr = q[j] + step[j, 0]
            over[j] = qr > q_max[j] or qr < q_min[j]
        fixed = np.zeros((n, 2))
        Jf = J.copy()
        for j in range(n):
            if over[j]:
                fixed[j, 0] = (q_max[j] if q[j] + step[j, 0] > q_max[j] else q_min[j]) - q[j]
                for i in range(6):
                    Jf[i, j] = 0.0
        for i in range(6):
            acc = 0.0
            for j in range(n):
                acc += J[i, j] * fixed[j, 0]
            rhs[i, 0] -= acc
        dls(Jf, rhs, lam2, step, rest)
        for j in range(n):
            step[j, 0] += fixed[j, 0]
            if over[j]:
                step[j, 1] = 0.0
    q_ref, qd_ref = js + at(JOINT_REF.q, n), js + at(JOINT_REF.qd, n)
    for j in range(n):
        refs[q_ref + j] = q[j] + step[j, 0]
        refs[qd_ref + j] = step[j, 1]
    refs[js] = 1.0
