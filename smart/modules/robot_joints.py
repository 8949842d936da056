"""ROBOT-JOINTS: the robot as a termination, with drift correction and limits."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from smart.errors import ConstantsError
from smart.events import Event, EventKind
from smart.fastmath import clip
from smart.kernels import robot_joints as kernel
from smart.kernels.layout import at, fill, floats, part
from smart.kernels.robot_joints import FAULT_KEY, KEEP_CAPACITY, PARAMS, STATE
from smart.module import Module
from smart.port import PortSpec, PortState, Role, Space
from smart.robot import Robot


@dataclass(frozen=True)
class RobotJointsConstants:
    """Joint impedance, drift-correction gain and bound, soft-limit gain (SI, per second)."""

    B_joint: tuple[float, ...]
    drift_gain_per_s: float = 20.0
    drift_max: float = 0.3
    limit_gain_per_s: float = 20.0
    limit_event_margin: float = 2e-3
    bumpless_time_s: float = 0.5
    admittance_rate_per_s: float = 0.0
    admittance_leak_per_s: float = 0.0
    admittance_max: float = 0.05

    def __post_init__(self) -> None:
        if min(self.B_joint, default=0.0) <= 0:
            raise ConstantsError("ROBOT-JOINTS: joint impedances must be positive")
        if self.drift_gain_per_s < 0 or self.drift_max < 0 or self.limit_gain_per_s <= 0:
            raise ConstantsError("ROBOT-JOINTS: gains must be ≥ 0 (limit gain > 0)")
        if self.admittance_rate_per_s < 0 or self.admittance_leak_per_s < 0 or self.admittance_max < 0:
            raise ConstantsError("ROBOT-JOINTS: admittance gain, leak and bound must be ≥ 0")


class RobotJoints(Module):
    """Asks the robot for the matched-termination velocity ``W⁻¹a/√2`` plus a bounded drift
    correction toward ``q_ref``, clipped at position (soft) and speed limits.

    With ``admittance_rate_per_s > 0`` and a robot that senses the squeeze on
    its wrist (``excess_load``) and states its servo gains
    (``servo_damping``), the reference yields to the squeeze,
    ``q̇_off = rate · Jᵀw / K_servo − leak · q_off``: robots holding one
    object give way to the force they exert on each other.

    It reports what the robot really did, against the command of the previous
    tick, with the reported velocity clamped joint by joint between 0 and the
    wave's request: ``|b_i| ≤ |a_i|``, passive whatever the servo does.  A
    blocked joint reflects its part of the motion fully.  A non-finite input
    never reaches the robot: it holds and raises a fault.  The update is
    `smart.kernels.robot_joints`.  Running in a network, it is bound to the robot's
    `JointIO`: the update reads the joints the robot measured and leaves its command
    where the robot's servo reads it; `prepare` senses the squeeze before it.  A joint the
    robot reports it cannot move (``robot.locked``: joint → where, a stalled drive's) is
    held there as at a limit: the group stops along what the joint allows.
    """

    KIND = "ROBOT-JOINTS"
    KERNEL = kernel

    def __init__(self, name: str, robot: Robot, constants: RobotJointsConstants) -> None:
        super().__init__(name)
        self.robot = robot
        n = robot.model.dof
        if len(constants.B_joint) != n:
            raise ConstantsError(
                f"ROBOT-JOINTS {name}: robot {robot.name} has {n} joints, "
                f"got {len(constants.B_joint)} impedances"
            )
        self.joint = self._declare(
            PortSpec("joint", n, Role.UP, Space.JOINT, "joint velocity request"),
            np.array(constants.B_joint),
        )
        self._n = n
        self.P = np.zeros(floats(PARAMS.total, n))
        self.S = np.zeros(floats(STATE.total, n))
        self.rebound()
        m = robot.model
        self._state(STATE.q_min)[:] = m.q_min
        self._state(STATE.q_max)[:] = m.q_max
        self._started = False  # init() ran: the port carries a reference of ours
        K_d = getattr(robot, "servo_damping", None)
        # Yielding needs a wrist sensor and the servo's gains to be sized by.
        self._sense: np.ndarray | None = getattr(robot, "excess_load", None) if K_d is not None else None
        self._servo_K_d = np.array(K_d if K_d is not None else [1.0] * n)
        # Joints the robot cannot move (a stalled drive), and where: held there as at a limit.
        self._locked: Mapping[int, float] | None = getattr(robot, "locked", None)
        self.set_constants(constants)

    def set_constants(self, constants: RobotJointsConstants) -> None:
        self.constants = c = constants
        self.joint.set_impedance(np.array(c.B_joint))
        fill(
            self.P,
            PARAMS,
            self._n,
            w=self.joint.W,
            qd_max=self.robot.model.qd_max,
            # Each joint yields in proportion to its servo's compliance: every joint's force
            # loop then crosses over at admittance_rate_per_s.
            compliance=1.0 / (c.drift_gain_per_s * self._servo_K_d),
            drift_gain=c.drift_gain_per_s,
            drift_max=c.drift_max,
            limit_gain=c.limit_gain_per_s,
            limit_margin=c.limit_event_margin,
            bumpless_s=c.bumpless_time_s,
            adm_rate=c.admittance_rate_per_s,
            adm_leak=c.admittance_leak_per_s,
            adm_max=c.admittance_max,
            yields=float(self._sense is not None),
            tool=self.robot.model.tool_placement,
        )

    def _state(self, field) -> np.ndarray:
        """The state's ``field`` (of `STATE`), a view."""
        return part(self.S, field, self._n)

    @property
    def qd_cmd(self) -> np.ndarray:
        """The joint velocity asked of the robot this tick, before keep-offs."""
        return self._state(STATE.qd_cmd)

    @property
    def drift(self) -> np.ndarray:
        return self._state(STATE.drift)

    @property
    def q_off(self) -> np.ndarray:
        """How far the reference yields to the squeeze."""
        return self._state(STATE.q_off)

    @property
    def qd_off(self) -> np.ndarray:
        return self._state(STATE.qd_off)

    # -- around the compiled update ---------------------------------------------------
    def rebound(self) -> None:
        self._q, self._qd = self._state(STATE.q), self._state(STATE.qd)
        self._out = (self._state(STATE.out_qd), self._state(STATE.out_qref))

    def attach(self) -> None:
        """Bind the robot's joint signals to this module's state (see `JointIO`)."""
        io = self.robot.io
        io.bind(self._q, self._qd, *self._out, io.tau_ff)

    def _yields(self) -> bool:
        return self._sense is not None and self.constants.admittance_rate_per_s > 0.0

    def measurements(self) -> list:
        """Pinocchio's kinematics at the joints measured, when it yields to a squeeze (shared
        with the robot's other modules); the joints the robot cannot move held where they are."""
        kinematics = [self.robot.model.kinematics_updater(self._q)] if self._yields() else []
        return kinematics + ([self._hold_locked] if self._locked is not None else [])

    def sources(self) -> list[tuple[np.ndarray, int]]:
        """The squeeze the robot senses and whether it holds a part (`excess_load`: 7 floats),
        and Pinocchio's kinematics, when it can yield; else nothing: the robot writes its
        joints where the update reads them."""
        if self._sense is None:
            return []
        n = self._n
        Jw, R_i, p_i = self.robot.model.kinematics_sources()
        return [
            (self._sense, at(STATE.w, n)),
            (Jw, at(STATE.Jw, n)),
            (R_i, at(STATE.R_i, n)),
            (p_i, at(STATE.p_i, n)),
        ]

    def _hold_locked(self) -> None:
        for j in self._locked or ():
            self.restrict(j, -np.inf, np.inf)

    def prepare(self) -> None:
        """What `measurements` names, for an update run alone."""
        for measure in self.measurements():
            measure()

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        """Where the robot is commanded to be (its last reference, else where it is), how fast
        it moves, and the force its matched termination needs for that: ``f = B q̇``."""
        st = self.robot.measure()
        qd = np.array(st.qd, dtype=float)
        ref = self.joint.fwd.value
        started = ref is not None and self._started
        q = clip(ref.x, self._state(STATE.q_min), self._state(STATE.q_max)) if started else np.array(st.q)
        return {"joint": PortState(q, qd, self.joint.B * qd)}

    def init(self, states: Mapping[str, PortState]) -> None:
        st = states["joint"]
        self.joint.emit_state(st)  # matched: b = 0
        self._state(STATE.a_prev)[:] = self.joint.incoming_for(st)
        self._state(STATE.qdw_prev)[:] = st.v
        self._state(STATE.opp)[:] = 0.0
        self._state(STATE.qd_cmd)[:] = st.v
        self._started = True

    def update(self, t_s: float, dt_s: float) -> None:
        self.attach()
        self.prepare()
        self._run(kernel.update, t_s, dt_s)

    def kernel_event(self, key: int, v1: float, v2: float, t_s: float) -> None:
        r = self.robot
        if key == FAULT_KEY:
            self._events.append(
                Event(
                    EventKind.FAULT, self.name, t_s, f"{r.name}: non-finite wave or reference; holding", 0.0
                )
            )
        else:
            joint = r.model.joint_names[int(v1)]
            msg = f"{r.name} joint {joint} at its limit (q = {v2:.4f})"
            self._events.append(Event(EventKind.JOINT_LIMIT, self.name, t_s, msg, v2))

    def keep_off(self, constraints: list[tuple[np.ndarray, float, float]]) -> None:
        """Until the next call, for each ``(g, room, gain)``: a gap whose opening per joint
        velocity is ``g`` (m per rad or m) and which has ``room`` (m) left to its stop may close
        no faster than ``gain · room`` (1/s), and not at all once the room is gone; what asks
        for more is reflected, as at a joint limit."""
        if len(constraints) > KEEP_CAPACITY:
            raise ConstantsError(
                f"ROBOT-JOINTS {self.name}: {len(constraints)} keep-off constraints at once, "
                f"more than the {KEEP_CAPACITY} it has room for"
            )
        n, first = self._n, at(STATE.keep, self._n)
        for i, (g, room, gain) in enumerate(constraints):
            k = first + i * (n + 2)
            self.S[k : k + n] = g
            self.S[k + n], self.S[k + n + 1] = room, gain
        self.S[at(STATE.keeps, n)] = len(constraints)

    def restrict(self, joint: int, lower: float, upper: float) -> None:
        """Limits for this tick inside the robot's own (e.g. where another robot is): the soft
        limit and the passive clamp then hold the joint there, reflecting what pushes past."""
        m = self.robot.model
        lo = self._state(STATE.q_min)
        hi = self._state(STATE.q_max)
        if self._locked and joint in self._locked:  # it cannot move: only where it is
            lower = upper = self._locked[joint]
        lo[joint] = min(max(lower, m.q_min[joint]), m.q_max[joint])
        hi[joint] = max(min(upper, m.q_max[joint]), lo[joint])

    def rewired(self) -> None:
        """Upstream changed: hand the reference over gently instead of jumping to the new one.

        The yield offset is folded into the old reference and so handed over too: the new
        network starts from where the robot really is, and the old squeeze is gone."""
        if self.S[at(STATE.has_last, self._n)]:
            self._state(STATE.last_x)[:] += self.q_off
        self.q_off[:] = 0.0
        self.S[at(STATE.handover, self._n)] = 1.0  # arm the hand-over
