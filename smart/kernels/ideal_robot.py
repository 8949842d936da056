"""The ideal robot's step, compiled: the commanded velocity integrated exactly, stopped hard
at the joint limits."""

from __future__ import annotations

import numpy as np

from smart.kernels.jit import kernel


@kernel
def integrate(q, qd, qd_cmd, q_min, q_max, dt_s: float) -> bool:
    """``q ← clip(q + q̇_cmd·dt)``, ``q̇ ←`` what that moved per second, in place; False (and
    nothing changed) if the command is not finite."""
    n = q.shape[0]
    for j in range(n):
        if not np.isfinite(qd_cmd[j]):
            return False
    for j in range(n):
        q_new = min(max(qd_cmd[j] * dt_s + q[j], q_min[j]), q_max[j])
        qd[j] = (q_new - q[j]) / dt_s
        q[j] = q_new
    return True
