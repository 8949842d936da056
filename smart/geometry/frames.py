"""Rotations the cells and the modules are written with."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

DOWN = np.diag([1.0, -1.0, -1.0])  # a tool whose z axis points at the floor


def rotz(angle: float) -> np.ndarray:
    """The rotation by ``angle`` (rad) about the vertical."""
    return pin.exp3(np.array([0.0, 0.0, angle]))


def skew(d: np.ndarray) -> np.ndarray:
    """``[d]×``, so that ``skew(d) @ w == np.cross(d, w)``."""
    return np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
