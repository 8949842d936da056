"""The pybullet work cell: robots, objects, grasps, one fixed 1 ms step."""

from __future__ import annotations

import os
import tempfile
from enum import Enum
from pathlib import Path

import numpy as np
import pinocchio as pin

from smart.cells import CellSpec, RobotPlacement
from smart.errors import GraspError, SimError, UnknownNameError
from smart.events import Event, EventKind
from smart.geometry.kinematics import RobotModel, joint_for_tool
from smart.perturbation import Perturbation
from smart.robot_side import RobotSide
from smart.sim.bullet_capi import open_api
from smart.sim.cell_calls import CellCalls, Sensed, Ticked
from smart.sim.grasp import Grasp, GripSpec
from smart.sim.group_drive import GroupDrive
from smart.sim.held import G, HeldObject
from smart.sim.objects import BoxSpec, SimObject
from smart.sim.quiet_pybullet import pb
from smart.sim.servo import ServoGains
from smart.sim.sim_robot import SimRobot

JOIN_SETTLE_S = 0.3  # a robot joining others that hold a part is reported grasped this much later
IO_ENV = "SMART_BULLET_IO"  # 'python': every world's robots through pybullet's Python module


class Mode(Enum):
    DIRECT = "direct"
    GUI = "gui"


class World:
    """One simulated cell.  ``step()`` applies every robot's servo torque, advances the
    physics by ``dt_s`` and reads the joints back; grasps that slip are let go
    and reported in ``events``.

    Deterministic in ``DIRECT`` mode: the same calls in the same order give
    bit-identical runs.  Use it as a context manager, or call ``close()``.

    The robots' per-tick calls go through pybullet's C API (`smart.sim.bullet_capi`), or,
    with ``compiled_io=False`` or where that API cannot be opened (``api_why`` says why),
    through its Python module: the same calls, the same run (``compiled_io`` unset: the C API
    unless the environment variable ``SMART_BULLET_IO`` is ``python``).  Through the C API, every
    robot, weld and held part is driven or read in one compiled call a phase while all are
    nominal (`smart.sim.cell_calls`), else, or with ``cell_calls=False``, one by one: the
    same kernels, the same run.

    ``perturbation`` (by default the one ``SMART_PERTURB`` asks for, `smart.perturbation`)
    moves the start joints and the gravity by the last bits, as another machine would.
    """

    def __init__(
        self,
        cell: CellSpec,
        *,
        mode: Mode = Mode.DIRECT,
        dt_s: float = 1e-3,
        payload_feedforward: bool = True,
        servo_ratio: float = 0.1,
        compiled_io: bool | None = None,
        cell_calls: bool = True,
        perturbation: Perturbation | None = None,
    ) -> None:
        self.spec = cell  # the cell it simulates
        self.dt_s = dt_s
        self.t_s = 0.0
        self.tick = 0
        self.payload_feedforward = payload_feedforward
        self.check_every = 5
        self.events: list[Event] = []
        self.client = pb.connect(pb.GUI if mode is Mode.GUI else pb.DIRECT)
        if self.client < 0:
            raise SimError(f"pybullet could not open a {mode.value} connection (no display for GUI?)")
        self._tmp = tempfile.TemporaryDirectory(prefix="smart-cell-")
        c = self.client
        if compiled_io is None:
            compiled_io = os.environ.get(IO_ENV, "capi") != "python"
        self.api, self.api_why = open_api(c) if compiled_io else (None, "asked for pybullet's Python calls")
        self.perturbation = perturbation or Perturbation.from_env()
        pb.setGravity(0.0, 0.0, -self.perturbation.gravity(G), physicsClientId=c)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=dt_s, numSolverIterations=50, deterministicOverlappingPairs=1, physicsClientId=c
        )
        floor = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=c)
        self.floor = pb.createMultiBody(0.0, floor, physicsClientId=c)
        self.robots: dict[str, SimRobot] = {}
        self.objects: dict[str, SimObject] = {}
        self.grasps: dict[str, Grasp] = {}
        self.grasp_revision = 0  # counts grasps and releases: who holds what changed
        self._held: dict[str, HeldObject] = {}  # by object; changes only at a grasp or a release
        self._groups: dict[str, GroupDrive] = {}  # by object two or more hold, made when first needed
        self._announce: list[tuple[float, str, str]] = []  # GRASPED events due (time, robot, text)
        self._read_through: dict[str, float] = {}  # a lost joint's last reading, by robot
        for placement in cell.robots:
            self.robots[placement.name] = self._load_robot(placement, servo_ratio)
        # Each robot's load from a squeeze and whether it holds a part (its ``excess_load``),
        # all in one array: a held object's squeeze writes its holders' rows in one call.
        self._loads = np.zeros((len(self.robots), 7))
        self._load_row = {name: i for i, name in enumerate(self.robots)}
        for name, r in self.robots.items():
            r.excess_load = self._loads[self._load_row[name]]
        self.squeezed: list[str] = []  # objects two robots or more hold
        self._calls = CellCalls(self, enabled=cell_calls)  # every robot, weld and held part at once
        for obstacle in cell.obstacles:
            self.add_object(obstacle)

    # -- building -------------------------------------------------------------
    def _load_robot(self, placement: RobotPlacement, servo_ratio: float) -> SimRobot:
        robot = placement.robot
        path = Path(self._tmp.name) / f"{placement.name}.urdf"
        path.write_text(robot.urdf)
        X = placement.X_W_B
        c = self.client
        body = pb.loadURDF(
            str(path),
            X.translation.tolist(),
            pin.Quaternion(X.rotation).coeffs().tolist(),
            useFixedBase=True,
            flags=pb.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=c,
        )
        joint_ids, tool_link = [], -1
        for j in range(pb.getNumJoints(body, physicsClientId=c)):
            info = pb.getJointInfo(body, j, physicsClientId=c)
            if info[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC):
                joint_ids.append(j)
            if info[12].decode() == robot.tool_frame:
                tool_link = j
            pb.changeDynamics(body, j, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        model = RobotModel(robot.urdf, robot.tool_frame, placement.name, robot.ik_damping)
        names = [pb.getJointInfo(body, j, physicsClientId=c)[1].decode() for j in joint_ids]
        if names != model.joint_names:
            raise SimError(
                f"robot '{placement.name}': pybullet's joints {names} are not Pinocchio's {model.joint_names}"
            )
        q0 = placement.start_q()
        if q0.shape == (model.dof,):
            q0 = np.clip(self.perturbation.start_joints(placement.name, q0), model.q_min, model.q_max)
        if q0.shape != (model.dof,) or not model.within_limits(q0):
            raise SimError(f"robot '{placement.name}': start joints {np.round(q0, 4)} outside its limits")
        for j, qj in zip(joint_ids, q0, strict=True):
            pb.resetJointState(body, j, float(qj), 0.0, physicsClientId=c)
        pb.setJointMotorControlArray(
            body, joint_ids, pb.VELOCITY_CONTROL, forces=[0.0] * len(joint_ids), physicsClientId=c
        )
        gains = ServoGains.sized(model, q0, self.dt_s, ratio=placement.servo_ratio or servo_ratio)
        return SimRobot(placement.name, model, body, joint_ids, tool_link, X, gains, c, self.api)

    def add_object(self, spec: BoxSpec) -> SimObject:
        if spec.name in self.objects or spec.name in self.robots:
            raise SimError(f"the cell already has something named '{spec.name}'")
        obj = SimObject(spec, self.client)
        self.objects[spec.name] = obj
        if spec.mass_kg > 0:  # an open gripper closes around a part: its fingers never push it
            for r in self.robots.values():
                for link in (r.joint_ids[-1], r.tool_link):
                    pb.setCollisionFilterPair(r.body, obj.body, link, -1, 0, physicsClientId=self.client)
        return obj

    def robot(self, name: str) -> SimRobot:
        if name not in self.robots:
            raise UnknownNameError("robot", name, self.robots)
        return self.robots[name]

    def object(self, name: str) -> SimObject:
        if name not in self.objects:
            raise UnknownNameError("object", name, self.objects)
        return self.objects[name]

    def reset_joints(self, robot: str, q: np.ndarray) -> None:
        """Teleport ``robot`` to joints ``q`` at rest (setting up a scene, never during a run), as
        perturbed as its start joints."""
        r = self.robot(robot)
        if robot in self.grasps:
            raise SimError(
                f"{robot} holds '{self.grasps[robot].obj.name}': release it before moving it by hand"
            )
        q = np.clip(self.perturbation.start_joints(robot, q), r.model.q_min, r.model.q_max)
        for j, qj in zip(r.joint_ids, q, strict=True):
            pb.resetJointState(r.body, j, float(qj), 0.0, physicsClientId=self.client)
        r.read()
        r.hold_here()

    def limit_joint(
        self, robot: str, joint: str, lower: float | None = None, upper: float | None = None
    ) -> None:
        """Narrow a joint's software limits (rad or m): what the controller respects, inside
        the hard stops of the URDF, which pybullet keeps."""
        m = self.robot(robot).model
        if joint not in m.joint_names:
            raise UnknownNameError(f"joint of {robot}", joint, m.joint_names)
        j = m.joint_names.index(joint)
        lo = m.q_min[j] if lower is None else max(lower, m.q_min[j])
        hi = m.q_max[j] if upper is None else min(upper, m.q_max[j])
        if not lo < hi:
            raise SimError(f"{robot} joint {joint}: empty range [{lo:.4f}, {hi:.4f}]")
        m.q_min[j], m.q_max[j] = lo, hi

    # -- grasping -------------------------------------------------------------
    def grasp(self, robot: str, obj: str, grasp: str, grip: GripSpec | None = None) -> Grasp:
        """Close ``robot``'s gripper on ``obj`` at its named grasp point; `GraspError` if out of reach.

        The holders' payload shares change in this tick: a robot joining others takes its
        share at once (a share moved over slowly is a squeeze meanwhile: the others hold more
        than theirs).  GRASPED is reported at once, or, joining others, JOIN_SETTLE_S later.
        """
        if robot in self.grasps:
            raise GraspError(f"{robot} already holds '{self.grasps[robot].obj.name}'; release it first")
        joining = any(h.t_s < self.t_s for h in self.holders(obj))  # grips of this tick close together
        grip = grip or GripSpec()
        g = Grasp(self.robot(robot), self.object(obj), grasp, grip, self.client, self.t_s, self.api)
        self.grasps[robot] = g
        self._holding_changed()
        g.robot.excess_load[:] = 0.0
        g.robot.excess_load[6] = 1.0  # it holds a part
        g.robot.read_tool(True)  # where its tool is, for the squeeze
        settle = JOIN_SETTLE_S if joining else 0.0
        self._announce.append((self.t_s + settle, robot, f"{robot} grasped {obj} at {grasp}"))
        if self.payload_feedforward:
            self._share_payloads()
        return g

    def release(self, robot: str, why: EventKind = EventKind.RELEASED, reason: str = "") -> None:
        g = self.grasps.pop(robot, None)
        if g is None:
            return
        g.release()
        self._holding_changed()
        r = g.robot
        for link in range(-1, pb.getNumJoints(r.body, physicsClientId=self.client)):
            if link not in (r.joint_ids[-1], r.tool_link):  # the arm touches the part again
                pb.setCollisionFilterPair(r.body, g.obj.body, link, -1, 1, physicsClientId=self.client)
        g.robot.drop_share()
        g.robot.excess_load[:] = 0.0
        g.robot.read_tool(False)
        g.robot.let_go()
        if self.payload_feedforward:  # the others take the share it carried, at once
            self._share_payloads()
        verb = "slipped off" if why is EventKind.SLIP else "released"
        self._event(why, robot, f"{robot} {verb} {g.obj.name}" + (f": {reason}" if reason else ""))

    def _holding_changed(self) -> None:
        self.grasp_revision += 1
        self._held.clear()
        self._groups.clear()
        names = [g.obj.name for g in self.grasps.values()]
        self.squeezed = [name for name in dict.fromkeys(names) if names.count(name) > 1]
        for r in self.robots.values():
            g = self.grasps.get(r.name)
            r.hold_with_others(g is not None and g.obj.name in self.squeezed)
            r.brake_with(1.0)  # a brake eased for a group it no longer follows holds fully

    def holders(self, obj: str) -> list[Grasp]:
        return [g for g in self.grasps.values() if g.obj.name == obj]

    def internal_wrenches_W(self, obj: str) -> dict[str, np.ndarray]:
        """Per holder, the part of its wrench on ``obj`` that only squeezes (world axes, at its
        grasp; `HeldObject.internal_W`)."""
        return self.held(obj).internal_W(self.tick)

    def held(self, obj: str) -> HeldObject:
        """Who holds ``obj`` and where, kept until the next grasp or release."""
        held = self._held.get(obj)
        if held is None:
            holders = self.holders(obj)
            rows = [self._load_row[g.robot.name] for g in holders]
            held = self._held[obj] = HeldObject(self.object(obj), holders, self.api, self._loads, rows)
        return held

    def internal_force_N(self, obj: str) -> float:
        """The largest internal force at any grasp of ``obj`` (0 with fewer than two holders)."""
        return self.held(obj).internal_force_N(self.tick)

    def internal_force_source(self, obj: str) -> np.ndarray:
        """One float: `internal_force_N` after each step, in place, until the next grasp or release."""
        return self.held(obj).peak

    # -- running --------------------------------------------------------------
    def step(self) -> None:
        """One physics step.  Payload shares are refreshed and slips checked every
        ``check_every`` ticks (5 ms): the geometry moves slowly, a slip is seen within that.
        While everything is nominal, the drives, pybullet's step and the readings are one
        compiled call (`CellCalls.tick`); else one phase at a time, as `servo`, `physics` and
        `sense` take them."""
        self._refresh_shares()
        done = self._calls.tick(self.dt_s)
        if done in (Ticked.NOT_TAKEN, Ticked.DRIVEN):
            if done is Ticked.NOT_TAKEN:
                self._drive()
            else:
                self._together()
            self.physics()
            self.sense()
            return
        if done is Ticked.READ:
            self._act_on(self._calls)
        self._sensed(True)

    def servo(self) -> None:
        """Before the physics step: payload shares, and every robot's servo torque."""
        self._refresh_shares()
        self._drive()

    def _refresh_shares(self) -> None:
        if self.payload_feedforward and self.tick % self.check_every == 0:
            self._share_payloads()

    def _drive(self) -> None:
        if not self._calls.servo(self.dt_s):
            for r in self.robots.values():
                r.apply(self.dt_s)
        self._together()

    def _together(self) -> None:
        """Each part's holders driven together where one of them falls short of its servo
        (`GroupDrive`)."""
        for obj in self.squeezed:
            group = self._groups.get(obj)
            if group is None:
                group = self._groups[obj] = GroupDrive(self.held(obj), self.client, self.dt_s)
            if group.needed():
                group.drive()

    def physics(self) -> None:
        """pybullet's step alone."""
        pb.stepSimulation(physicsClientId=self.client)

    def sense(self) -> None:
        """After it: joints and wrist sensors read (and their watchdogs), the squeeze on each
        part two robots hold found, grasps announced, slips found; the clock moves on."""
        calls = self._calls
        sensed = calls.sense()
        if sensed is Sensed.NOT_TAKEN:  # one by one
            for r in self.robots.values():
                r.read()
            self._robot_faults()
            for name, g in self.grasps.items():
                self._wrist_fault(name, g.sense())
        elif sensed is Sensed.READ:
            self._act_on(calls)
        self._sensed(sensed is not Sensed.NOT_TAKEN)

    def _sensed(self, by_cell: bool) -> None:
        """The clock moved on, the squeezes found (``by_cell``: in the cell's call), grasps
        announced, slips checked (every ``check_every`` ticks)."""
        checking = self.tick % self.check_every == 0
        self.tick += 1
        self.t_s = self.tick * self.dt_s
        if not by_cell:
            for obj in self.squeezed:
                self.held(obj).internal_W(self.tick)
        else:
            for held in self._calls.held:
                held.found(self.tick)
        while self._announce and self._announce[0][0] <= self.t_s + 1e-9:
            _, robot, message = self._announce.pop(0)
            if robot in self.grasps:
                self._event(EventKind.GRASPED, robot, message)
        if checking:
            self._check_slips()

    def _check_slips(self) -> None:
        """Each grasp that slips let go; each held part's pose read once for all its holders."""
        found = []
        for obj in dict.fromkeys(g.obj.name for g in self.grasps.values()):
            held = self.held(obj)
            found += zip(held.grasps, held.weld_stretches(), strict=True)
        for g, (m, deg, pull) in found:
            if reason := g.judge(m, deg, pull):
                self.release(g.robot.name, EventKind.SLIP, reason)

    def _robot_faults(self) -> None:
        """After the joints are read: a lost joint read through a partner, the faults reported."""
        for r in self.robots.values():
            if r.lost_joint >= 0 and not r.braked:
                self._read_through_partner(r)
            if r.faults:
                for message in r.faults:
                    self._event(EventKind.FAULT, r.name, message)
                r.faults.clear()

    def _wrist_fault(self, robot: str, why: str) -> None:
        if why:
            self._event(EventKind.FAULT, robot, f"{robot}: {why}")

    def _act_on(self, calls: CellCalls) -> None:
        """What the cell's one call found that is not nominal, acted on as each robot, weld and
        held part would have on its own."""
        codes = calls.codes.tolist()
        for r, code in zip(calls.robots, codes, strict=False):
            r.after_read(code)
        self._robot_faults()
        n = len(calls.robots)
        for g, code in zip(calls.grasps, codes[n:], strict=False):
            self._wrist_fault(g.robot.name, g.after_sense(code))

    def _read_through_partner(self, r: SimRobot) -> None:
        """A joint whose encoder froze, read through a partner holding the same part (its tool,
        the part, the welds): the robot keeps servoing and its group comes to rest with it, instead
        of its brakes stopping it dead under the part while the partner moves on.  With no
        partner measuring (or once the part is let go), the brakes."""
        g = self.grasps.get(r.name)
        p = self._measuring_partner(r, g.obj.name) if g is not None else None
        if g is None or p is None:
            self._read_through.pop(r.name, None)
            r.brake(r.lost_why)
            return
        j, last = r.lost_joint, self._read_through.get(r.name)
        if last is None:
            r.faults.append(f"{r.lost_why}; read through {p.robot.name} and {g.obj.name} from now on")
        pr = p.robot
        X_W_obj = pr.X_W_B * pr.model.fk(pr.io.q) * p.X_obj_tool.inverse()
        q_j = joint_for_tool(r.model, r.io.q, j, r.X_W_B.inverse() * (X_W_obj * g.X_obj_tool))
        r.io.qd[j] = r.io.qd_cmd[j] if last is None else (q_j - last) / self.dt_s
        r.io.q[j] = self._read_through[r.name] = q_j

    def _measuring_partner(self, r: SimRobot, obj: str) -> Grasp | None:
        """Another robot's grasp on ``obj`` whose joints are read and that servos."""
        others = (h for h in self.holders(obj) if h.robot is not r)
        return next((h for h in others if h.robot.measuring and not h.robot.braked), None)

    def _share_payloads(self) -> None:
        """Each holder's feedforward share of its object's weight (`HeldObject.share_payload`)."""
        for name in dict.fromkeys(g.obj.name for g in self.grasps.values()):
            self.held(name).share_payload()

    def _event(self, kind: EventKind, source: str, message: str) -> None:
        self.events.append(Event(kind, source, self.t_s, message))

    def robot_side(self, robots: tuple[str, ...], clearance_m: float | None) -> RobotSide:
        """The tails of ``robots``, modules of the caller's network."""
        return RobotSide(self, robots, clearance_m)

    def key_events(self) -> dict[int, int]:
        """The keys held and just pressed in this cell's pybullet window (``--gui``): pybullet's
        codes and states, which `smart.operator.KeyboardInput` reads."""
        return pb.getKeyboardEvents(physicsClientId=self.client)

    def drain_events(self) -> list[Event]:
        out, self.events = self.events, []
        return out

    def close(self) -> None:
        """Disconnect.  The robots and grasps forget the C handle first: a call after this
        goes to pybullet's module, which says it is not connected."""
        for holder in (*self.robots.values(), *self.grasps.values(), *self._held.values()):
            holder.forget_api()
        self.api = None
        if self.client >= 0:
            pb.disconnect(physicsClientId=self.client)
            self.client = -1
            self._tmp.cleanup()

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
