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
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORT_WIDTH, PORTS, S_OFF, TASK_REF, layout
from smart.kernels.views import mat, part
from smart.waves import SQRT2

PARAMS = layout(
    "KbiParams",
    mass=6,  # mass and inertia
    stiffness=6,
    damping=6,
    limit=6,  # the spring's force and torque limits
    decay=1,  # how fast the inherited stretch is handed back (1/s)
    w_up=6,  # √B of up
    w_down=6,  # √B of down
)
STATE = layout(
    "KbiState",
    body_p=3,
    body_R=9,  # row by row
    vel=6,
    stretch=6,  # anchor ⊖ body
    offset=6,  # the stretch inherited at insertion, decaying
    anchor_p=3,
    anchor_R=9,
    force=6,  # the spring's
    saturated=1,
)
SCRATCH = layout(
    "KbiScratch",
    g=6,
    Bd=6,
    u0=6,
    ku=6,
    kc=6,
    Pv=6,
    F=6,
    Vm=6,
    u=6,
    spring=6,
    step=6,
    c=6,
    kmath=PLUS_SCRATCH,
)
SATURATED_KEY = 0
_UP, _DOWN = PORTS, PORTS + PORT_WIDTH
_BODY_P, _BODY_R, _ANCHOR_P, _ANCHOR_R = (
    STATE.body_p.at,
    STATE.body_R.at,
    STATE.anchor_p.at,
    STATE.anchor_R.at,
)
_REF_P, _REF_R, _REF_V = TASK_REF.p.at, TASK_REF.R.at, TASK_REF.twist.at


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
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    p, s = row[P_OFF], row[S_OFF]
    Mv, Kv, Cv, Fmax = (
        part(params, p, PARAMS.mass, 0),
        part(params, p, PARAMS.stiffness, 0),
        part(params, p, PARAMS.damping, 0),
        part(params, p, PARAMS.limit, 0),
    )
    Wu, Wd = part(params, p, PARAMS.w_up, 0), part(params, p, PARAMS.w_down, 0)
    ua, ub, us = row[_UP + PORT_A], row[_UP + PORT_B], row[_UP + PORT_SLOT]
    da, db, ds = row[_DOWN + PORT_A], row[_DOWN + PORT_B], row[_DOWN + PORT_SLOT]
    body_p, body_R = part(state, s, STATE.body_p, 0), mat(state, s + _BODY_R, 3, 3)
    anchor_p, anchor_R = part(state, s, STATE.anchor_p, 0), mat(state, s + _ANCHOR_R, 3, 3)
    V, e, offset = (
        part(state, s, STATE.vel, 0),
        part(state, s, STATE.stretch, 0),
        part(state, s, STATE.offset, 0),
    )
    h = 0.5 * dt_s
    g, Bd, u0, ku = (
        part(scratch, 0, SCRATCH.g, 0),
        part(scratch, 0, SCRATCH.Bd, 0),
        part(scratch, 0, SCRATCH.u0, 0),
        part(scratch, 0, SCRATCH.ku, 0),
    )
    kc, Pv, F, Vm = (
        part(scratch, 0, SCRATCH.kc, 0),
        part(scratch, 0, SCRATCH.Pv, 0),
        part(scratch, 0, SCRATCH.F, 0),
        part(scratch, 0, SCRATCH.Vm, 0),
    )
    u, spring, step = (
        part(scratch, 0, SCRATCH.u, 0),
        part(scratch, 0, SCRATCH.spring, 0),
        part(scratch, 0, SCRATCH.step, 0),
    )
    c, room = part(scratch, 0, SCRATCH.c, 0), part(scratch, 0, SCRATCH.kmath, 0)
    for i in range(6):
        ku[i] = 0.0
        g[i] = SQRT2 * Wd[i] * waves[da + i]  # f_down = g − B V_mid
        Bd[i] = Wd[i] * Wd[i]
    decay = params[p + PARAMS.decay.at]
    if refs[us] != 0.0:  # the anchor is the reference, plus what is left of the inherited offset
        keep = max(0.0, 1.0 - decay * dt_s)
        for i in range(6):
            offset[i] *= keep
        plus(
            refs[us + _REF_P : us + _REF_P + 3],
            mat(refs, us + _REF_R, 3, 3),
            offset,
            anchor_p,
            anchor_R,
            room,
        )
        minus(anchor_p, anchor_R, body_p, body_R, e, room)
        for i in range(6):
            u0[i] = refs[us + _REF_V + i] - decay * offset[i]
    else:  # the anchor moves with the upstream port
        for i in range(6):
            u0[i] = SQRT2 * waves[ua + i] / Wu[i]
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
    flag(state, s + STATE.saturated.at, saturated, events, row, SATURATED_KEY, top_f, top_m)
    for i in range(6):
        e[i] += dt_s * (u[i] - Vm[i])
    if refs[us] == 0.0:
        for i in range(6):
            step[i] = dt_s * u[i]
        plus(anchor_p, anchor_R, step, anchor_p, anchor_R, room)
    for i in range(6):
        step[i] = dt_s * Vm[i]
    plus(body_p, body_R, step, body_p, body_R, room)
    for i in range(6):
        V[i] = 2.0 * Vm[i] - V[i]
        state[s + STATE.force.at + i] = spring[i]
        waves[ub + i] = waves[ua + i] - SQRT2 * F[i] / Wu[i]
        waves[db + i] = SQRT2 * Wd[i] * Vm[i] - waves[da + i]
    for i in range(3):  # the body's pose and mid-step velocity go forward
        refs[ds + _REF_P + i] = body_p[i]
    for i in range(9):
        refs[ds + _REF_R + i] = state[s + _BODY_R + i]
    for i in range(6):
        refs[ds + _REF_V + i] = Vm[i]
    refs[ds] = 1.0
