"""The joint servo that realises ROBOT-JOINTS' velocity command in torque mode."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.geometry.kinematics import RobotModel


@dataclass(frozen=True)
class ServoGains:
    """Per-joint velocity gain ``K_d`` (N·m·s/rad or N·s/m) and position-integral gain ``K_i``.

    ``τ = g(q) + Jᵀh + K_d (q̇_cmd − q̇) + K_i ∫ (clip(q_ref) − q) dt``.
    """

    K_d: tuple[float, ...]
    K_i: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.K_d) != len(self.K_i) or min(self.K_d, default=0.0) <= 0 or min(self.K_i) < 0:
            raise ConstantsError("servo: K_d must be > 0 and K_i ≥ 0, one of each per joint")

    @classmethod
    def sized(
        cls,
        model: RobotModel,
        q: np.ndarray,
        dt_s: float,
        *,
        ratio: float = 0.1,
        integral_per_s: float = 40.0,
    ) -> ServoGains:
        """Gains sized to each joint's inertia ``M_ii`` at ``q``: ``K_d dt / M_ii = ratio``.

        At 1 ms a ratio well below 2 (the explicit-integration limit) keeps a
        light wrist stable; ``K_i = integral_per_s · K_d`` (with the drift
        correction of 20 s⁻¹, the position loop's poles are real).
        """
        if not 0 < ratio <= 0.5:
            raise ConstantsError(f"servo: ratio K_d·dt/M_ii must be in (0, 0.5], got {ratio}")
        M = pin.crba(model.model, model.data, q)
        K_d = ratio * np.diag(M) / dt_s
        return cls(tuple(float(k) for k in K_d), tuple(float(integral_per_s * k) for k in K_d))
