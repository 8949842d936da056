"""DUAL-KIN's update: the paper's five steps, frame changes into the object's axes, the
three-port rigid junction, frame changes back; poses go forward to both grasps.

Parameters (`smart.modules.dual_kin` lays them out): the junction in object axes (18×18),
the axes each port speaks in (3 rotations), the commanded point's offset inverted, the two
grasp offsets, the inverses of the frames of ``n`` and ``t`` (each pose: position 3,
rotation 9).  State: the object's orientation in the world.
Ports: ``p`` (UP), ``n`` and ``t`` (DOWN).
"""

from __future__ import annotations

from smart.kernels.jit import kernel
from smart.kernels.kmath import mat3, rotate, rotate_t
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORT_WIDTH, PORTS, S_OFF
from smart.kernels.views import mat
from smart.modules.dual_kin import FRAMES, G_N, G_P_INV, G_T, JUNCTION, X_N_INV, X_T_INV

SCRATCH = 63  # the room the update needs in the scratch it is lent


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    p, s = r[P_OFF], r[S_OFF]
    if R[r[PORTS + PORT_SLOT]] != 0.0:
        forward(r, W, R, P, S, X, ev, t_s, dt_s)
    R_obj = mat(S, s, 3, 3)
    S_obj = mat(P, p + JUNCTION, 18, 18)
    T = X  # the update's intermediate values (`SCRATCH`; `forward`, done before, 21 of them)
    for k in range(3):  # port axes → object axes: Q_k = R_objᵀ R_frame_k, at 9k
        Q, f = mat(T, 9 * k, 3, 3), p + FRAMES + 9 * k
        for i in range(3):
            for j in range(3):
                Q[i, j] = R_obj[0, i] * P[f + j] + R_obj[1, i] * P[f + 3 + j] + R_obj[2, i] * P[f + 6 + j]
    a_obj, b_obj = T[27:45], T[45:63]
    for k in range(3):
        a = r[PORTS + PORT_WIDTH * k + PORT_A]
        for half in (0, 3):
            rotate(mat(T, 9 * k, 3, 3), W[a + half : a + half + 3], a_obj[6 * k + half : 6 * k + half + 3])
    for i in range(18):
        acc = 0.0
        for j in range(18):
            acc += S_obj[i, j] * a_obj[j]
        b_obj[i] = acc
    for k in range(3):
        b = r[PORTS + PORT_WIDTH * k + PORT_B]
        for half in (0, 3):
            rotate_t(mat(T, 9 * k, 3, 3), b_obj[6 * k + half : 6 * k + half + 3], W[b + half : b + half + 3])


@kernel
def forward(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    """From the commanded point's reference: the object's pose, and each grasp's pose and twist
    in its port's frame."""
    p, s = r[P_OFF], r[S_OFF]
    ps = r[PORTS + PORT_SLOT]
    xp = R[ps + 1 : ps + 4]
    Rp = mat(R, ps + 4, 3, 3)
    v, w = R[ps + 13 : ps + 16], R[ps + 16 : ps + 19]
    R_obj = mat(S, s, 3, 3)
    mat3(Rp, mat(P, p + G_P_INV + 3, 3, 3), R_obj)
    T = X  # its intermediate values (21 floats)
    p_obj = T[0:3]
    rotate(Rp, P[p + G_P_INV : p + G_P_INV + 3], p_obj)
    for i in range(3):
        p_obj[i] += xp[i]
    pw, Rw, vw, tmp = T[3:6], mat(T, 6, 3, 3), T[15:18], T[18:21]
    for k, g, X_inv in ((1, G_N, X_N_INV), (2, G_T, X_T_INV)):
        out = r[PORTS + PORT_WIDTH * k + PORT_SLOT]
        rotate(R_obj, P[p + g : p + g + 3], pw)
        for i in range(3):
            pw[i] += p_obj[i]
            tmp[i] = pw[i] - xp[i]
        mat3(R_obj, mat(P, p + g + 3, 3, 3), Rw)
        vw[0] = v[0] + w[1] * tmp[2] - w[2] * tmp[1]
        vw[1] = v[1] + w[2] * tmp[0] - w[0] * tmp[2]
        vw[2] = v[2] + w[0] * tmp[1] - w[1] * tmp[0]
        Ri = mat(P, p + X_inv + 3, 3, 3)
        rotate(Ri, pw, R[out + 1 : out + 4])
        for i in range(3):
            R[out + 1 + i] += P[p + X_inv + i]
        mat3(Ri, Rw, mat(R, out + 4, 3, 3))
        rotate(Ri, vw, R[out + 13 : out + 16])
        rotate(Ri, w, R[out + 16 : out + 19])
        R[out] = 1.0
