"""Sampling a trajectory given as floats (`smart.trajectory` writes them): the one
implementation of the paths' timing and geometry, for PATH's update and for Python alike.

``T``: ``[kind, duration, timing, ...]`` then, by kind, ``POSE``: start position (3) and
rotation (9, row-major), the straight move (3), the rotation vector (3); ``STOP``: start
position and rotation, the twist under way (6); ``OFFSET``: a ``POSE`` then the offset's
position (3) and rotation (9); ``JOINT``: the joint count, the start and the end joints.
A task sample is ``[p (3), R (9), v (3), ω (3)]``, a joint sample ``[q (n), q̇ (n)]``.
"""

from __future__ import annotations

import numpy as np

from smart.kernels.jit import kernel
from smart.kernels.kmath import copy3, exp3, mat3, rotate
from smart.kernels.views import mat

POSE, STOP, OFFSET, JOINT = range(4)  # a trajectory's kind, its first float
MIN_JERK, TRAPEZOIDAL = range(2)  # its timing, its third
TASK_SIZE = 33  # the floats of the largest task-space trajectory (OFFSET)


@kernel
def profile(timing: int, tau: float) -> tuple[float, float]:
    """``(s, ds/dτ)`` for the normalized time ``τ ∈ [0, 1]`` (clamped outside)."""
    if tau <= 0.0:
        return 0.0, 0.0
    if tau >= 1.0:
        return 1.0, 0.0
    if timing == MIN_JERK:
        t2 = tau * tau
        return t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - tau) ** 2
    acc = 1.0 / (0.25 * 0.75)  # peak speed 4/3 reached at τ = 0.25
    if tau < 0.25:
        return 0.5 * acc * tau * tau, acc * tau
    if tau > 0.75:
        r = 1.0 - tau
        return 1.0 - 0.5 * acc * r * r, acc * r
    return 0.5 * acc * 0.0625 + acc * 0.25 * (tau - 0.25), acc * 0.25


SAMPLE_SCRATCH = 15  # the room `sample` needs


@kernel
def sample(T: np.ndarray, t_s: float, out: np.ndarray, scratch: np.ndarray) -> None:
    """The trajectory ``T`` at ``t_s`` after its start, into ``out`` (``scratch``: room for
    `SAMPLE_SCRATCH` floats)."""
    kind, duration, timing = int(T[0]), T[1], int(T[2])
    if kind == JOINT:
        n = int(T[3])
        s, ds = profile(timing, t_s / duration)
        rate = ds / duration
        for i in range(n):
            dq = T[4 + n + i] - T[4 + i]
            out[i] = T[4 + i] + s * dq
            out[n + i] = rate * dq
        return
    R = mat(out, 3, 3, 3)
    R0 = mat(T, 6, 3, 3)
    tmp = mat(scratch, 0, 3, 3)
    w = scratch[9:12]
    if kind == STOP:
        tau = min(max(t_s / duration, 0.0), 1.0)
        s, _ = profile(MIN_JERK, tau)
        t2 = tau * tau
        g = duration * (tau - t2 * t2 * (2.5 - 3.0 * tau + t2))  # ∫ (1 − s) dt
        for i in range(3):
            out[i] = T[3 + i] + g * T[15 + i]
            w[i] = g * T[18 + i]
        exp3(w, tmp)
        mat3(tmp, R0, R)
        for i in range(6):
            out[12 + i] = (1.0 - s) * T[15 + i]
        return
    s, ds = profile(timing, t_s / duration)
    rate = ds / duration
    for i in range(3):
        out[i] = T[3 + i] + s * T[15 + i]
        out[12 + i] = rate * T[15 + i]
        out[15 + i] = rate * T[18 + i]
        w[i] = s * T[18 + i]
    if s == 0.0:
        copy3(R0, R)
    else:
        exp3(w, tmp)
        mat3(tmp, R0, R)
    if kind == OFFSET:  # a point rigidly attached: X = X_base · offset, v = v_base + ω × r
        r = scratch[12:15]
        rotate(R, T[21:24], r)
        mat3(R, mat(T, 24, 3, 3), tmp)
        copy3(tmp, R)
        om = out[15:18]
        out[12] += om[1] * r[2] - om[2] * r[1]
        out[13] += om[2] * r[0] - om[0] * r[2]
        out[14] += om[0] * r[1] - om[1] * r[0]
        for i in range(3):
            out[i] += r[i]
