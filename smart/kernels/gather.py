"""What a network's compiled tick copies in from outside before its modules run: each row of
``G`` (`smart.kernels.layout.gather_row`) names an array by its address and strides, and
where in the modules' state ``S`` its values go, row by row.

Measurements that live elsewhere (a robot's joints, Pinocchio's kinematics, a wrist's
squeeze) are read where they are, in the same call as the modules that use them, instead of
each being copied in by a Python call.
"""

from __future__ import annotations

from smart.kernels.ccall import f64_at
from smart.kernels.jit import kernel
from smart.kernels.layout import G_ADDRESS, G_COL_STEP, G_COLS, G_ROW_STEP, G_ROWS, G_TO


@kernel
def gather(G, state) -> None:
    """Each row of ``G``: its array's values, row by row, into ``S`` from its index on."""
    for k in range(G.shape[0]):
        g = G[k]
        at, to, row_step, col_step = g[G_ADDRESS], g[G_TO], g[G_ROW_STEP], g[G_COL_STEP]
        for i in range(g[G_ROWS]):
            for j in range(g[G_COLS]):
                state[to] = f64_at(at, i * row_step + j * col_step)
                to += 1
