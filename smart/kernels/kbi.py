"""KBI's update: a virtual mass–spring–damper between its two ports, integrated by the
implicit midpoint rule, the spring saturated passively.

Parameters: mass and inertia (6), stiffness ``K`` (6), damping ``C`` (6), spring limits (6),
the inherited stretch's decay rate, ``W`` of ``up`` (6) and of ``down`` (6).
State: the body's pose (position 3, rotation 9), its velocity (6), the stretch (6), the
inherited offset (6), the anchor's pose (3 + 9), the spring force (6), saturated or not.
Ports: ``up`` (UP), ``down`` (DOWN).
"""

from __future__ import annotations

import numpy as np

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.kmath import PLUS_SCRATCH, minus, plus
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORT_WIDTH, PORTS, S_OFF
from smart.kernels.views import mat
from smart.modules.kbi import (
    ANCHOR_P,
    BODY_P,
    DECAY,
    FMAX,
    FORCE,
    OFFSET,
    SATURATED,
    STRETCH,
    VEL,
    W_DOWN,
    W_UP,
    C,
    K,
    M,
)
from smart.waves import SQRT2

BODY_R, ANCHOR_R = BODY_P + 3, ANCHOR_P + 3
SATURATED_KEY = 0
SCRATCH = 72 + PLUS_SCRATCH  # the room the update needs in the scratch it is lent
_UP, _DOWN = PORTS, PORTS + PORT_WIDTH


