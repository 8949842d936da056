"""TELEOP: the head of a chain driven by an operator, who feels the network push back."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.events import Event, EventKind
from smart.kernels import teleop as kernel
from smart.kernels.layout import fill, floats, part, read_pose, write_pose
from smart.kernels.teleop import PARAMS, STATE
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space
from smart.waves import task_impedance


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


class OperatedHead(Protocol):
    """What a task asks of a teleoperated head, here (`Teleop`) or at a station elsewhere
    (`smart.remote.OperatorEnd`): its name, the operator's input, what the operator feels."""

    name: str

    @property
    def feedback_W(self) -> np.ndarray: ...

    @property
    def v_cmd(self) -> np.ndarray: ...

    def set_input(self, axes: np.ndarray, t_s: float) -> None: ...


class Teleop(Module):
    """Port ``out`` (DOWN, world axes): the port moves at the operator's twist less what the
    network's reaction takes off it; its pose, integrated from that motion, goes forward
    (`smart.kernels.teleop`).

    Give the input with `set_input` once a tick; ``feedback_W`` is the wrench the operator
    feels (what a force-reflecting hand controller renders): the force of the network
    on the operated point, against a push the network resists.
    """

    KIND = "TELEOP"
    KERNEL = kernel
    PASSIVE = False  # the operator is a source of energy

    def __init__(self, name: str, constants: TeleopConstants = TeleopConstants()) -> None:
        super().__init__(name)
        self.out = self._declare(
            PortSpec("out", 6, Role.DOWN, Space.TASK, "operated point, world axes"),
            task_impedance(constants.B_t, constants.B_r),
        )
        self.P = np.zeros(floats(PARAMS.total))
        self.S = np.zeros(floats(STATE.total))
        self.X = pin.SE3.Identity()
        self.set_constants(constants)

    def set_constants(self, constants: TeleopConstants) -> None:
        self.constants = c = constants
        self.out.set_impedance(task_impedance(c.B_t, c.B_r))
        fill(
            self.P,
            PARAMS,
            w_out=self.out.W,
            scale=[c.speed_m_per_s] * 3 + [c.turn_rad_per_s] * 3,
            accel=[c.accel_m_per_s2] * 3 + [c.turn_accel_rad_per_s2] * 3,
            deadband=c.deadband,
            deadman_s=c.deadman_s,
            feel_s=c.feel_s,
            push=[c.push_free_N, c.push_stall_N, c.twist_free_Nm, c.twist_stall_Nm],
        )

    @property
    def X(self) -> pin.SE3:
        """The operated point's pose (world)."""
        return read_pose(self.S, STATE.pose.at)

    @X.setter
    def X(self, X: pin.SE3) -> None:
        write_pose(self.S, STATE.pose.at, X)

    @property
    def v_cmd(self) -> np.ndarray:
        """The commanded twist, after dead-band, scaling and rate limit."""
        return part(self.S, STATE.v_cmd)

    @property
    def feedback_W(self) -> np.ndarray:
        """The wrench the operator feels (world axes)."""
        return part(self.S, STATE.feedback)

    @feedback_W.setter
    def feedback_W(self, f: np.ndarray) -> None:
        part(self.S, STATE.feedback)[:] = f

    def set_input(self, axes: np.ndarray, t_s: float) -> None:
        """The operator's input now: six axes in [-1, 1] (x y z, roll pitch yaw rates, world)."""
        axes = np.asarray(axes, dtype=float)
        if axes.shape != (6,) or not np.all(np.isfinite(axes)):
            self._flag(
                "input", True, EventKind.FAULT, t_s, f"operator input is not 6 finite numbers: {axes}", 0.0
            )
            return
        self._flag("input", False, EventKind.FAULT, t_s, "", 0.0)
        part(self.S, STATE.input)[:] = np.clip(axes, -1.0, 1.0)
        self.S[STATE.last_input.at], self.S[STATE.has_input.at] = t_s, 1.0

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        return dict(known)

    def init(self, states: Mapping[str, PortState]) -> None:
        st = states["out"]
        self.X = st.x
        self.v_cmd[:] = 0.0
        self.out.fwd.value = Reference(self.X, np.zeros(6))
        self.out.emit_state(PortState(self.X, np.zeros(6), st.f))

    def update(self, t_s: float, dt_s: float) -> None:
        self._run(kernel.update, t_s, dt_s)

    def kernel_event(self, key: int, v1: float, v2: float, t_s: float) -> None:
        self._events.append(Event(EventKind.DEADMAN, self.name, t_s, "no operator input: holding", 0.0))

    def _yield(self, v: np.ndarray, part: int) -> np.ndarray:
        """The commanded twist (``part`` 0) or turn (1), slowed by the push felt against it."""
        out = np.empty(3)
        kernel.slowed(self.P, 0, self.feedback_W, np.asarray(v, dtype=float), part, out)
        return out
