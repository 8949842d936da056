"""HOLD's update: a zero-velocity flow source, ``b = −a``, passing the held pose forward.

Its layout: `PARAMS`, then the held reference as its slot keeps it (`TASK_REF`, `JOINT_REF`:
``PARAMS.floats`` of them, with zero velocity).  Port: ``out``.
"""

from __future__ import annotations

from smart.kernels.jit import kernel
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_DIM, PORT_SLOT, PORTS, layout

PARAMS = layout("HoldParams", floats=1)  # how many floats the held reference takes


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    a, b, slot, n = row[PORTS + PORT_A], row[PORTS + PORT_B], row[PORTS + PORT_SLOT], row[PORTS + PORT_DIM]
    for i in range(n):
        waves[b + i] = -waves[a + i]
    p = row[P_OFF]
    size = int(params[p + PARAMS.floats.at])
    held = p + PARAMS.total.size
    for i in range(size):
        refs[slot + i] = params[held + i]
