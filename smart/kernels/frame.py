"""FRAME's update: waves and references re-expressed between the world and a robot's base.

Its layout: `PARAMS`.  Ports: ``world`` (UP) first, ``base`` (DOWN).
"""

from __future__ import annotations

from smart.kernels.jit import kernel
from smart.kernels.kmath import mat3, rotate, rotate_t
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORT_WIDTH, PORTS, TASK_REF, layout
from smart.kernels.views import mat

PARAMS = layout("FrameParams", R_BW=9, p_BW=3)  # the world in the base frame: rotation (row by row), origin
_WORLD, _BASE = PORTS, PORTS + PORT_WIDTH
_R_BW, _P_BW = PARAMS.R_BW.at, PARAMS.p_BW.at
_REF_P, _REF_R, _REF_V = TASK_REF.p.at, TASK_REF.R.at, TASK_REF.twist.at


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    """``b_base = Q a_world``, ``b_world = Qᵀ a_base``, ``Q = diag(R, R)`` with ``R`` the world's
    axes in the base; the reference goes forward re-expressed."""
    Rm = mat(params, row[P_OFF] + _R_BW, 3, 3)
    wa, wb = row[_WORLD + PORT_A], row[_WORLD + PORT_B]
    ba, bb = row[_BASE + PORT_A], row[_BASE + PORT_B]
    for k in (0, 3):
        rotate(Rm, waves[wa + k : wa + k + 3], waves[bb + k : bb + k + 3])
        rotate_t(Rm, waves[ba + k : ba + k + 3], waves[wb + k : wb + k + 3])
    forward(row, waves, refs, params, state, scratch, events, t_s, dt_s)


@kernel
def forward(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    """The base-frame reference from the world's (none while the world has none)."""
    ws, bs = row[_WORLD + PORT_SLOT], row[_BASE + PORT_SLOT]
    if refs[ws] == 0.0:
        return
    p = row[P_OFF]
    Rm = mat(params, p + _R_BW, 3, 3)
    rotate(Rm, refs[ws + _REF_P : ws + _REF_P + 3], refs[bs + _REF_P : bs + _REF_P + 3])
    for i in range(3):
        refs[bs + _REF_P + i] += params[p + _P_BW + i]
    mat3(Rm, mat(refs, ws + _REF_R, 3, 3), mat(refs, bs + _REF_R, 3, 3))
    v = _REF_V
    rotate(Rm, refs[ws + v : ws + v + 3], refs[bs + v : bs + v + 3])
    rotate(Rm, refs[ws + v + 3 : ws + v + 6], refs[bs + v + 3 : bs + v + 6])
    refs[bs] = 1.0
