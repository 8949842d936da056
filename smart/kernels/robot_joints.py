"""ROBOT-JOINTS' update: the robot as a termination that reports what it really did, with
drift correction toward the forward reference, yielding to a squeeze, and its limits.

Layout in `smart.modules.robot_joints` (`P_*`, `S_*`: offsets in units of the joint count
``n`` and constants).  Port: ``joint`` (UP).  The robot's measurements are gathered into the
state before the tick (`RobotJoints.sources`); the command it leaves is the robot's to read.
"""

from __future__ import annotations

import numpy as np

from smart.kernels.base import flag
from smart.kernels.handover import blend
from smart.kernels.jit import kernel
from smart.kernels.kmath import dls, tool_kinematics
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_DIM, PORT_SLOT, PORTS, S_OFF
from smart.kernels.views import mat
from smart.modules import robot_joints as _declared
from smart.waves import SQRT2

FAULT_KEY, LIMIT_KEY = _declared.FAULT_KEY, _declared.LIMIT_KEY
p_layout, s_layout = kernel(_declared.p_layout), kernel(_declared.s_layout)


@kernel
def _kept_off(S, keep: int, count: int, n: int, v, dt_s: float, lead, has_lead: bool, out) -> None:
    """``v`` (or a step over ``dt_s``) slowed along its own direction until no keep-off
    constraint is broken (the room judged ``lead`` ahead of the joints, when given)."""
    scale = 1.0
    for c in range(count):
        g = S[keep + c * (n + 2) : keep + c * (n + 2) + n]
        room, gain = S[keep + c * (n + 2) + n], S[keep + c * (n + 2) + n + 1]
        left = room
        closing = 0.0
        for j in range(n):
            closing += g[j] * v[j]
            if has_lead:
                left += g[j] * lead[j]
        allowed = -gain * max(left, 0.0) * dt_s
        if closing < allowed:
            scale = min(scale, allowed / closing)
    for j in range(n):
        out[j] = v[j] * scale


