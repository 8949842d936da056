"""Wave (scattering) variables: the one convention every port shares.

A port carries a wrench or joint torque ``f`` (acting on the module) and a
velocity ``v`` (of the port), with a positive diagonal impedance ``B`` and
``W = sqrt(B)``.  Waves are stored normalized:

    a = (W⁻¹ f + W v) / √2      incoming
    b = (W v − W⁻¹ f) / √2      outgoing
    power into the module  fᵀv = ½ (|a|² − |b|²)
"""

from __future__ import annotations

import numpy as np

SQRT2 = float(np.sqrt(2.0))


def task_impedance(B_t: float, B_r: float) -> np.ndarray:
    """Diagonal task-space impedance ``[B_t]*3 + [B_r]*3`` (N·s/m, N·m·s/rad)."""
    if B_t <= 0 or B_r <= 0:
        raise ValueError(f"impedances must be positive, got B_t={B_t}, B_r={B_r}")
    return np.array([B_t, B_t, B_t, B_r, B_r, B_r], dtype=float)


def waves_from_power(f: np.ndarray, v: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(a, b)`` for force ``f`` on the module and velocity ``v`` of the port."""
    W = np.sqrt(B)
    return (f / W + W * v) / SQRT2, (W * v - f / W) / SQRT2


def power_from_waves(a: np.ndarray, b: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(f, v)`` (force on the module, port velocity) from the two waves."""
    W = np.sqrt(B)
    return W * (a - b) / SQRT2, (a + b) / (SQRT2 * W)


def power_in(a: np.ndarray, b: np.ndarray) -> float:
    """Power flowing into the module through a port, ``½(|a|² − |b|²)`` (W)."""
    return 0.5 * (float(a @ a) - float(b @ b))