@kernel
def _solve(Mv, Pv, c, u0, ku, g, Bd, h, V, F, Vm, u) -> None:
    """Midpoint step of ``F = P + c (u − Vm)``, ``u = u0 − ku F``, ``M (Vm − V) = h (F + g − Bd Vm)``,
    axis by axis, into ``F``, ``Vm``, ``u``."""
    for i in range(6):
        den = 1.0 + c[i] * ku[i]
        F0 = (Pv[i] + c[i] * u0[i]) / den
        kv = c[i] / den
        hM = h / Mv[i]
        Vm[i] = (V[i] + hM * (F0 + g[i])) / (1.0 + hM * (Bd[i] + kv))
        F[i] = F0 - kv * Vm[i]
        u[i] = u0[i] - ku[i] * F[i]


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    p, s = r[P_OFF], r[S_OFF]
    Mv, Kv, Cv, Fmax = (
        P[p + M : p + M + 6],
        P[p + K : p + K + 6],
        P[p + C : p + C + 6],
        P[p + FMAX : p + FMAX + 6],
    )
    Wu, Wd = P[p + W_UP : p + W_UP + 6], P[p + W_DOWN : p + W_DOWN + 6]
    ua, ub, us = r[_UP + PORT_A], r[_UP + PORT_B], r[_UP + PORT_SLOT]
    da, db, ds = r[_DOWN + PORT_A], r[_DOWN + PORT_B], r[_DOWN + PORT_SLOT]
    body_p, body_R = S[s + BODY_P : s + BODY_P + 3], mat(S, s + BODY_R, 3, 3)
    anchor_p, anchor_R = S[s + ANCHOR_P : s + ANCHOR_P + 3], mat(S, s + ANCHOR_R, 3, 3)
    V, e, offset = S[s + VEL : s + VEL + 6], S[s + STRETCH : s + STRETCH + 6], S[s + OFFSET : s + OFFSET + 6]
    h = 0.5 * dt_s
    T = X  # the update's intermediate values (`SCRATCH` floats)
    g, Bd, u0, ku = T[0:6], T[6:12], T[12:18], T[18:24]
    kc, Pv, F, Vm, u, spring, step = T[24:30], T[30:36], T[36:42], T[42:48], T[48:54], T[54:60], T[60:66]
    c, scratch = T[66:72], T[72:]
    for i in range(6):
        ku[i] = 0.0
        g[i] = SQRT2 * Wd[i] * W[da + i]  # f_down = g − B V_mid
        Bd[i] = Wd[i] * Wd[i]
    decay = P[p + DECAY]
    if R[us] != 0.0:  # the anchor is the reference, plus what is left of the inherited offset
        keep = max(0.0, 1.0 - decay * dt_s)
        for i in range(6):
            offset[i] *= keep
        plus(R[us + 1 : us + 4], mat(R, us + 4, 3, 3), offset, anchor_p, anchor_R, scratch)
        minus(anchor_p, anchor_R, body_p, body_R, e, scratch)
        for i in range(6):
            u0[i] = R[us + 13 + i] - decay * offset[i]
    else:  # the anchor moves with the upstream port
        for i in range(6):
            u0[i] = SQRT2 * W[ua + i] / Wu[i]
            ku[i] = 1.0 / (Wu[i] * Wu[i])
    for i in range(6):
        kc[i] = Kv[i] * h + Cv[i]
        Pv[i] = Kv[i] * e[i]
    _solve(Mv, Pv, kc, u0, ku, g, Bd, h, V, F, Vm, u)
    saturated = False
    for i in range(6):
        spring[i] = Kv[i] * (e[i] + h * (u[i] - Vm[i]))
        saturated = saturated or abs(spring[i]) > Fmax[i] or abs(F[i]) > Fmax[i]
    if saturated:
        spring_sat = np.zeros(6, dtype=np.bool_)
        for i in range(6):
            spring_sat[i] = abs(spring[i]) > Fmax[i]
        # Past its limit the spring pushes with that limit; where the total would pass it too,
        # the force is held at the limit (the damper reduced, never reversed): both passive.
        capped = np.zeros(6, dtype=np.bool_)
        for i in range(6):
            capped[i] = abs(F[i]) > Fmax[i]
        for _ in range(7):  # each pass caps at least one more of the 6 axes, or ends
            for i in range(6):
                if capped[i]:
                    Pv[i], c[i] = np.sign(F[i]) * Fmax[i], 0.0
                elif spring_sat[i]:
                    Pv[i], c[i] = np.sign(spring[i]) * Fmax[i], Cv[i]
                else:
                    Pv[i], c[i] = Kv[i] * e[i], kc[i]
            _solve(Mv, Pv, c, u0, ku, g, Bd, h, V, F, Vm, u)
            over = False
            for i in range(6):
                if not capped[i] and abs(F[i]) > Fmax[i]:
                    capped[i] = True
                    over = True
            if not over:
                break
        for i in range(6):
            if spring_sat[i]:
                spring[i] = np.sign(spring[i]) * Fmax[i]
            else:
                spring[i] = Kv[i] * (e[i] + h * (u[i] - Vm[i]))
    top_f = max(abs(spring[0]), abs(spring[1]), abs(spring[2]))
    top_m = max(abs(spring[3]), abs(spring[4]), abs(spring[5]))
    flag(S, s + SATURATED, saturated, ev, r, SATURATED_KEY, top_f, top_m)
    for i in range(6):
        e[i] += dt_s * (u[i] - Vm[i])
    if R[us] == 0.0:
        for i in range(6):
            step[i] = dt_s * u[i]
        plus(anchor_p, anchor_R, step, anchor_p, anchor_R, scratch)
    for i in range(6):
        step[i] = dt_s * Vm[i]
    plus(body_p, body_R, step, body_p, body_R, scratch)
    for i in range(6):
        V[i] = 2.0 * Vm[i] - V[i]
        S[s + FORCE + i] = spring[i]
        W[ub + i] = W[ua + i] - SQRT2 * F[i] / Wu[i]
        W[db + i] = SQRT2 * Wd[i] * Vm[i] - W[da + i]
    for i in range(12):  # the body's pose and mid-step velocity go forward
        R[ds + 1 + i] = S[s + BODY_P + i]
    for i in range(6):
        R[ds + 13 + i] = Vm[i]
    R[ds] = 1.0