def scratch_size(n: int) -> int:
    """The room the update needs in the scratch it is lent, for ``n`` joints."""
    return 8 * n + 12 + 3 * n + 54  # and a redundant arm's yield (`_yield`)


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    p, s = r[P_OFF], r[S_OFF]
    n = r[PORTS + PORT_DIM]
    ja, jb, js = r[PORTS + PORT_A], r[PORTS + PORT_B], r[PORTS + PORT_SLOT]
    (
        pW,
        pQD_MAX,
        pY,
        pDRIFT_GAIN,
        pDRIFT_MAX,
        pLIMIT_GAIN,
        pLIMIT_MARGIN,
        pBUMPLESS,
        pADM_RATE,
        pADM_LEAK,
        pADM_MAX,
        pYIELDS,
        pTOOL,
    ) = p_layout(n)
    (
        sQ,
        sQD,
        sW,
        sHAS_W,
        sJ,
        sJW,
        sRI,
        sPI,
        sQ_MIN,
        sQ_MAX,
        sA_PREV,
        sQDW_PREV,
        sOPP,
        sQD_CMD,
        sDRIFT,
        sQREF_SENT,
        sHAS_SENT,
        sLAST_X,
        sLAST_V,
        sHAS_LAST,
        sH,
        sQ_OFF,
        sQD_OFF,
        sFAULT,
        sLIMIT,
        sOUT_QD,
        sOUT_QREF,
        sKEEPS,
        sKEEP,
    ) = s_layout(n)
    Wj, qd_max = P[p + pW : p + pW + n], P[p + pQD_MAX : p + pQD_MAX + n]
    q, qd_meas = S[s + sQ : s + sQ + n], S[s + sQD : s + sQD + n]
    q_min, q_max = S[s + sQ_MIN : s + sQ_MIN + n], S[s + sQ_MAX : s + sQ_MAX + n]
    a_prev, qdw_prev, opp = (
        S[s + sA_PREV : s + sA_PREV + n],
        S[s + sQDW_PREV : s + sQDW_PREV + n],
        S[s + sOPP : s + sOPP + n],
    )
    out_qd, out_qref = S[s + sOUT_QD : s + sOUT_QD + n], S[s + sOUT_QREF : s + sOUT_QREF + n]
    # What the robot did answers last tick's request, clamped between 0 and that request.
    for j in range(n):
        w = qdw_prev[j]
        used = min(max(qd_meas[j] - opp[j], min(w, 0.0)), max(w, 0.0))
        W[jb + j] = SQRT2 * Wj[j] * used - a_prev[j]
    # The new request.
    finite = True
    for j in range(n):
        finite = finite and np.isfinite(W[ja + j])
    has_ref = R[js] != 0.0
    if has_ref:
        for j in range(n):
            finite = finite and np.isfinite(R[js + 1 + j])
    if not finite:  # a non-finite input never reaches the robot: it holds
        flag(S, s + sFAULT, True, ev, r, FAULT_KEY, 0.0, 0.0)
        for j in range(n):
            a_prev[j] = qdw_prev[j] = 0.0
            S[s + sQD_CMD + j] = 0.0
            out_qd[j] = 0.0
            out_qref[j] = q[j]
        return
    flag(S, s + sFAULT, False, ev, r, FAULT_KEY, 0.0, 0.0)
    T = X  # the update's intermediate values (`scratch_size` floats)
    qd_w, q_ref, drift, expected = T[0:n], T[n : 2 * n], T[2 * n : 3 * n], T[3 * n : 4 * n]
    qd, raw, step, lead = T[4 * n : 5 * n], T[5 * n : 6 * n], T[6 * n : 7 * n], T[7 * n : 8 * n]
    for j in range(n):
        qd_w[j] = W[ja + j] / Wj[j] / SQRT2
        drift[j] = 0.0
    if has_ref:
        for j in range(n):
            expected[j] = S[s + sLAST_X + j] + dt_s * S[s + sLAST_V + j]
        blend(
            R[js + 1 : js + 1 + n],
            expected,
            S[s + sHAS_LAST] != 0.0,
            S[s + sH :],
            dt_s,
            P[p + pBUMPLESS],
            q_ref,
        )
        for j in range(n):
            S[s + sLAST_X + j] = q_ref[j]
            S[s + sLAST_V + j] = R[js + 1 + n + j]
        S[s + sHAS_LAST] = 1.0
        if P[p + pADM_RATE] > 0.0 and P[p + pYIELDS] != 0.0:
            if S[s + sHAS_W] != 0.0:  # the Jacobian the squeeze is yielded along
                tool_kinematics(
                    mat(S, s + sJW, 6, n),
                    mat(S, s + sRI, 3, 3),
                    S[s + sPI : s + sPI + 3],
                    P[p + pTOOL : p + pTOOL + 12 + n],
                    mat(T, 8 * n, 3, 4),
                    mat(S, s + sJ, 6, n),
                )
            _yield(
                P,
                p,
                S,
                s,
                n,
                dt_s,
                pY,
                pBUMPLESS,
                pADM_RATE,
                pADM_LEAK,
                pADM_MAX,
                sW,
                sHAS_W,
                sJ,
                sQ_OFF,
                sQD_OFF,
                T[8 * n + 12 :],
            )
            for j in range(n):
                q_ref[j] += S[s + sQ_OFF + j]
        for j in range(n):
            q_ref[j] = min(max(q_ref[j], q_min[j]), q_max[j])
            drift[j] = min(max(P[p + pDRIFT_GAIN] * (q_ref[j] - q[j]), -P[p + pDRIFT_MAX]), P[p + pDRIFT_MAX])
    else:
        for j in range(n):
            q_ref[j] = q[j]
    k = P[p + pLIMIT_GAIN]
    for j in range(n):
        raw[j] = qd_w[j] + drift[j]
        lo = max(-qd_max[j], k * (q_min[j] - q[j]))
        hi = min(qd_max[j], k * (q_max[j] - q[j]))
        qd[j] = min(max(raw[j], lo), hi)
        opp[j] = drift[j] if drift[j] * qd_w[j] < 0.0 else 0.0
        a_prev[j] = W[ja + j]
        qdw_prev[j] = qd_w[j]
        S[s + sQD_CMD + j] = qd[j]
        S[s + sDRIFT + j] = drift[j]
    count = int(S[s + sKEEPS])
    if count > 0:
        _kept_off(S, s + sKEEP, count, n, qd, 1.0, qd, False, qd)
        for j in range(n):
            qd[j] = min(max(qd[j], -qd_max[j]), qd_max[j])
        # The servo's position goal obeys too, judged by the room left where the goal is: it
        # advances no faster than allowed there and stops at the margin (held, it stays where
        # it was).  Judged where the robot is, it would ratchet on each time the robot swung
        # back, and the servo's integral would pull the robot in after it.
        before = expected  # free again: where the goal was sent last (else the joints)
        sent = S[s + sHAS_SENT] != 0.0
        for j in range(n):
            before[j] = S[s + sQREF_SENT + j] if sent else q[j]
            step[j] = q_ref[j] - before[j]
            lead[j] = before[j] - q[j]
        _kept_off(S, s + sKEEP, count, n, step, dt_s, lead, True, step)
        for j in range(n):
            q_ref[j] = before[j] + step[j]
    clipped = False
    for j in range(n):
        clipped = clipped or qd[j] != raw[j]
    if clipped or S[s + sLIMIT] != 0.0:
        m = P[p + pLIMIT_MARGIN]
        at = -1
        for j in range(n):
            if ((q_max[j] - q[j] < m) and qd_w[j] > 0.0) or ((q[j] - q_min[j] < m) and qd_w[j] < 0.0):
                at = j
                break
        flag(S, s + sLIMIT, at >= 0, ev, r, LIMIT_KEY, float(at), q[at] if at >= 0 else 0.0)
    for j in range(n):
        S[s + sQREF_SENT + j] = q_ref[j]
        out_qd[j] = qd[j]
        out_qref[j] = q_ref[j]
    S[s + sHAS_SENT] = 1.0


