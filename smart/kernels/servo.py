"""The robot side of a tick, compiled: the joint servo's torque law, with the watchdog of the
drives (a drive at its torque limit, losing ground, too long is a stalled drive).

Pinocchio's gravity and Jacobian and pybullet's calls stay in `smart.sim.sim_robot`, once per
robot per tick; this is the arithmetic between them.
"""

from __future__ import annotations

import numpy as np

from smart.kernels.jit import kernel


@kernel
def drives(saturated, qd, tau, counts, qd_prev, has_prev, stall_ticks: int) -> int:
    """Count, per joint, the ticks its drive has been at its limit without gaining: its joint
    not speeding up the way the drive pushes (a drive overpowered by its load, or blocked; a
    drive braking a heavy carriage at its limit slows it, tick by tick); the joint whose count
    reaches ``stall_ticks`` (-1: none).  ``has_prev[0]``: whether ``qd_prev`` holds last
    tick's speeds."""
    n = qd.shape[0]
    any_sat = False
    for j in range(n):
        any_sat = any_sat or saturated[j]
    if not any_sat:  # the usual case
        for j in range(n):
            counts[j] = 0.0
            qd_prev[j] = qd[j]
        has_prev[0] = 1.0
        return -1
    best, at = -1.0, -1
    for j in range(n):
        losing = saturated[j] and (has_prev[0] == 0.0 or (qd[j] - qd_prev[j]) * tau[j] <= 0.0)
        counts[j] = counts[j] + 1.0 if losing else 0.0
        qd_prev[j] = qd[j]
        if counts[j] > best:
            best, at = counts[j], j
    has_prev[0] = 1.0
    return at if best == stall_ticks else -1


@kernel
def short(servo, tau) -> bool:
    """Whether a drive gives all it can this step: at its limit, or off (a brake holds its
    joint); ``servo`` as `torque` lays it out, ``tau`` what it gave."""
    n = tau.shape[0]
    for j in range(n):
        cap = servo[3 * n + j] * servo[4 * n + j]
        if cap == 0.0 or abs(tau[j]) >= cap:
            return True
    return False


NOT_FINITE, NOT_MEASURED = -2, -3  # what `torque` returns for a command it refuses, for joint
# readings it cannot servo on


@kernel
def torque(
    q, qd, cmd_qd, cmd_q_ref, tau_ff, g, J, wrench_B, q_min, q_max, servo, dt_s, tau, stall_ticks: int
) -> int:
    """``τ = g(q) + K_d (q̇_cmd − q̇) + K_i ∫ (clip(q_ref) − q) + τ_ff + Jᵀ h``, clipped at each
    joint's effort (times what a faulty drive keeps; a drive switched off, effort 0, gives
    none), into ``tau``; the joint whose drive has
    stalled (-1: none); `NOT_MEASURED` or `NOT_FINITE` (nothing changed) for joint readings or
    a command with a value that is not finite.  ``wrench_B`` (``h``, base axes) is skipped when
    empty.  ``servo`` (`smart.sim.sim_robot` lays it out): ``K_d``, ``K_i``, the integral, the
    efforts, what each drive keeps, then the drives' watchdog (ticks saturated without gaining,
    last speeds, has speeds)."""
    n = q.shape[0]
    if not finite(q, qd):
        return NOT_MEASURED
    if not finite(cmd_qd, cmd_q_ref) or not finite(tau_ff, tau_ff):
        return NOT_FINITE
    K_d, K_i, integral = servo[:n], servo[n : 2 * n], servo[2 * n : 3 * n]
    effort, keeps = servo[3 * n : 4 * n], servo[4 * n : 5 * n]
    saturated = np.empty(n, dtype=np.bool_)
    for j in range(n):
        integral[j] += dt_s * (min(max(cmd_q_ref[j], q_min[j]), q_max[j]) - q[j])
        t = g[j] + K_d[j] * (cmd_qd[j] - qd[j]) + K_i[j] * integral[j] + tau_ff[j]
        if wrench_B.shape[0]:
            for i in range(6):
                t += J[i, j] * wrench_B[i]
        cap = effort[j] * keeps[j]
        saturated[j] = effort[j] > 0.0 and abs(t) >= cap  # a drive switched off (braked) is not watched
        tau[j] = min(max(t, -cap), cap)
    return drives(
        saturated, qd, tau, servo[5 * n : 6 * n], servo[6 * n : 7 * n], servo[7 * n : 7 * n + 1], stall_ticks
    )


@kernel
def encoders(q, prev, still, watched, qd_cmd, moving_rad_s: float, frozen_ticks: int) -> int:
    """Count, per joint watched (``watched`` not 0: a joint its brake holds is not), the ticks
    its reading has not changed by a single bit while it is asked to move; the joint whose
    count reaches ``frozen_ticks`` (-1: none).  ``prev``: last tick's readings, then this
    tick's; ``prev[n]`` whether there were any."""
    n = q.shape[0]
    first = prev[n] == 0.0
    at, best = -1, 0.0
    for j in range(n):
        same = not first and q[j] == prev[j]
        asked = abs(qd_cmd[j]) > moving_rad_s and watched[j] != 0.0
        still[j] = still[j] + 1.0 if same and asked else 0.0
        if still[j] > best:
            at, best = j, still[j]
        prev[j] = q[j]
    prev[n] = 1.0
    return at if best == frozen_ticks else -1


@kernel
def finite(a, b) -> bool:
    """Whether every value of ``a`` and ``b`` is finite."""
    ok = True
    for x in a:
        ok = ok and np.isfinite(x)
    for x in b:
        ok = ok and np.isfinite(x)
    return ok
