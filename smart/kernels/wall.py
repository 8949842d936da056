"""WALL's update: a frictionless plane that pushes back with an implicit spring and damper
(it only dissipates), its touching point drawn slowly toward the forward pose.

Parameters (`smart.modules.wall`): the outward normal (3), a point of the plane (3), stiffness,
damping, drift gain, ``W`` of the port (6).  State: the touching point (3), the force (N),
touching or not.  Port: ``contact`` (UP).
"""

from __future__ import annotations

from smart.kernels.base import flag
from smart.kernels.jit import kernel
from smart.kernels.layout import P_OFF, PORT_A, PORT_B, PORT_SLOT, PORTS, S_OFF
from smart.modules.wall import CONTACT_KEY
from smart.waves import SQRT2


@kernel
def update(r, W, R, P, S, X, ev, t_s, dt_s) -> None:
    p, s = r[P_OFF], r[S_OFF]
    a, b, slot = r[PORTS + PORT_A], r[PORTS + PORT_B], r[PORTS + PORT_SLOT]
    n, p0 = P[p : p + 3], P[p + 3 : p + 6]
    K, damping, gain = P[p + 6], P[p + 7], P[p + 8]
    Wp = P[p + 9 : p + 15]
    x = S[s : s + 3]
    alpha_vec = X[0:6]  # the velocity if there were no force
    for i in range(6):
        alpha_vec[i] = SQRT2 * W[a + i] / Wp[i]
    B = Wp[0] * Wp[0]
    delta = -(n[0] * (x[0] - p0[0]) + n[1] * (x[1] - p0[1]) + n[2] * (x[2] - p0[2]))
    kc = K * dt_s + damping
    # Force on the module along n: φ = −K δ⁺ + c u, with δ⁺ = δ − dt u and u = α − φ/B.
    alpha = n[0] * alpha_vec[0] + n[1] * alpha_vec[1] + n[2] * alpha_vec[2]
    phi = min((-K * delta + kc * alpha) / (1.0 + kc / B), 0.0)
    for i in range(6):
        f = phi * n[i] if i < 3 else 0.0
        W[b + i] = W[a + i] - SQRT2 * f / Wp[i]
    for i in range(3):
        x[i] += dt_s * (alpha_vec[i] - phi * n[i] / B)
    if R[slot] != 0.0:
        for i in range(3):
            x[i] += gain * dt_s * (R[slot + 1 + i] - x[i])
    S[s + 3] = -phi
    flag(S, s + 4, phi < 0.0, ev, r, CONTACT_KEY, -phi, 0.0)
