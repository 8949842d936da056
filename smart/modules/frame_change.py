"""FRAME: a lossless change of axes between the world and a robot's base."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.kernels import frame as kernel
from smart.kernels.frame import PARAMS
from smart.kernels.layout import fill, floats
from smart.module import Module
from smart.port import PortSpec, PortState, Role, Space
from smart.waves import task_impedance


@dataclass(frozen=True)
class FrameChangeConstants:
    """``X_W_B``: the base frame's pose in the world.  Impedances must be isotropic per block."""

    X_W_B: pin.SE3
    B_t: float = 200.0
    B_r: float = 10.0


class FrameChange(Module):
    """``world`` (UP) and ``base`` (DOWN): ``b_base = Q a_world``, ``b_world = Qᵀ a_base``,
    ``Q = diag(Rᵀ, Rᵀ)``.  Orthogonal; poses and twists are re-expressed forward."""

    KIND = "FRAME"
    KERNEL = kernel

    def __init__(self, name: str, constants: FrameChangeConstants) -> None:
        super().__init__(name)
        B = task_impedance(constants.B_t, constants.B_r)
        self.world = self._declare(PortSpec("world", 6, Role.UP, Space.TASK, "world axes"), B)
        self.base = self._declare(PortSpec("base", 6, Role.DOWN, Space.TASK, "base axes"), B)
        self.set_constants(constants)

    def set_constants(self, constants: FrameChangeConstants) -> None:
        self.constants = constants
        B = task_impedance(constants.B_t, constants.B_r)
        self.world.set_impedance(B)
        self.base.set_impedance(B)
        self.X_B_W = constants.X_W_B.inverse()
        R = self.X_B_W.rotation
        self.Q = np.block([[R, np.zeros((3, 3))], [np.zeros((3, 3)), R]])
        self.P = np.zeros(floats(PARAMS.total))
        fill(self.P, PARAMS, R_BW=R.reshape(9), p_BW=self.X_B_W.translation)

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        st = known["base"]
        QT = self.Q.T
        return {
            "base": st,
            "world": PortState(self.constants.X_W_B * st.x, QT @ st.v, -(QT @ st.f)),
        }

    def init(self, states: Mapping[str, PortState]) -> None:
        super().init(states)
        self._run(kernel.forward)

    def update(self, t_s: float, dt_s: float) -> None:
        self._run(kernel.update, t_s, dt_s)
