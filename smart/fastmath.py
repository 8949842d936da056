"""Small-vector helpers: numpy's general routines cost tens of µs on 3-vectors at 1 kHz."""

from __future__ import annotations

import numpy as np
from numpy.linalg import _umath_linalg as _ul  # the solvers without per-call checks


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` for 3-vectors (``np.cross`` costs ~50 µs here, this ~1 µs)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def clip(x: np.ndarray, lo: np.ndarray | float, hi: np.ndarray | float) -> np.ndarray:
    """``np.clip`` without its dispatch overhead (lo ≤ hi assumed)."""
    return np.minimum(np.maximum(x, lo), hi)


def cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise ``a × b`` for (…, 3) arrays that broadcast."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A⁻¹ b`` for a small, well-conditioned square ``A`` (``np.linalg.solve`` without its checks)."""
    return _ul.solve1(A, b) if b.ndim == 1 else _ul.solve(A, b)
