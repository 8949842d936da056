"""WALL's update: a frictionless plane that pushes back with an implicit spring and damper
(it only dissipates), its touching point drawn slowly toward the forward pose.

Its layouts: `PARAMS`, `STATE`, `SCRATCH`.  Port: ``contact`` (UP).
"""

from __future__ import annotations

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORTS, S_OFF, TASK_REF, layout
from smart.kernels.views import part
from smart.waves import SQRT2

PARAMS = layout(
    "WallParams",
    normal=3,  # outward
    point=3,  # of the plane
    stiffness=1,
    damping=1,
    gain=1,  # how fast the touching point is drawn to the forward pose (1/s)
    w=6,  # the port's √B
)
STATE = layout("WallState", point=3, force=1, touching=1)  # the touching point; the push (N)
SCRATCH = layout("WallScratch", alpha=6)  # the velocity if there were no force
CONTACT_KEY = 0  # the event it raises


@kernel
def update(row, waves, refs, params, state, scratch, events, t_s, dt_s) -> None:
    p, s = row[P_OFF], row[S_OFF]
    a, b, slot = row[PORTS + PORT_A], row[PORTS + PORT_B], row[PORTS + PORT_SLOT]
    n, p0 = part(params, p, PARAMS.normal, 0), part(params, p, PARAMS.point, 0)
    K, damping, gain = (
        params[p + PARAMS.stiffness.at],
        params[p + PARAMS.damping.at],
        params[p + PARAMS.gain.at],
    )
    Wp = part(params, p, PARAMS.w, 0)
    x = part(state, s, STATE.point, 0)
    alpha_vec = part(scratch, 0, SCRATCH.alpha, 0)
    for i in range(6):
        alpha_vec[i] = SQRT2 * waves[a + i] / Wp[i]
    B = Wp[0] * Wp[0]
    delta = -(n[0] * (x[0] - p0[0]) + n[1] * (x[1] - p0[1]) + n[2] * (x[2] - p0[2]))
    kc = K * dt_s + damping
    # Force on the module along n: φ = −K δ⁺ + c u, with δ⁺ = δ − dt u and u = α − φ/B.
    alpha = n[0] * alpha_vec[0] + n[1] * alpha_vec[1] + n[2] * alpha_vec[2]
    phi = min((-K * delta + kc * alpha) / (1.0 + kc / B), 0.0)
    for i in range(6):
        f = phi * n[i] if i < 3 else 0.0
        waves[b + i] = waves[a + i] - SQRT2 * f / Wp[i]
    for i in range(3):
        x[i] += dt_s * (alpha_vec[i] - phi * n[i] / B)
    if refs[slot] != 0.0:
        for i in range(3):
            x[i] += gain * dt_s * (refs[slot + TASK_REF.p.at + i] - x[i])
    state[s + STATE.force.at] = -phi
    flag(state, s + STATE.touching.at, phi < 0.0, events, row, CONTACT_KEY, -phi, 0.0)
