"""HOLD's update: a zero-velocity flow source, ``b = −a``, passing the held pose forward.

Parameters: how many floats the held reference takes, then the reference as its slot keeps it
(flag, pose, zero velocity).  Port: ``out``.
"""

from __future__ import annotations

from smart.kernels.jit import kernel
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_DIM, PORT_SLOT, PORTS


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    a, b, slot, n = r[PORTS + PORT_A], r[PORTS + PORT_B], r[PORTS + PORT_SLOT], r[PORTS + PORT_DIM]
    for i in range(n):
        W[b + i] = -W[a + i]
    p = r[P_OFF]
    size = int(P[p])
    for i in range(size):
        R[slot + i] = P[p + 1 + i]
