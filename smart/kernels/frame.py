"""FRAME's update: waves and references re-expressed between the world and a robot's base.

Parameters: ``X_B_W`` (the world in the base frame): rotation (9, row-major), translation (3).
Ports: ``world`` (UP) first, ``base`` (DOWN).
"""

from __future__ import annotations

from smart.kernels.jit import kernel
from smart.kernels.kmath import mat3, rotate, rotate_t
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORT_WIDTH, PORTS
from smart.kernels.views import mat

_WORLD, _BASE = PORTS, PORTS + PORT_WIDTH


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    """``b_base = Q a_world``, ``b_world = Qᵀ a_base``, ``Q = diag(R, R)`` with ``R`` the world's
    axes in the base; the reference goes forward re-expressed."""
    Rm = mat(P, r[P_OFF], 3, 3)
    wa, wb = r[_WORLD + PORT_A], r[_WORLD + PORT_B]
    ba, bb = r[_BASE + PORT_A], r[_BASE + PORT_B]
    for k in (0, 3):
        rotate(Rm, W[wa + k : wa + k + 3], W[bb + k : bb + k + 3])
        rotate_t(Rm, W[ba + k : ba + k + 3], W[wb + k : wb + k + 3])
    forward(r, W, R, P, S, X, ev, t_s, dt_s)


@kernel
def forward(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    """The base-frame reference from the world's (none while the world has none)."""
    ws, bs = r[_WORLD + PORT_SLOT], r[_BASE + PORT_SLOT]
    if R[ws] == 0.0:
        return
    p = r[P_OFF]
    Rm = mat(P, p, 3, 3)
    rotate(Rm, R[ws + 1 : ws + 4], R[bs + 1 : bs + 4])
    for i in range(3):
        R[bs + 1 + i] += P[p + 9 + i]
    mat3(Rm, mat(R, ws + 4, 3, 3), mat(R, bs + 4, 3, 3))
    rotate(Rm, R[ws + 13 : ws + 16], R[bs + 13 : bs + 16])
    rotate(Rm, R[ws + 16 : ws + 19], R[bs + 16 : bs + 19])
    R[bs] = 1.0
