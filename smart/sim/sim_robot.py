"""A robot in the pybullet cell: the `Robot` interface over a torque-controlled multibody."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
import pinocchio as pin

from smart.errors import SimError
from smart.geometry.kinematics import RobotModel
from smart.gravity import G_W
from smart.robot import JointCommand, JointIO, JointState
from smart.sim.bullet_capi import BulletAPI
from smart.sim.joint_watch import JointWatch
from smart.sim.quiet_pybullet import pb
from smart.sim.servo import ServoGains


class SimRobot:
    """Measures joints after each physics step and realises the last command with its servo.

    A command with a non-finite value is never applied: the robot holds where it
    is and ``faults`` says why.  A frozen encoder (`JointWatch`) puts the brakes on: the
    robot stops and ignores commands from then on, since its servo can no longer be
    trusted, unless a partner holds the same part: then the world reads that joint through
    the partner and the part (``lost_joint``, ``lost_why``) and the robot keeps servoing.
    A stalled drive leaves its joint to the network as at a limit, where it is
    (``locked``: ROBOT-JOINTS holds it there, so a group stops along what the joint
    allows), and that joint's brake engages once the joint is still, or at once if its load
    overpowers it; the other joints keep servoing.  Holding a part with others, a drive at
    its limit or a joint under its brake has the group's torques found together
    (`smart.sim.group_drive`: `add_torques`, `brake_with`).
    ``wrench_ff_W`` is the wrench (world axes, at the tool point) the servo adds by
    feedforward: its share of a held payload's weight.  ``excess_load`` is what its wrist
    senses of a squeeze: the internal force in its load (base axes; moments left out: they
    come from the wrist's own compliance, and yielding to them would let the held part's
    orientation wander), from the wrist sensors of every robot holding the same part, then 1
    while it holds a part (7 floats, written by the world after each physics step).

    ``frozen`` and ``effort_scale`` are where faults are injected: joints whose
    encoder keeps reporting one value, and what is left of each drive's torque.
    ``shares_rebundled`` counts, over every robot, the payload shares that changed a robot's
    bundle: with `JointIO.bindings`, what tells a world its robots' bundles are to be made again.

    With ``api`` (`smart.sim.bullet_capi`) the joints are read and the torques sent by
    compiled calls on pybullet's C API, else through its Python module: the same calls.
    """

    shares_rebundled: ClassVar[int] = 0

    def __init__(
        self,
        name: str,
        model: RobotModel,
        body: int,
        joint_ids: list[int],
        tool_link: int,
        X_W_B: pin.SE3,
        gains: ServoGains,
        client: int,
        api: BulletAPI | None = None,
    ) -> None:
        self.name = name
        self.model = model
        self.body = body
        self.joint_ids = joint_ids
        self.tool_link = tool_link
        self.X_W_B = X_W_B
        self.gains = gains
        self._client = client
        self.servo_damping = gains.K_d
        n = model.dof
        # The servo's constants and state, for `smart.kernels.servo.torque`: K_d, K_i, the
        # integral, the efforts, what each drive keeps (a fault lowers it), the drives' watchdog.
        self._servo = np.concatenate(
            [gains.K_d, gains.K_i, np.zeros(n), model.effort, np.ones(n), np.zeros(2 * n + 1)]
        )
        self._integral = self._servo[2 * n : 3 * n]
        self.effort_scale = self._servo[4 * n : 5 * n]
        self.io = JointIO(np.zeros(n))
        from smart.kernels import servo  # here, not at the top: `smart check` never loads numba
        from smart.kernels.jit import Bound

        self._kernel = servo
        self._torque = Bound(servo.torque)
        self._short = Bound(servo.short)
        self._api = api
        self._g = model.data.g  # Pinocchio's gravity, updated in place at each call
        from smart.kernels import bullet

        self._bullet = bullet
        if api is not None:
            self._c_body = (api.table, api.handle, body)  # what each C call starts with
            self._joints = np.array(joint_ids, dtype=np.int64)
            self._dofs = np.array([pb.getJointInfo(body, j, physicsClientId=client)[4] for j in joint_ids])
            self._buf = np.zeros(bullet.JOINT_STATE_DOUBLES)
            self._sense = Bound(bullet.sense_joints)
            self._drive = Bound(bullet.drive)
            self._send_torques = Bound(bullet.send_torques)
        from smart.kernels.kmath import tool_kinematics

        # The tick's kinematics (Pinocchio's views), the tool on its joint, room for H and J.
        self._kinematics = (
            *model.kinematics_sources(),
            model.tool_placement,
            np.zeros((3, 4)),
            np.zeros((6, n)),
        )
        self._tool_kinematics = Bound(tool_kinematics)
        self._bundled = -1  # the joint signals' revision the bundle was made for (-1: make it)
        self._wrench_B = _NONE
        self.drop_share()
        self.excess_load = np.zeros(7)  # the world gives it a row of its own array
        self.tau = np.zeros(n)
        self.faults: list[str] = []  # since the world last collected them
        self.braked = ""  # why the brakes are on ('' while servoing)
        self.measuring = True  # False once an encoder is found faulty
        self.frozen: dict[int, float] = {}
        self.lost_joint, self.lost_why = -1, ""  # a frozen encoder's joint, and what was found
        self.locked: dict[int, float] = {}  # joints a stalled drive left where they are
        self._braking: tuple[float, bytes] | None = None  # the brakes' share and joints last sent
        self._stall: tuple[int, int, float] | None = None  # a stalled joint due its brake: ticks left, speed
        self.watch = JointWatch(name, list(model.joint_names))
        self._watch, self._limits = self.watch.arrays, self.watch.encoder_limits
        self._stall_ticks = self.watch.limits.stall_ticks
        moving, frozen_ticks = self._limits
        # `kernels.cell`: its body, stall ticks, frozen ticks, tool link, whether it holds a part with others
        self._ids = np.array([body, self._stall_ticks, frozen_ticks, -1, 0], dtype=np.int64)
        # Its tool's position and rotation (world), read with its joints while it holds a part.
        self.tool_W, self.tool_R = np.zeros(3), np.eye(3)
        self._link_buf = np.zeros(self._bullet.LINK_STATE_DOUBLES)
        self._moving = np.array([moving])
        model.model.gravity.linear = X_W_B.rotation.T @ G_W
        self.read()
        self.hold_here()

    # -- the Robot interface ---------------------------------------------------
    def measure(self) -> JointState:
        return JointState(self.io.q, self.io.qd)

    def command(self, cmd: JointCommand) -> None:
        self.io.set(cmd)

    # -- the simulator side ------------------------------------------------------
    def read(self) -> None:
        """The joints after a physics step, watched; a stalled joint's brake when it is still."""
        self._read()
        if self._stall is not None:
            self._settle_stall()

    def _read(self) -> None:
        io = self.io
        q, qd = io.q, io.qd
        watching = not (self.braked or self.lost_joint >= 0)
        if self._api is not None:  # one compiled call; the watch in it unless an encoder is dead
            j = self._sense.call(*self._c_body, self.arrays(), *self._limits, watching and not self.frozen)
            if not self.frozen:
                self.after_read(j)
                return
        else:
            states = pb.getJointStates(self.body, self.joint_ids, physicsClientId=self._client)
            q[:] = [s[0] for s in states]
            qd[:] = [s[1] for s in states]
            if self._ids[3] >= 0:
                self._read_tool_pose()
        for j, value in self.frozen.items():  # a dead encoder: no count, so no speed either
            q[j], qd[j] = value, 0.0
        if watching:
            j, why = self.watch.encoders(q, io.qd_cmd)
            if j >= 0:
                self._lost(j, why)

    def read_tool(self, on: bool) -> None:
        """Read its tool's pose with its joints from now on (``tool_W``, ``tool_R``), or not."""
        self._ids[3] = self.tool_link if on else -1
        if on:  # where it is now, until the next read
            self._read_tool_pose()

    def _read_tool_pose(self) -> None:
        """Its tool's pose where the last physics step left it, through pybullet's module."""
        state = pb.getLinkState(self.body, self.tool_link, physicsClientId=self._client)
        self.tool_W[:] = state[4]
        self.tool_R[:] = _rotation(state[5])

    def after_read(self, j: int) -> None:
        """What its compiled read and watch found (`smart.kernels.bullet.sense_joints`), acted on."""
        if j == self._bullet.READ_FAILED:
            raise SimError(f"robot '{self.name}': pybullet did not answer with its joint states")
        if j >= 0:
            self._lost(j, self.watch.frozen(j, self.io.q, self.io.qd_cmd))

    @property
    def compiled_io(self) -> bool:
        """Whether it calls pybullet through its C API (compiled), not its Python module."""
        return self._api is not None

    def arrays(self):
        """Its arrays as the compiled calls take them (`smart.kernels.robot_io.RobotIO`), made
        again once its joint signals are bound to other arrays or its payload share changes."""
        io = self.io
        if self._bundled != io.revision:
            from smart.kernels.robot_io import RobotIO

            m = self.model
            self._bundle = RobotIO(
                self._joints, self._dofs, self._buf, io.q, io.qd, io.qd_cmd, io.q_ref, io.tau_ff,
                *self._watch, self._g, self._wrench_B, m.q_min, m.q_max, self._servo, self.tau,
                *self._kinematics, self._ids, self._moving, m.kinematics_q,
                self._link_buf, self.tool_W, self.tool_R,
            )  # fmt: skip
            self._bundled = io.revision
        return self._bundle

    def _lost(self, j: int, why: str) -> None:
        """Joint ``j``'s encoder is not to be trusted: the world reads it through a partner, or
        puts the brakes on."""
        self.measuring = False
        self.lost_joint, self.lost_why = j, why

    def servo_torque(self, dt_s: float) -> np.ndarray:
        """The torque for this step, clipped at the joints' effort limits (`smart.kernels.servo`):
        Pinocchio's gravity (and kinematics, for the payload share) at the measured joints; with
        pybullet's C API, sent too."""
        self.before_drive()
        if self._api is not None:
            j = self._drive.call(*self._c_body, self.arrays(), dt_s, self._stall_ticks)
        else:
            m, io = self.model, self.io
            J = self._kinematics[-1]
            if self._ff_active:
                m.update_kinematics(io.q)
                self._tool_kinematics.call(*self._kinematics)
            args = (io.q, io.qd, io.qd_cmd, io.q_ref, io.tau_ff, self._g, J, self._wrench_B, m.q_min, m.q_max)
            j = self._torque.call(*args, self._servo, dt_s, self.tau, self._stall_ticks)
        return self.after_drive(j, dt_s)

    def before_drive(self) -> bool:
        """Pinocchio's gravity at the measured joints (in place, where the bundle has it); whether
        it is nominal: servoing and measuring as it should through pybullet's C API, no brakes,
        no dead or lost encoder, no stalled drive being settled, no fault to report.  (The
        tick's kinematics, for a payload share, are usually there already: the network's
        modules of the robot brought them to its joints; the drive says when they are not.)"""
        m = self.model
        pin.computeGeneralizedGravity(m.model, m.data, self.io.q)
        return (
            self._api is not None
            and not (self.braked or self.frozen or self.faults)
            and self.lost_joint < 0
            and self._stall is None
        )

    def after_drive(self, j: int, dt_s: float) -> np.ndarray:
        """What the torque law returned (`smart.kernels.servo.torque`), acted on: the torque."""
        if j == -1:
            return self.tau
        if j == self._bullet.STALE_KINEMATICS:
            self.model.update_kinematics(self.io.q)
            return self.servo_torque(dt_s)
        k = self._kernel
        if j == k.NOT_MEASURED:  # nothing to servo on: no torque, and the brakes
            self.tau[:] = 0.0
            self.brake(f"{self.name}: joint readings not finite")
            if self._api is not None:
                self._send_torques.call(*self._c_body, self._dofs, self.tau)
            return self.tau
        if j == k.NOT_FINITE:  # a hold where the joints are is finite: they read finite
            self.faults.append(f"{self.name}: non-finite command refused; holding")
            self.io.hold()
            return self.servo_torque(dt_s)
        self._stalled(j)
        return self.tau

    def _stalled(self, j: int) -> None:
        """Joint ``j``'s drive cannot keep up: held where it is, its brake due (`_settle_stall`)."""
        brake = "its brake on once it is still (at once if it speeds up)"
        self.faults.append(f"{self.watch.stalled(j, self.tau)}; held there, {brake}")
        self.locked[j] = float(self.io.q[j])
        self._stall = (j, self.watch.limits.brake_within_ticks, abs(float(self.io.qd[j])))

    def _settle_stall(self) -> None:
        """A stalled joint's brake, once the joint is still, or speeds up (its load overpowers
        its drive: it will not come to rest on its own), or its time is up."""
        j, left, was = self._stall  # type: ignore[misc]
        speed = abs(float(self.io.qd[j]))
        if self.watch.limits.still_rad_s <= speed <= was and left > 1:
            self._stall = (j, left - 1, speed)
            return
        self._stall = None
        self._servo[3 * self.model.dof + j] = 0.0  # its drive off: no torque, no watch
        self.watch.unwatch(j)
        self.locked[j] = float(self.io.q[j])
        self.brake_with(1.0)

    @property
    def torque_caps_Nm(self) -> np.ndarray:
        """What each drive can give now: its effort times what a fault left it (0: off)."""
        n = self.model.dof
        return self._servo[3 * n : 4 * n] * self._servo[4 * n : 5 * n]

    @property
    def drives_off(self) -> np.ndarray:
        """The joints whose drive is off: their brake holds them (bools)."""
        n = self.model.dof
        return self._servo[3 * n : 4 * n] == 0.0

    def brake_with(self, share: float) -> None:
        """Its brakes on joints whose drive is off hold with ``share`` of their holding torque
        (its joints' effort) this step: what its group can follow (`smart.sim.group_drive`).
        pybullet keeps a motor's setting from step to step: the same brakes at the same share
        are not sent again."""
        off = self.drives_off
        key = (share, off.tobytes())
        if key == self._braking:
            return
        self._braking = key
        for j in np.flatnonzero(off):
            pb.setJointMotorControl2(
                self.body,
                self.joint_ids[j],
                pb.VELOCITY_CONTROL,
                targetVelocity=0.0,
                force=share * float(self.model.effort[j]),
                physicsClientId=self._client,
            )

    def hold_with_others(self, grouped: bool) -> None:
        """Whether it holds a part with others: a drive of it falling short then stops the cell's
        one call before the step, for the group to be driven together (`smart.sim.group_drive`)."""
        self._ids[4] = int(grouped)

    def short(self) -> bool:
        """Whether a drive of it gave all it can this step (at its limit, or off)."""
        return bool(self._short.call(self._servo, self.tau))

    def add_torques(self, delta_Nm: np.ndarray) -> None:
        """``tau`` changed by ``delta_Nm`` for the step its torques were sent for (pybullet adds
        the torques sent for a step, until it steps)."""
        self.tau += delta_Nm
        if self._api is not None:
            self._send_torques.call(*self._c_body, self._dofs, np.ascontiguousarray(delta_Nm))
            return
        pb.setJointMotorControlArray(
            self.body,
            self.joint_ids,
            pb.TORQUE_CONTROL,
            forces=delta_Nm.tolist(),
            physicsClientId=self._client,
        )

    @property
    def wrench_ff_W(self) -> np.ndarray:
        return self._wrench_ff_W

    def take_share(self, w_W: np.ndarray, w_B: np.ndarray) -> None:
        """Its share of a held payload: ``w_W`` (world axes) and the same in base axes, ``w_B``
        (kept as given: the world updates them in place)."""
        self._wrench_ff_W = w_W
        self._ff_active = bool(w_W.any())
        self._share_B(w_B if self._ff_active else _NONE)

    def drop_share(self) -> None:
        """No share of a payload (it holds nothing)."""
        self._wrench_ff_W, self._ff_active = np.zeros(6), False
        self._share_B(_NONE)

    def _share_B(self, w_B: np.ndarray) -> None:
        if w_B is not self._wrench_B:
            self._wrench_B, self._bundled = w_B, -1
            SimRobot.shares_rebundled += 1

    def brake(self, why: str) -> None:
        """Engage the brakes (each holds up to the joint's rated torque) and stop servoing."""
        self.braked = why
        self.faults.append(f"{why}; brakes on")
        pb.setJointMotorControlArray(
            self.body,
            self.joint_ids,
            pb.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(self.joint_ids),
            forces=self.model.effort.tolist(),
            physicsClientId=self._client,
        )

    def forget_api(self) -> None:
        """From now on through pybullet's Python module (the connection is closing)."""
        self._api = None

    def apply(self, dt_s: float) -> None:
        """Servo for the next physics step (nothing once the brakes are on)."""
        if self.braked:
            return
        tau = self.servo_torque(dt_s)
        if self._api is None:
            forces = tau.tolist()
            pb.setJointMotorControlArray(
                self.body, self.joint_ids, pb.TORQUE_CONTROL, forces=forces, physicsClientId=self._client
            )

    def tool_pose_W(self) -> pin.SE3:
        """The tool frame in the world, as pybullet has it."""
        st = pb.getLinkState(
            self.body, self.tool_link, computeForwardKinematics=True, physicsClientId=self._client
        )
        return pin.SE3(_rotation(st[5]), np.array(st[4]))

    def let_go(self) -> None:
        """The gripper opened: forget the servo's integral, which carried part of the load (a
        servo that kept it would throw the arm up and away, 9 cm for a 20 kg beam)."""
        self._integral[:] = 0.0

    def hold_here(self) -> None:
        """Command a hold at the present joints and forget the servo's integral."""
        self._integral[:] = 0.0
        self.io.hold()


_NONE = np.zeros(0)  # no payload share


def _rotation(quat_xyzw) -> np.ndarray:
    return np.array(pb.getMatrixFromQuaternion(quat_xyzw)).reshape(3, 3)
