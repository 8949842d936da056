"""ROBOT-JOINTS: the robot as a termination, with drift correction and limits."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from math import isfinite

import numpy as np

from smart.errors import ConstantsError
from smart.events import EventKind
from smart.fastmath import clip
from smart.handover import Handover
from smart.module import Module
from smart.port import PortSpec, PortState, Role, Space
from smart.robot import JointCommand, Robot
from smart.waves import SQRT2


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
    its wrist (``load_excess_B()``) and states its servo gains
    (``servo_damping``), the reference yields to the squeeze,
    ``q̇_off = rate · Jᵀw / K_servo − leak · q_off``: robots holding one
    object give way to the force they exert on each other.

    It reports what the robot really did, against the command of the previous
    tick, with the reported velocity clamped joint by joint between 0 and the
    wave's request: ``|b_i| ≤ |a_i|``, passive whatever the servo does.  A
    blocked joint reflects its part of the motion fully.  A non-finite input
    never reaches the robot: it holds and raises a fault.
    """

    KIND = "ROBOT-JOINTS"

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
        m = robot.model
        self._q_min, self._q_max, self._qd_max = m.q_min.copy(), m.q_max.copy(), m.qd_max
        self._a_prev = np.zeros(n)
        self._qd_w_prev = np.zeros(n)
        self._opposing_prev = np.zeros(n)
        self.qd_cmd = np.zeros(n)
        self.drift = np.zeros(n)
        self.tau_ff: np.ndarray | None = None
        self._started = False  # init() ran: the port carries a reference of ours
        self._handover = Handover()
        self._last: tuple[np.ndarray, np.ndarray] | None = None
        self.q_off = np.zeros(n)
        self.qd_off = np.zeros(n)
        self._keep: list[tuple[np.ndarray, float, float]] = []  # the keep_off constraints in force
        self._q_ref_sent: np.ndarray | None = None
        K_d = getattr(robot, "servo_damping", None)
        # Yielding needs a wrist sensor and the servo's gains to be sized by.
        self._sense = getattr(robot, "load_excess_B", None) if K_d is not None else None
        self._servo_K_d = np.array(K_d if K_d is not None else [1.0] * n)
        self.set_constants(constants)

    def set_constants(self, constants: RobotJointsConstants) -> None:
        self.constants = constants
        self.joint.set_impedance(np.array(constants.B_joint))
        # Each joint yields in proportion to its servo's compliance: every joint's force loop
        # then crosses over at admittance_rate_per_s.
        self._Y = 1.0 / (constants.drift_gain_per_s * self._servo_K_d)

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        """Where the robot is commanded to be (its last reference, else where it is), how fast
        it moves, and the force its matched termination needs for that: ``f = B q̇``."""
        st = self.robot.measure()
        qd = np.array(st.qd, dtype=float)
        ref = self.joint.fwd.value
        started = ref is not None and self._started
        q = clip(ref.x, self._q_min, self._q_max) if started else np.array(st.q)
        return {"joint": PortState(q, qd, self.joint.B * qd)}

    def init(self, states: Mapping[str, PortState]) -> None:
        st = states["joint"]
        self.joint.emit_state(st)  # matched: b = 0
        self._a_prev = self.joint.incoming_for(st)
        self._qd_w_prev = np.array(st.v, dtype=float)
        self._opposing_prev = np.zeros(self.joint.dim)
        self.qd_cmd = np.array(st.v, dtype=float)
        self._started = True

    def update(self, t_s: float, dt_s: float) -> None:
        port = self.joint
        st = self.robot.measure()
        q = st.q
        # What the robot did answers last tick's request, clamped between 0 and that request.
        w = self._qd_w_prev
        used = np.minimum(np.maximum(st.qd - self._opposing_prev, np.minimum(w, 0.0)), np.maximum(w, 0.0))
        port.b[:] = SQRT2 * port.W * used - self._a_prev
        # The new request.
        a = port.a
        ref = port.fwd.value
        if not (isfinite(a.sum()) and (ref is None or isfinite(ref.x.sum()))):
            self._hold(t_s, "non-finite wave or reference")
            return
        if self._active_flags:
            self._flag("fault", False, EventKind.FAULT, t_s, "", 0.0)
        qd_w = port.W_inv * a / SQRT2
        c = self.constants
        if ref is not None:
            q_ref = self._reference(ref, dt_s)
            yielding = c.admittance_rate_per_s > 0.0 and self._sense is not None
            if yielding:
                q_ref = q_ref + self._admittance(q, dt_s)
            q_ref = clip(q_ref, self._q_min, self._q_max)
            drift = clip(c.drift_gain_per_s * (q_ref - q), -c.drift_max, c.drift_max)
        else:
            q_ref, drift = q, np.zeros_like(q)
        k = c.limit_gain_per_s
        raw = qd_w + drift
        qd = clip(
            raw,
            np.maximum(-self._qd_max, k * (self._q_min - q)),
            np.minimum(self._qd_max, k * (self._q_max - q)),
        )
        self._opposing_prev = drift * (drift * qd_w < 0.0)
        self._a_prev = a.copy()
        self._qd_w_prev = qd_w
        self.qd_cmd = qd
        self.drift = drift
        if self._keep:
            qd = clip(self._kept_off(qd), -self._qd_max, self._qd_max)
            # The servo's position goal obeys too, judged by the room left where the goal is: it
            # advances no faster than allowed there and stops at the margin (held, it stays where
            # it was).  Judged where the robot is, it would ratchet on each time the robot swung
            # back, and the servo's integral would pull the robot in after it.
            before = self._q_ref_sent if self._q_ref_sent is not None else q
            q_ref = before + self._kept_off(q_ref - before, dt_s, lead=before - q)
        if (qd != raw).any() or "limit" in self._active_flags:
            self._check_limits(t_s, q, qd_w)
        self._q_ref_sent = q_ref
        self.robot.command(JointCommand(qd, q_ref, self.tau_ff))

    def _check_limits(self, t_s: float, q: np.ndarray, qd_w: np.ndarray) -> None:
        """Raise JOINT_LIMIT when a joint at a position limit is asked to go on."""
        m = self.constants.limit_event_margin
        at_limit = ((self._q_max - q < m) & (qd_w > 0)) | ((q - self._q_min < m) & (qd_w < 0))
        j = int(np.argmax(at_limit))
        name = self.robot.model.joint_names[j]
        self._flag(
            "limit",
            bool(at_limit.any()),
            EventKind.JOINT_LIMIT,
            t_s,
            f"{self.robot.name} joint {name} at its limit (q = {q[j]:.4f})",
            float(q[j]),
        )

    def keep_off(self, constraints: list[tuple[np.ndarray, float, float]]) -> None:
        """Until the next call, for each ``(g, room, gain)``: a gap whose opening per joint
        velocity is ``g`` (m per rad or m) and which has ``room`` (m) left to its stop may close
        no faster than ``gain · room`` (1/s), and not at all once the room is gone; what asks
        for more is reflected, as at a joint limit."""
        self._keep = [(np.asarray(g, dtype=float), float(room), float(gain)) for g, room, gain in constraints]

    def _kept_off(self, qd: np.ndarray, dt_s: float = 1.0, lead: np.ndarray | None = None) -> np.ndarray:
        """``qd`` (or a step over ``dt_s``) slowed along its own direction until no keep_off
        constraint is broken: the robot slows and stops on its path, it does not swerve.
        ``lead`` is how far what moves (the servo's goal) is ahead of the measured joints: the
        room is judged there."""
        scale = 1.0
        for g, room, gain in self._keep:
            left = room if lead is None else room + float(g @ lead)
            allowed, closing = -gain * max(left, 0.0) * dt_s, float(g @ qd)
            if closing < allowed:
                scale = min(scale, allowed / closing)
        return qd * scale

    def restrict(self, joint: int, lower: float, upper: float) -> None:
        """Limits for this tick inside the robot's own (e.g. where another robot is): the soft
        limit and the passive clamp then hold the joint there, reflecting what pushes past."""
        m = self.robot.model
        self._q_min[joint] = min(max(lower, m.q_min[joint]), m.q_max[joint])
        self._q_max[joint] = max(min(upper, m.q_max[joint]), self._q_min[joint])

    def _admittance(self, q: np.ndarray, dt_s: float) -> np.ndarray:
        """The reference offset that yields to the sensed excess wrist load (zero without one)."""
        c = self.constants
        w = self._sense()
        if w is None:  # nothing held: the offset fades out over the hand-over time
            rate = -self.q_off / c.bumpless_time_s
        else:
            tau = self.robot.model.jacobian(q).T @ w
            rate = c.admittance_rate_per_s * tau * self._Y - c.admittance_leak_per_s * self.q_off
        q_off = clip(self.q_off + dt_s * rate, -c.admittance_max, c.admittance_max)
        self.qd_off = (q_off - self.q_off) / dt_s
        self.q_off = q_off
        return q_off

    def rewired(self) -> None:
        """Upstream changed: hand the reference over gently instead of jumping to the new one.

        The yield offset is folded into the old reference and so handed over too: the new
        network starts from where the robot really is, and the old squeeze is gone."""
        if self._last is not None:
            self._last = (self._last[0] + self.q_off, self._last[1])
        self.q_off = np.zeros_like(self.q_off)
        self._handover.arm()

    def _reference(self, ref, dt_s: float) -> np.ndarray:
        """The reference, plus the jump seen at a rewiring, fading out."""
        expected = None if self._last is None else self._last[0] + dt_s * self._last[1]
        x = self._handover.apply(np.asarray(ref.x), expected, dt_s, self.constants.bumpless_time_s)
        self._last = (x, np.asarray(ref.v))
        return x

    def _hold(self, t_s: float, why: str) -> None:
        st = self.robot.measure()
        self._flag("fault", True, EventKind.FAULT, t_s, f"{self.robot.name}: {why}; holding", 0.0)
        self._a_prev = np.zeros(self.joint.dim)
        self._qd_w_prev = np.zeros(self.joint.dim)
        self.qd_cmd = np.zeros(self.joint.dim)
        self.robot.command(JointCommand(np.zeros(self.joint.dim), np.array(st.q), None))
