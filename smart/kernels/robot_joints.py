"""ROBOT-JOINTS' update: the robot as a termination that reports what it really did, with
drift correction toward the forward reference, yielding to a squeeze, and its limits.

Its layouts, which grow with the joint count ``n``: `PARAMS`, `STATE`, `SCRATCH`.  Port:
``joint`` (UP).  The robot's measurements are gathered into the state before the tick
(`RobotJoints.sources`); the command it leaves is the robot's to read.
"""

from __future__ import annotations

import numpy as np

from smart.kernels.base import flag
from smart.kernels.handover import blend
from smart.kernels.jit import kernel
from smart.kernels.kmath import dls, tool_kinematics
from smart.kernels.layout import (
    JOINT_REF,
    P_OFF,
    PORT_A,
    PORT_B,
    PORT_DIM,
    PORT_SLOT,
    PORTS,
    S_OFF,
    N,
    extent,
    layout,
)
from smart.kernels.views import at, mat, part
from smart.waves import SQRT2

KEEP_CAPACITY = 48  # keep-off constraints at once (a clearance gives each robot 6 per other robot)
PARAMS = layout(
    "RobotJointsParams",
    w=N,  # √B
    qd_max=N,  # speed limits
    compliance=N,  # the servo compliance each joint yields by
    drift_gain=1,
    drift_max=1,
    limit_gain=1,  # the soft limits'
    limit_margin=1,  # the limit event's
    bumpless_s=1,  # the hand-over time
    adm_rate=1,  # the yield's rate, leak and bound
    adm_leak=1,
    adm_max=1,
    yields=1,  # whether the robot can sense a squeeze at all
    tool=12 + N,  # the tool frame on its joint (`RobotModel.tool_placement`)
)
STATE = layout(
    "RobotJointsState",
    q=N,  # the joints and speeds measured
    qd=N,
    w=6,  # the squeeze sensed
    has_w=1,  # whether the robot holds a part (with w, gathered from the robot)
    J=6 * N,
    Jw=6 * N,  # what J is found from, gathered: Pinocchio's world-frame Jacobian,
    R_i=9,  # the tool joint's rotation
    p_i=3,  # and position
    q_min=N,  # the limits in force
    q_max=N,
    a_prev=N,  # last tick's wave, request and opposing drift
    qdw_prev=N,
    opp=N,
    qd_cmd=N,  # the command and drift
    drift=N,
    qref_sent=N,  # the servo goal sent, and whether one was
    has_sent=1,
    last_x=N,  # the reference last seen, and whether
    last_v=N,
    has_last=1,
    handover=2 + N,  # armed, fading, offset
    q_off=N,  # the yield offset and its rate
    qd_off=N,
    fault=1,
    limit=1,
    out_qd=N,  # the command left for the robot: speeds and goal
    out_qref=N,
    keeps=1,  # the keep-off constraints in force: their count,
    keep=KEEP_CAPACITY * (N + 2),  # each one's opening per joint velocity (n), room and gain
)
YIELD_SCRATCH = layout("RobotJointsYield", yielded=N, twist=6, dls=N + 48, moving=N)  # `_yield`'s
SCRATCH = layout(
    "RobotJointsScratch",
    qd_w=N,  # the request, as joint speeds
    q_ref=N,
    drift=N,
    expected=N,  # where the last reference said the joints would be
    qd=N,  # the command, then as first asked
    raw=N,
    step=N,
    lead=N,
    H=12,  # the tool pose the squeeze is yielded at, [R | p]
    yield_=extent(YIELD_SCRATCH),
)
FAULT_KEY, LIMIT_KEY = 0, 1  # the events it raises


