"""Small-matrix kernels: rotations (SO(3) exp and log), products and solves of a few rows.

Written as loops, so that they compile without a BLAS (numba's ``np.dot`` and
``np.linalg`` need scipy's) and cost nanoseconds on 3- to 7-vectors; the same
functions run as Python under ``NUMBA_DISABLE_JIT=1``.  Rotations are 3×3 arrays,
twists ``[v; ω]``.  What needs room for intermediate values takes it from a scratch
array ``T`` its caller lends (an allocation costs more than the arithmetic here).
"""

from __future__ import annotations

from math import atan2, cos, sin, sqrt

import numpy as np

from smart.kernels.jit import kernel
from smart.kernels.views import mat

_SMALL = 1e-9


@kernel
def exp3(w: np.ndarray, R: np.ndarray) -> None:
    """``R = exp([w]×)`` (Rodrigues), written into ``R``."""
    t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    t = sqrt(t2)
    if t < _SMALL:
        a, b = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        a, b = sin(t) / t, (1.0 - cos(t)) / t2
    x, y, z = w[0], w[1], w[2]
    R[0, 0] = 1.0 - b * (y * y + z * z)
    R[1, 1] = 1.0 - b * (x * x + z * z)
    R[2, 2] = 1.0 - b * (x * x + y * y)
    R[0, 1] = -a * z + b * x * y
    R[1, 0] = a * z + b * x * y
    R[0, 2] = a * y + b * x * z
    R[2, 0] = -a * y + b * x * z
    R[1, 2] = -a * x + b * y * z
    R[2, 1] = a * x + b * y * z


@kernel
def log3(R: np.ndarray, w: np.ndarray) -> None:
    """``w`` with ``exp([w]×) = R``, ``|w| ≤ π``, written into ``w``."""
    c = min(1.0, max(-1.0, 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)))
    vx, vy, vz = R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]
    s = 0.5 * sqrt(vx * vx + vy * vy + vz * vz)  # sin t
    t = atan2(s, c)
    if t < 1e-6:
        k = 0.5 + t * t / 12.0
        w[0], w[1], w[2] = k * vx, k * vy, k * vz
        return
    if c > -0.999:
        k = 0.5 * t / s
        w[0], w[1], w[2] = k * vx, k * vy, k * vz
        return
    # near π: the axis from the symmetric part, its sign from the antisymmetric one
    d = 1.0 - c
    ax = sqrt(max(0.0, (R[0, 0] - c) / d))
    ay = sqrt(max(0.0, (R[1, 1] - c) / d))
    az = sqrt(max(0.0, (R[2, 2] - c) / d))
    if ax >= ay and ax >= az:
        ay = (R[0, 1] + R[1, 0]) / (2.0 * d * ax)
        az = (R[0, 2] + R[2, 0]) / (2.0 * d * ax)
        if vx < 0.0:
            ax, ay, az = -ax, -ay, -az
    elif ay >= az:
        ax = (R[0, 1] + R[1, 0]) / (2.0 * d * ay)
        az = (R[1, 2] + R[2, 1]) / (2.0 * d * ay)
        if vy < 0.0:
            ax, ay, az = -ax, -ay, -az
    else:
        ax = (R[0, 2] + R[2, 0]) / (2.0 * d * az)
        ay = (R[1, 2] + R[2, 1]) / (2.0 * d * az)
        if vz < 0.0:
            ax, ay, az = -ax, -ay, -az
    n = sqrt(ax * ax + ay * ay + az * az)
    w[0], w[1], w[2] = t * ax / n, t * ay / n, t * az / n


@kernel
def rot_rel(A: np.ndarray, B: np.ndarray, out: np.ndarray) -> None:
    """``out = A Bᵀ`` (3×3): the rotation that carries ``B`` onto ``A``."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[j, 0] + A[i, 1] * B[j, 1] + A[i, 2] * B[j, 2]


@kernel
def mat3(A: np.ndarray, B: np.ndarray, out: np.ndarray) -> None:
    """``out = A B`` (3×3; ``out`` must be neither)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@kernel