@kernel
def _yield(
    P, p, S, s, n, dt_s, pY, pBUMPLESS, pADM_RATE, pADM_LEAK, pADM_MAX, sW, sHAS_W, sJ, sQ_OFF, sQD_OFF, T
):
    """The reference offset that yields to the sensed excess wrist load (fading out when the
    robot holds nothing): ``q̇_off = rate · Jᵀw · Y − leak · q_off``, bounded.

    A redundant arm's offset also fades, over the bumpless time, along its self-motion (the
    part of it ``J⁺J`` leaves out): weighted by ``Y``, ``Jᵀw · Y`` turns the arm along its
    self-motion too, which moves no tool and so nothing else brings back; it grew until the
    drift correction saturated joint by joint and turned it into a squeeze (an iiwa pair's
    box, 9 N for 3 N, from a start moved by 1e-9 rad).  ``T``: 3n + 54 floats."""
    q_off, qd_off = S[s + sQ_OFF : s + sQ_OFF + n], S[s + sQD_OFF : s + sQD_OFF + n]
    bound = P[p + pADM_MAX]
    held = S[s + sHAS_W] != 0.0
    yielded = mat(T, 0, n, 1)
    for j in range(n):
        if held:
            tau = 0.0
            for i in range(6):
                tau += S[s + sJ + i * n + j] * S[s + sW + i]
            yielded[j, 0] = P[p + pADM_RATE] * tau * P[p + pY + j]
    if held and n > 6:
        J = mat(S, s + sJ, 6, n)
        twist = mat(T, n, 6, 1)
        for i in range(6):
            acc = 0.0
            for j in range(n):
                acc += J[i, j] * q_off[j]
            twist[i, 0] = acc
        moving = mat(T, 2 * n + 54, n, 1)
        dls(J, twist, 1e-12, moving, T[n + 6 :])  # the offset's part that moves the tool
        for j in range(n):
            yielded[j, 0] -= (q_off[j] - moving[j, 0]) / P[p + pBUMPLESS]
    for j in range(n):
        rate = yielded[j, 0] - P[p + pADM_LEAK] * q_off[j] if held else -q_off[j] / P[p + pBUMPLESS]
        new = min(max(q_off[j] + dt_s * rate, -bound), bound)
        qd_off[j] = (new - q_off[j]) / dt_s
        q_off[j] = new