@kernel
def _kept_off(state, keep: int, count: int, n: int, v, dt_s: float, lead, has_lead: bool, out) -> None:
    """``v`` (or a step over ``dt_s``) slowed along its own direction until no keep-off
    constraint is broken (the room judged ``lead`` ahead of the joints, when given)."""
    scale = 1.0
    for c in range(count):
        g = state[keep + c * (n + 2) : keep + c * (n + 2) + n]
        room, gain = state[keep + c * (n + 2) + n], state[keep + c * (n + 2) + n + 1]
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


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    p, s = row[P_OFF], row[S_OFF]
    n = row[PORTS + PORT_DIM]
    ja, jb, js = row[PORTS + PORT_A], row[PORTS + PORT_B], row[PORTS + PORT_SLOT]
    pW, pQD_MAX, pY = at(PARAMS.w, n), at(PARAMS.qd_max, n), at(PARAMS.compliance, n)
    pDRIFT_GAIN, pDRIFT_MAX = at(PARAMS.drift_gain, n), at(PARAMS.drift_max, n)
    pLIMIT_GAIN, pLIMIT_MARGIN = at(PARAMS.limit_gain, n), at(PARAMS.limit_margin, n)
    pBUMPLESS, pADM_RATE = at(PARAMS.bumpless_s, n), at(PARAMS.adm_rate, n)
    pADM_LEAK, pADM_MAX = at(PARAMS.adm_leak, n), at(PARAMS.adm_max, n)
    pYIELDS, pTOOL = at(PARAMS.yields, n), at(PARAMS.tool, n)
    sQ, sQD, sW, sHAS_W = at(STATE.q, n), at(STATE.qd, n), at(STATE.w, n), at(STATE.has_w, n)
    sJ, sJW, sRI, sPI = at(STATE.J, n), at(STATE.Jw, n), at(STATE.R_i, n), at(STATE.p_i, n)
    sQ_MIN, sQ_MAX, sA_PREV = at(STATE.q_min, n), at(STATE.q_max, n), at(STATE.a_prev, n)
    sQDW_PREV, sOPP, sQD_CMD = at(STATE.qdw_prev, n), at(STATE.opp, n), at(STATE.qd_cmd, n)
    sDRIFT, sQREF_SENT, sHAS_SENT = at(STATE.drift, n), at(STATE.qref_sent, n), at(STATE.has_sent, n)
    sLAST_X, sLAST_V, sHAS_LAST = at(STATE.last_x, n), at(STATE.last_v, n), at(STATE.has_last, n)
    sH, sQ_OFF, sQD_OFF = at(STATE.handover, n), at(STATE.q_off, n), at(STATE.qd_off, n)
    sFAULT, sLIMIT = at(STATE.fault, n), at(STATE.limit, n)
    sOUT_QD, sOUT_QREF = at(STATE.out_qd, n), at(STATE.out_qref, n)
    sKEEPS, sKEEP = at(STATE.keeps, n), at(STATE.keep, n)
    Wj, qd_max = params[p + pW : p + pW + n], params[p + pQD_MAX : p + pQD_MAX + n]
    q, qd_meas = state[s + sQ : s + sQ + n], state[s + sQD : s + sQD + n]
    q_min, q_max = state[s + sQ_MIN : s + sQ_MIN + n], state[s + sQ_MAX : s + sQ_MAX + n]
    a_prev, qdw_prev, opp = (
        state[s + sA_PREV : s + sA_PREV + n],
        state[s + sQDW_PREV : s + sQDW_PREV + n],
        state[s + sOPP : s + sOPP + n],
    )
    out_qd, out_qref = state[s + sOUT_QD : s + sOUT_QD + n], state[s + sOUT_QREF : s + sOUT_QREF + n]
    # What the robot did answers last tick's request, clamped between 0 and that request.
    for j in range(n):
        w = qdw_prev[j]
        used = min(max(qd_meas[j] - opp[j], min(w, 0.0)), max(w, 0.0))
        waves[jb + j] = SQRT2 * Wj[j] * used - a_prev[j]
    # The new request.
    finite = True
    for j in range(n):
        finite = finite and np.isfinite(waves[ja + j])
    has_ref = refs[js] != 0.0
    ref_q, ref_qd = js + at(JOINT_REF.q, n), js + at(JOINT_REF.qd, n)
    if has_ref:
        for j in range(n):
            finite = finite and np.isfinite(refs[ref_q + j])
    if not finite:  # a non-finite input never reaches the robot: it holds
        flag(state, s + sFAULT, True, events, row, FAULT_KEY, 0.0, 0.0)
        for j in range(n):
            a_prev[j] = qdw_prev[j] = 0.0
            state[s + sQD_CMD + j] = 0.0
            out_qd[j] = 0.0
            out_qref[j] = q[j]
        return
    flag(state, s + sFAULT, False, events, row, FAULT_KEY, 0.0, 0.0)
    T = scratch
    qd_w, q_ref = part(T, 0, SCRATCH.qd_w, n), part(T, 0, SCRATCH.q_ref, n)
    drift, expected = part(T, 0, SCRATCH.drift, n), part(T, 0, SCRATCH.expected, n)
    qd, raw = part(T, 0, SCRATCH.qd, n), part(T, 0, SCRATCH.raw, n)
    step, lead = part(T, 0, SCRATCH.step, n), part(T, 0, SCRATCH.lead, n)
    for j in range(n):
        qd_w[j] = waves[ja + j] / Wj[j] / SQRT2
        drift[j] = 0.0
    if has_ref:
        for j in range(n):
            expected[j] = state[s + sLAST_X + j] + dt_s * state[s + sLAST_V + j]
        blend(
            refs[ref_q : ref_q + n],
            expected,
            state[s + sHAS_LAST] != 0.0,
            state[s + sH :],
            dt_s,
            params[p + pBUMPLESS],
            q_ref,
        )
        for j in range(n):
            state[s + sLAST_X + j] = q_ref[j]
            state[s + sLAST_V + j] = refs[ref_qd + j]
        state[s + sHAS_LAST] = 1.0
        if params[p + pADM_RATE] > 0.0 and params[p + pYIELDS] != 0.0:
            if state[s + sHAS_W] != 0.0:  # the Jacobian the squeeze is yielded along
                tool_kinematics(
                    mat(state, s + sJW, 6, n),
                    mat(state, s + sRI, 3, 3),
                    state[s + sPI : s + sPI + 3],
                    params[p + pTOOL : p + pTOOL + 12 + n],
                    mat(T, at(SCRATCH.H, n), 3, 4),
                    mat(state, s + sJ, 6, n),
                )
            _yield(
                params,
                p,
                state,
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
                part(T, 0, SCRATCH.yield_, n),
            )
            for j in range(n):
                q_ref[j] += state[s + sQ_OFF + j]
        for j in range(n):
            q_ref[j] = min(max(q_ref[j], q_min[j]), q_max[j])
            drift[j] = min(
                max(params[p + pDRIFT_GAIN] * (q_ref[j] - q[j]), -params[p + pDRIFT_MAX]),
                params[p + pDRIFT_MAX],
            )
    else:
        for j in range(n):
            q_ref[j] = q[j]
    k = params[p + pLIMIT_GAIN]
    for j in range(n):
        raw[j] = qd_w[j] + drift[j]
        lo = max(-qd_max[j], k * (q_min[j] - q[j]))
        hi = min(qd_max[j], k * (q_max[j] - q[j]))
        qd[j] = min(max(raw[j], lo), hi)
        opp[j] = drift[j] if drift[j] * qd_w[j] < 0.0 else 0.0
        a_prev[j] = waves[ja + j]
        qdw_prev[j] = qd_w[j]
        state[s + sQD_CMD + j] = qd[j]
        state[s + sDRIFT + j] = drift[j]
    count = int(state[s + sKEEPS])
    if count > 0:
        _kept_off(state, s + sKEEP, count, n, qd, 1.0, qd, False, qd)
        for j in range(n):
            qd[j] = min(max(qd[j], -qd_max[j]), qd_max[j])
        # The servo's position goal obeys too, judged by the room left where the goal is: it
        # advances no faster than allowed there and stops at the margin (held, it stays where
        # it was).  Judged where the robot is, it would ratchet on each time the robot swung
        # back, and the servo's integral would pull the robot in after it.
        before = expected  # free again: where the goal was sent last (else the joints)
        sent = state[s + sHAS_SENT] != 0.0
        for j in range(n):
            before[j] = state[s + sQREF_SENT + j] if sent else q[j]
            step[j] = q_ref[j] - before[j]
            lead[j] = before[j] - q[j]
        _kept_off(state, s + sKEEP, count, n, step, dt_s, lead, True, step)
        for j in range(n):
            q_ref[j] = before[j] + step[j]
    clipped = False
    for j in range(n):
        clipped = clipped or qd[j] != raw[j]
    if clipped or state[s + sLIMIT] != 0.0:
        m = params[p + pLIMIT_MARGIN]
        joint = -1
        for j in range(n):
            if ((q_max[j] - q[j] < m) and qd_w[j] > 0.0) or ((q[j] - q_min[j] < m) and qd_w[j] < 0.0):
                joint = j
                break
        flag(
            state,
            s + sLIMIT,
            joint >= 0,
            events,
            row,
            LIMIT_KEY,
            float(joint),
            q[joint] if joint >= 0 else 0.0,
        )
    for j in range(n):
        state[s + sQREF_SENT + j] = q_ref[j]
        out_qd[j] = qd[j]
        out_qref[j] = q_ref[j]
    state[s + sHAS_SENT] = 1.0


