"""Small-vector helpers: numpy's general routines cost tens of µs on 3-vectors at 1 kHz."""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` for 3-vectors (``np.cross`` costs ~50 µs here, this ~1 µs)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def clip(x: np.ndarray, lo: np.ndarray | float, hi: np.ndarray | float) -> np.ndarray:
    """``np.clip`` without its dispatch overhead (lo ≤ hi assumed)."""
    return np.minimum(np.maximum(x, lo), hi)
