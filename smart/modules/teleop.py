"""TELEOP: the head of a chain driven by an operator, who feels the network push back."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.events import EventKind
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space
from smart.waves import SQRT2, task_impedance


@dataclass(frozen=True)
class TeleopConstants:
    """How operator input (each axis in [-1, 1]) becomes a twist, and how the operator yields.

    The operator's hand is modelled as an admittance: a push-back felt along the
    motion beyond ``push_free_N`` slows it, and at ``push_stall_N`` it stops (the same
    for turning, in N·m).  What is felt includes the chain's drag in free motion (its
    apparent damping times the speed: about 70 N for one PUMA at 0.1 m/s), which the
    defaults leave below the first threshold.
    """

    B_t: float = 200.0
    B_r: float = 10.0
    speed_m_per_s: float = 0.1  # at full input
    turn_rad_per_s: float = 0.3
    deadband: float = 0.05  # input below this (per axis) is zero
    accel_m_per_s2: float = 0.5  # rate limit on the commanded twist
    turn_accel_rad_per_s2: float = 1.5
    deadman_s: float = 0.5  # no input for this long: the command eases to zero
    push_free_N: float = 100.0
    push_stall_N: float = 200.0
    twist_free_Nm: float = 10.0
    twist_stall_Nm: float = 40.0
    feel_s: float = 0.02  # time constant of the felt push (what a hand can follow)

    def __post_init__(self) -> None:
        positive = ("B_t", "B_r", "speed_m_per_s", "turn_rad_per_s", "accel_m_per_s2")
        positive += ("turn_accel_rad_per_s2", "deadman_s", "feel_s", "push_free_N", "twist_free_Nm")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ConstantsError(f"TELEOP: {name} must be > 0, got {getattr(self, name)}")
        if self.push_stall_N <= self.push_free_N or self.twist_stall_Nm <= self.twist_free_Nm:
            raise ConstantsError("TELEOP: a stall push must be larger than its free push")
        if not 0 <= self.deadband < 1:
            raise ConstantsError(f"TELEOP: deadband must be in [0, 1), got {self.deadband}")


class Teleop(Module):
    """Port ``out`` (DOWN, world axes): the port moves at the operator's twist less what the
    network's reaction takes off it; its pose, integrated from that motion, goes forward.

    Give the input with `set_input` once a tick; ``feedback_W`` is the wrench the operator
    feels (what a force-reflecting hand controller renders): the force of the network
    on the operated point, against a push the network resists.
    """

    KIND = "TELEOP"
    PASSIVE = False  # the operator is a source of energy

    def __init__(self, name: str, constants: TeleopConstants = TeleopConstants()) -> None:
        super().__init__(name)
        self.out = self._declare(
            PortSpec("out", 6, Role.DOWN, Space.TASK, "operated point, world axes"),
            task_impedance(constants.B_t, constants.B_r),
        )
        self.X = pin.SE3.Identity()
        self.v_cmd = np.zeros(6)  # the commanded twist, after dead-band, scaling and rate limit
        self.feedback_W = np.zeros(6)
        self._input = np.zeros(6)
        self._last_input_s: float | None = None
        self.now_s = 0.0
        self.set_constants(constants)

    def set_constants(self, constants: TeleopConstants) -> None:
        self.constants = constants
        c = constants
        self.out.set_impedance(task_impedance(c.B_t, c.B_r))
        self._scale = np.array([c.speed_m_per_s] * 3 + [c.turn_rad_per_s] * 3)
        self._accel = np.array([c.accel_m_per_s2] * 3 + [c.turn_accel_rad_per_s2] * 3)
        self._push = ((c.push_free_N, c.push_stall_N), (c.twist_free_Nm, c.twist_stall_Nm))

    def set_input(self, axes: np.ndarray, t_s: float) -> None:
        """The operator's input now: six axes in [-1, 1] (x y z, roll pitch yaw rates, world)."""
        axes = np.asarray(axes, dtype=float)
        if axes.shape != (6,) or not np.all(np.isfinite(axes)):
            self._flag(
                "input", True, EventKind.FAULT, t_s, f"operator input is not 6 finite numbers: {axes}", 0.0
            )
            return
        self._flag("input", False, EventKind.FAULT, t_s, "", 0.0)
        self._input = np.clip(axes, -1.0, 1.0)
        self._last_input_s = t_s

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        return dict(known)

    def init(self, states: Mapping[str, PortState]) -> None:
        st = states["out"]
        self.X = st.x
        self.v_cmd = np.zeros(6)
        self.out.fwd.value = Reference(self.X, np.zeros(6))
        self.out.emit_state(PortState(self.X, np.zeros(6), st.f))

    def _wanted(self, t_s: float) -> np.ndarray:
        """The twist the operator asks for: dead-band, scale; zero once the dead-man time passed."""
        idle = self._last_input_s is None or t_s - self._last_input_s > self.constants.deadman_s
        self._flag("deadman", idle, EventKind.DEADMAN, t_s, "no operator input: holding", 0.0)
        if idle:
            return np.zeros(6)
        u = self._input
        d = self.constants.deadband
        live = np.where(np.abs(u) > d, (np.abs(u) - d) / (1.0 - d) * np.sign(u), 0.0)
        return live * self._scale

    def update(self, t_s: float, dt_s: float) -> None:
        self.now_s = t_s
        step = self._accel * dt_s
        self.v_cmd = self.v_cmd + np.clip(self._wanted(t_s) - self.v_cmd, -step, step)
        p = self.out
        # What the network pushes back with: the incoming wave as a force, f + B·v = √2·W·a
        # (zero while the chain follows freely), smoothed to what a hand can feel.
        felt = SQRT2 * p.W * p.a
        self.feedback_W += min(1.0, dt_s / self.constants.feel_s) * (felt - self.feedback_W)
        v = np.concatenate([self._yield(self.v_cmd[:3], 0), self._yield(self.v_cmd[3:], 1)])
        p.b[:] = SQRT2 * p.W * v - p.a  # the port moves at v, as a PATH does
        R = pin.exp3(v[3:] * dt_s) @ self.X.rotation
        self.X = pin.SE3(R, self.X.translation + v[:3] * dt_s)
        p.fwd.value = Reference(self.X, v)

    def _yield(self, v: np.ndarray, part: int) -> np.ndarray:
        """The commanded twist (``part`` 0) or turn (1), slowed by the push felt against it."""
        speed = float(np.linalg.norm(v))
        if speed == 0.0:
            return v
        against = -float(self.feedback_W[3 * part : 3 * part + 3] @ v) / speed
        free, stall = self._push[part]
        return v * min(1.0, max(0.0, (stall - against) / (stall - free)))
