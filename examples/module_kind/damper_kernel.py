"""DAMPER's update: a viscous damper at the end of a chain, ``f = c·v`` axis by axis.

The template of a module kind's kernel (its module: `damper.py`).  A kernel's file holds:

- the layouts of its module's arrays, declared once from names and sizes (`layout`): the
  parameters (``PARAMS``), the state (``STATE``) and, if it needs room, its scratch
  (``SCRATCH``); the module fills them by name, the kernel reads them by name;
- ``update(row, waves, refs, params, state, scratch, events, t_s, dt_s)``, compiled
  (`kernel`): one tick of the module, reading its incoming waves and writing its outgoing ones
  (`smart.kernels` says what each argument holds).

Nothing else names the kind: its module names this file as its ``KERNEL``, which registers it,
and the network's dispatch is generated for every kernel registered.
"""

from __future__ import annotations

from smart.kernels.jit import kernel
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORTS, S_OFF, layout
from smart.kernels.views import part
from smart.waves import SQRT2

PARAMS = layout("DamperParams", damping=6, w=6)  # c per axis (N·s/m, N·m·s/rad); the port's √B
STATE = layout("DamperState", force=6)  # the force the damper takes, last tick


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    """``b = (B − c)/(B + c)·a``: the port moves at ``v = √2·a/(W·(1 + c/B))``, the damper takes
    ``f = c·v`` and reflects ``b = a − √2·f/W``; it absorbs ``c·v²`` ≥ 0, so it is passive."""
    p, s = row[P_OFF], row[S_OFF]
    a, b = row[PORTS + PORT_A], row[PORTS + PORT_B]
    c, w = part(params, p, PARAMS.damping, 0), part(params, p, PARAMS.w, 0)
    force = part(state, s, STATE.force, 0)
    for i in range(6):
        v = SQRT2 * waves[a + i] / w[i] / (1.0 + c[i] / (w[i] * w[i]))
        force[i] = c[i] * v
        waves[b + i] = waves[a + i] - SQRT2 * force[i] / w[i]
