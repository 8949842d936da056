"""Small-vector helpers: numpy's general routines cost tens of µs on 3-vectors at 1 kHz."""

from __future__ import annotations

import numpy as np


def clip(x: np.ndarray, lo: np.ndarray | float, hi: np.ndarray | float) -> np.ndarray:
    """``np.clip`` without its dispatch overhead (lo ≤ hi assumed)."""
    return np.minimum(np.maximum(x, lo), hi)