def rotate(R: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """``out = R v`` (3; ``out`` must not be ``v``)."""
    for i in range(3):
        out[i] = R[i, 0] * v[0] + R[i, 1] * v[1] + R[i, 2] * v[2]


@kernel
def rotate_t(R: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """``out = Rᵀ v`` (3; ``out`` must not be ``v``)."""
    for i in range(3):
        out[i] = R[0, i] * v[0] + R[1, i] * v[1] + R[2, i] * v[2]


@kernel
def solve(A: np.ndarray, B: np.ndarray) -> None:
    """``B ← A⁻¹ B`` for a small square ``A`` (overwritten), by elimination with partial
    pivoting; ``B`` is n×k.  A singular ``A`` gives inf or NaN, as ``np.linalg`` would raise."""
    n = A.shape[0]
    k = B.shape[1]
    for c in range(n):
        p = c
        best = abs(A[c, c])
        for r in range(c + 1, n):
            if abs(A[r, c]) > best:
                best, p = abs(A[r, c]), r
        if p != c:
            for j in range(n):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            for j in range(k):
                B[c, j], B[p, j] = B[p, j], B[c, j]
        inv = 1.0 / A[c, c]
        for r in range(c + 1, n):
            f = A[r, c] * inv
            if f != 0.0:
                for j in range(c, n):
                    A[r, j] -= f * A[c, j]
                for j in range(k):
                    B[r, j] -= f * B[c, j]
    for c in range(n - 1, -1, -1):
        inv = 1.0 / A[c, c]
        for j in range(k):
            s = B[c, j]
            for r in range(c + 1, n):
                s -= A[c, r] * B[r, j]
            B[c, j] = s * inv


PLUS_SCRATCH, MINUS_SCRATCH = 18, 9  # the room `plus` and `minus` need in ``T``


@kernel
def plus(p: np.ndarray, R: np.ndarray, d: np.ndarray, p_out: np.ndarray, R_out: np.ndarray, T) -> None:
    """The pose ``(p, R)`` displaced by the world-axes twist ``d`` (translation, rotation
    vector): ``p + d_v``, ``exp(d_ω) R``.  The outputs may be the inputs."""
    E = mat(T, 0, 3, 3)
    exp3(d[3:6], E)
    tmp = mat(T, 9, 3, 3)
    mat3(E, R, tmp)
    copy3(tmp, R_out)
    for i in range(3):
        p_out[i] = p[i] + d[i]


@kernel
def minus(pa: np.ndarray, Ra: np.ndarray, pb: np.ndarray, Rb: np.ndarray, out: np.ndarray, T) -> None:
    """The world-axes displacement that carries pose ``b`` onto pose ``a``."""
    tmp = mat(T, 0, 3, 3)
    rot_rel(Ra, Rb, tmp)
    log3(tmp, out[3:6])
    for i in range(3):
        out[i] = pa[i] - pb[i]


@kernel
def dls(J: np.ndarray, rhs: np.ndarray, lam2: float, out: np.ndarray, T) -> None:
    """Damped least squares: ``out = Jᵀ (J Jᵀ + λ² I)⁻¹ rhs`` (``J`` m×n, ``rhs`` m×k), well
    defined at singularities; ``T`` holds ``m·(m + k)`` floats."""
    m, n = J.shape
    k = rhs.shape[1]
    A = mat(T, 0, m, m)
    for i in range(m):
        for j in range(i, m):  # symmetric: each product once, the same sums
            acc = 0.0
            for x in range(n):
                acc += J[i, x] * J[j, x]
            A[i, j] = A[j, i] = acc
        A[i, i] += lam2
    B = mat(T, m * m, m, k)
    for i in range(m):
        for j in range(k):
            B[i, j] = rhs[i, j]
    solve(A, B)
    for i in range(n):
        for j in range(k):
            acc = 0.0
            for x in range(m):
                acc += J[x, i] * B[x, j]
            out[i, j] = acc


@kernel
def gap(pa: np.ndarray, Ra: np.ndarray, pb: np.ndarray, Rb: np.ndarray) -> tuple[float, float]:
    """How far pose ``b`` is from pose ``a``: the distance (m) and the angle (rad)."""
    d = np.empty(6 + MINUS_SCRATCH)
    minus(pa, Ra, pb, Rb, d[:6], d[6:])
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), sqrt(d[3] * d[3] + d[4] * d[4] + d[5] * d[5])


@kernel
def tool_kinematics(Jw, R_i, p_i, C, H, J) -> None:
    """The tool pose ``H = [R | p]`` (3×4) and its Jacobian ``J`` (6×n, base axes, at the tool
    point) from Pinocchio's world-frame joint Jacobian ``Jw`` and the tool joint's placement
    ``R_i``, ``p_i``, as ``oMi · placement`` and ``getFrameJacobian(LOCAL_WORLD_ALIGNED)`` make
    them, operation for operation; ``C``: the tool frame's placement on its joint (rotation row
    by row, position) and which joints move it (`smart.geometry.kinematics.RobotModel.tool_placement`)."""
    for i in range(3):
        for j in range(3):
            H[i, j] = R_i[i, 0] * C[3 * 0 + j] + R_i[i, 1] * C[3 * 1 + j] + R_i[i, 2] * C[3 * 2 + j]
        H[i, 3] = p_i[i] + (R_i[i, 0] * C[9] + R_i[i, 1] * C[10] + R_i[i, 2] * C[11])
    px, py, pz = H[0, 3], H[1, 3], H[2, 3]
    for k in range(J.shape[1]):
        if C[12 + k] == 0.0:
            for i in range(6):
                J[i, k] = 0.0
            continue
        wx, wy, wz = Jw[3, k], Jw[4, k], Jw[5, k]
        J[0, k] = Jw[0, k] - (py * wz - pz * wy)
        J[1, k] = Jw[1, k] - (pz * wx - px * wz)
        J[2, k] = Jw[2, k] - (px * wy - py * wx)
        J[3, k], J[4, k], J[5, k] = wx, wy, wz


@kernel
def copy3(A: np.ndarray, out: np.ndarray) -> None:
    """``out = A`` (3×3), element by element (a slice assignment costs seconds to compile)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, j]
