"""DUAL-KIN's update: the paper's five steps, frame changes into the object's axes, the
three-port rigid junction, frame changes back; poses go forward to both grasps.

Its layouts: `PARAMS`, `STATE`, `SCRATCH`.  Ports: ``p`` (UP), ``n`` and ``t`` (DOWN).
"""

from __future__ import annotations

from smart.kernels.jit import kernel
from smart.kernels.kmath import mat3, rotate, rotate_t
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
from smart.kernels.views import mat

PARAMS = layout(
    "DualKinParams",
    junction=18 * 18,  # the rigid junction's scattering, in object axes
    frames=3 * 9,  # the rotation of the axes each port speaks in (p, n, t)
    g_p_inv=POSE_SIZE,  # the commanded point's offset in the object, inverted
    g_n=POSE_SIZE,  # the grasp offsets
    g_t=POSE_SIZE,
    X_n_inv=POSE_SIZE,  # the inverses of the frames n and t speak in
    X_t_inv=POSE_SIZE,
)
STATE = layout("DualKinState", R_obj=9)  # the object's orientation in the world
SCRATCH = layout("DualKinScratch", axes=3 * 9, a_obj=18, b_obj=18)  # `forward`'s first 21 before
JUNCTION, FRAMES, G_P_INV, G_N = PARAMS.junction.at, PARAMS.frames.at, PARAMS.g_p_inv.at, PARAMS.g_n.at
G_T, X_N_INV, X_T_INV = PARAMS.g_t.at, PARAMS.X_n_inv.at, PARAMS.X_t_inv.at
_REF_P, _REF_R, _REF_V = TASK_REF.p.at, TASK_REF.R.at, TASK_REF.twist.at


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    p, s = row[P_OFF], row[S_OFF]
    if refs[row[PORTS + PORT_SLOT]] != 0.0:
        forward(row, waves, refs, params, state, scratch, events, t_s, dt_s)
    R_obj = mat(state, s, 3, 3)
    S_obj = mat(params, p + JUNCTION, 18, 18)
    T = scratch
    for k in range(3):  # port axes → object axes: Q_k = R_objᵀ R_frame_k, at 9k
        Q, f = mat(T, 9 * k, 3, 3), p + FRAMES + 9 * k
        for i in range(3):
            for j in range(3):
                Q[i, j] = (
                    R_obj[0, i] * params[f + j]
                    + R_obj[1, i] * params[f + 3 + j]
                    + R_obj[2, i] * params[f + 6 + j]
                )
    a_obj, b_obj = T[SCRATCH.a_obj.at : SCRATCH.a_obj.at + 18], T[SCRATCH.b_obj.at : SCRATCH.b_obj.at + 18]
    for k in range(3):
        a = row[PORTS + PORT_WIDTH * k + PORT_A]
        for half in (0, 3):
            rotate(
                mat(T, 9 * k, 3, 3), waves[a + half : a + half + 3], a_obj[6 * k + half : 6 * k + half + 3]
            )
    for i in range(18):
        acc = 0.0
        for j in range(18):
            acc += S_obj[i, j] * a_obj[j]
        b_obj[i] = acc
    for k in range(3):
        b = row[PORTS + PORT_WIDTH * k + PORT_B]
        for half in (0, 3):
            rotate_t(
                mat(T, 9 * k, 3, 3), b_obj[6 * k + half : 6 * k + half + 3], waves[b + half : b + half + 3]
            )


@kernel
def forward(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    """From the commanded point's reference: the object's pose, and each grasp's pose and twist
    in its port's frame."""
    p, s = row[P_OFF], row[S_OFF]
    ps = row[PORTS + PORT_SLOT]
    xp = refs[ps + _REF_P : ps + _REF_P + 3]
    Rp = mat(refs, ps + _REF_R, 3, 3)
    v, w = refs[ps + _REF_V : ps + _REF_V + 3], refs[ps + _REF_V + 3 : ps + _REF_V + 6]
    R_obj = mat(state, s, 3, 3)
    mat3(Rp, mat(params, p + G_P_INV + 3, 3, 3), R_obj)
    T = scratch  # its intermediate values (21 floats)
    p_obj = T[0:3]
    rotate(Rp, params[p + G_P_INV : p + G_P_INV + 3], p_obj)
    for i in range(3):
        p_obj[i] += xp[i]
    pw, Rw, vw, tmp = T[3:6], mat(T, 6, 3, 3), T[15:18], T[18:21]
    for k, g, X_inv in ((1, G_N, X_N_INV), (2, G_T, X_T_INV)):
        out = row[PORTS + PORT_WIDTH * k + PORT_SLOT]
        rotate(R_obj, params[p + g : p + g + 3], pw)
        for i in range(3):
            pw[i] += p_obj[i]
            tmp[i] = pw[i] - xp[i]
        mat3(R_obj, mat(params, p + g + 3, 3, 3), Rw)
        vw[0] = v[0] + w[1] * tmp[2] - w[2] * tmp[1]
        vw[1] = v[1] + w[2] * tmp[0] - w[0] * tmp[2]
        vw[2] = v[2] + w[0] * tmp[1] - w[1] * tmp[0]
        Ri = mat(params, p + X_inv + 3, 3, 3)
        rotate(Ri, pw, refs[out + _REF_P : out + _REF_P + 3])
        for i in range(3):
            refs[out + _REF_P + i] += params[p + X_inv + i]
        mat3(Ri, Rw, mat(refs, out + _REF_R, 3, 3))
        rotate(Ri, vw, refs[out + _REF_V : out + _REF_V + 3])
        rotate(Ri, w, refs[out + _REF_V + 3 : out + _REF_V + 6])
        refs[out] = 1.0
