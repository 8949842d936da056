"""ROBOT-KIN's update: the orthogonal task ↔ joint scattering at the measured joints, and one
damped-least-squares step toward the forward pose (the joint reference).

Parameters and state are laid out by `smart.modules.robot_kin` (`p_layout`, `s_layout`).
Ports: ``task`` (UP), ``joint`` (DOWN).
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from smart.kernels.handover import blend
from smart.kernels.jit import kernel
from smart.kernels.kmath import MINUS_SCRATCH, dls, minus, solve, tool_kinematics
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_DIM, PORT_SLOT, PORT_WIDTH, PORTS, S_OFF
from smart.kernels.views import mat
from smart.modules import robot_kin as _declared

p_layout, s_layout = kernel(_declared.p_layout), kernel(_declared.s_layout)


@kernel
def scratch_size(n: int) -> int:
    """The room the update needs for ``n`` joints: the pose and errors (24), J̃ (6n), the n×n
    system and its right-hand side, the IK step's right-hand side (12) and result (2n), then
    what `dls` (6·8) or `minus` need."""
    return 24 + n * (n + 7) + 12 + 2 * n + max(48, MINUS_SCRATCH)


_TASK, _JOINT = PORTS, PORTS + PORT_WIDTH


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    p, s = r[P_OFF], r[S_OFF]
    n = r[_JOINT + PORT_DIM]
    pW_TASK, pW_JOINT, pLAM2, pQ_MIN, pQ_MAX, pBUMPLESS, pTOOL, _ = p_layout(n)
    sQ, sH, sJ, sPREV, sHAS_PREV, sHANDOVER, sJW, sRI, sPI, sGAP, _ = s_layout(n)
    Wt, Wj = P[p + pW_TASK : p + pW_TASK + 6], P[p + pW_JOINT : p + pW_JOINT + n]
    lam2 = P[p + pLAM2]
    q_min, q_max = P[p + pQ_MIN : p + pQ_MIN + n], P[p + pQ_MAX : p + pQ_MAX + n]
    q = S[s + sQ : s + sQ + n]
    H, J = mat(S, s + sH, 3, 4), mat(S, s + sJ, 6, n)  # the tool pose, [R | p], and Jacobian
    tool = P[p + pTOOL : p + pTOOL + 12 + n]
    tool_kinematics(mat(S, s + sJW, 6, n), mat(S, s + sRI, 3, 3), S[s + sPI : s + sPI + 3], tool, H, J)
    T = X  # the update's intermediate values (`scratch_size` floats)
    X_R, X_p, a1, err = mat(T, 0, 3, 3), T[9:12], T[12:18], T[18:24]
    m = 24 + 6 * n  # J̃ from 24, then the n×n system and its right-hand side
    Jn, M = mat(T, 24, 6, n), mat(T, m, n, n)
    y = mat(T, m + n * n, n, 1)
    k = m + n * n + n  # the IK step's right-hand side and result, then what `dls` needs
    rhs, step = mat(T, k, 6, 2), mat(T, k + 12, n, 2)
    scratch = T[k + 12 + 2 * n :]
    for i in range(3):
        X_p[i] = H[i, 3]
        for j in range(3):
            X_R[i, j] = H[i, j]
    ta, tb, ts = r[_TASK + PORT_A], r[_TASK + PORT_B], r[_TASK + PORT_SLOT]
    ja, jb, js = r[_JOINT + PORT_A], r[_JOINT + PORT_B], r[_JOINT + PORT_SLOT]
    prev = S[s + sPREV : s + sPREV + 6]
    has_prev = S[s + sHAS_PREV] != 0.0
    blend(W[ta : ta + 6], prev, has_prev, S[s + sHANDOVER :], dt_s, P[p + pBUMPLESS], a1)
    for i in range(6):
        prev[i] = a1[i]
    S[s + sHAS_PREV] = 1.0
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
        acc = W[ja + i]
        for x in range(6):
            acc += Jn[x, i] * a1[x]
        y[i, 0] = acc
    solve(M, y)
    for i in range(n):
        W[jb + i] = 2.0 * y[i, 0] - W[ja + i]
    for i in range(6):
        acc = 0.0
        for j in range(n):
            acc += Jn[i, j] * 2.0 * y[j, 0]
        W[tb + i] = acc - a1[i]
    if R[ts] == 0.0:
        return
    minus(R[ts + 1 : ts + 4], mat(R, ts + 4, 3, 3), X_p, X_R, err, scratch)
    S[s + sGAP] = sqrt(err[0] * err[0] + err[1] * err[1] + err[2] * err[2])  # as `kmath.gap` has it
    S[s + sGAP + 1] = sqrt(err[3] * err[3] + err[4] * err[4] + err[5] * err[5])
    for i in range(6):
        rhs[i, 0], rhs[i, 1] = err[i], R[ts + 13 + i]
    dls(J, rhs, lam2, step, scratch)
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
        dls(Jf, rhs, lam2, step, scratch)
        for j in range(n):
            step[j, 0] += fixed[j, 0]
            if over[j]:
                step[j, 1] = 0.0
    for j in range(n):
        R[js + 1 + j] = q[j] + step[j, 0]
        R[js + 1 + n + j] = step[j, 1]
    R[js] = 1.0