@kernel
def _yield(
    params,
    p,
    state,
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
    T,
):
    """The reference offset that yields to the sensed excess wrist load (fading out when the
    robot holds nothing): ``q̇_off = rate · Jᵀw · Y − leak · q_off``, bounded.

    A redundant arm's offset also fades, over the bumpless time, along its self-motion (the
    part of it ``J⁺J`` leaves out): weighted by ``Y``, ``Jᵀw · Y`` turns the arm along its
    self-motion too, which moves no tool and so nothing else brings back; it grew until the
    drift correction saturated joint by joint and turned it into a squeeze (an iiwa pair's
    box, 9 N for 3 N, from a start moved by 1e-9 rad).  ``T``: `YIELD_SCRATCH`."""
    q_off, qd_off = state[s + sQ_OFF : s + sQ_OFF + n], state[s + sQD_OFF : s + sQD_OFF + n]
    bound = params[p + pADM_MAX]
    held = state[s + sHAS_W] != 0.0
    yielded = mat(T, at(YIELD_SCRATCH.yielded, n), n, 1)
    for j in range(n):
        if held:
            tau = 0.0
            for i in range(6):
                tau += state[s + sJ + i * n + j] * state[s + sW + i]
            yielded[j, 0] = params[p + pADM_RATE] * tau * params[p + pY + j]
    if held and n > 6:
        J = mat(state, s + sJ, 6, n)
        twist = mat(T, at(YIELD_SCRATCH.twist, n), 6, 1)
        for i in range(6):
            acc = 0.0
            for j in range(n):
                acc += J[i, j] * q_off[j]
            twist[i, 0] = acc
        moving = mat(T, at(YIELD_SCRATCH.moving, n), n, 1)
        dls(
            J, twist, 1e-12, moving, part(T, 0, YIELD_SCRATCH.dls, n)
        )  # the offset's part that moves the tool
        for j in range(n):
            yielded[j, 0] -= (q_off[j] - moving[j, 0]) / params[p + pBUMPLESS]
    for j in range(n):
        rate = yielded[j, 0] - params[p + pADM_LEAK] * q_off[j] if held else -q_off[j] / params[p + pBUMPLESS]
        new = min(max(q_off[j] + dt_s * rate, -bound), bound)
        qd_off[j] = (new - q_off[j]) / dt_s
        q_off[j] = new
