"""A gripper's hold on an object: a weld made only within tolerance, with a grip-force limit."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from math import degrees
from typing import ClassVar

import numpy as np
import pinocchio as pin

from smart.errors import GraspError, SimError
from smart.sim.bullet_capi import BulletAPI
from smart.sim.ft_guard import FtGuard
from smart.sim.objects import SimObject
from smart.sim.quiet_pybullet import pb
from smart.sim.sim_robot import SimRobot


@dataclass(frozen=True)
class GripSpec:
    """Tolerance to close on a grasp point, grip strength, and the weld stretch that is a slip.

    pybullet applies one force limit to every row of the weld: ``max_force_N``
    bounds the force (N) and the torque (N·m) the grip can transmit.
    """

    tolerance_m: float = 5e-3
    tolerance_deg: float = 3.0
    max_force_N: float = 2000.0
    slip_m: float = 3e-3
    slip_deg: float = 2.0


LIMIT_SHARE = 0.98  # of the grip strength: a weld pulling this hard is at its limit


class Grasp:
    """A robot's tool welded to an object at the tool's present pose (zero initial error).

    Its wrist sensor is read once a tick (`sense`) through a plausibility guard;
    ``sensor_fault`` is where a faulty reading is injected (true → reported).
    """

    def __init__(
        self,
        robot: SimRobot,
        obj: SimObject,
        grasp: str,
        grip: GripSpec,
        client: int,
        t_s: float = 0.0,
        api: BulletAPI | None = None,
    ) -> None:
        X_tool = robot.tool_pose_W()
        X_goal = obj.grasp_W(grasp)
        err_m, err_deg = _distance(X_tool, X_goal)
        if err_m > grip.tolerance_m or err_deg > grip.tolerance_deg:
            raise GraspError(
                f"{robot.name} cannot grasp '{obj.name}' at '{grasp}': tool is {err_m * 1e3:.1f} mm and "
                f"{err_deg:.1f}° away (tolerance {grip.tolerance_m * 1e3:.1f} mm, {grip.tolerance_deg:.1f}°)"
            )
        self.robot, self.obj, self.grasp, self.grip = robot, obj, grasp, grip
        self.t_s = t_s  # when it closed
        self._client = client
        self.X_obj_tool = obj.pose_W().actInv(X_tool)  # the weld, in the object frame
        q = pin.Quaternion(self.X_obj_tool.rotation).coeffs()
        self.cid = pb.createConstraint(
            robot.body,
            robot.tool_link,
            obj.body,
            -1,
            pb.JOINT_FIXED,
            [0, 0, 0],
            [0, 0, 0],
            self.X_obj_tool.translation.tolist(),
            childFrameOrientation=q.tolist(),
            physicsClientId=client,
        )
        pb.changeConstraint(self.cid, maxForce=grip.max_force_N, physicsClientId=client)
        self._api: BulletAPI | None = None  # `_bind` sets it: the first reading, by the module
        self._sensor_fault: Callable[[np.ndarray], np.ndarray] | None = None
        self._at_limit = 0
        self._weld = self._read()
        self.sensed = False  # its wrist has not been read after a physics step: no reading yet
        self.guard = FtGuard(self._weld)
        self._wrench = self.guard.good  # the last plausible reading, updated in place
        self._bind(api)
        for link in range(-1, pb.getNumJoints(robot.body, physicsClientId=client)):
            pb.setCollisionFilterPair(robot.body, obj.body, link, -1, 0, physicsClientId=client)

    faults_injected: ClassVar[int] = 0  # sensor faults set or cleared, over every grasp

    @property
    def sensor_fault(self) -> Callable[[np.ndarray], np.ndarray] | None:
        return self._sensor_fault

    @sensor_fault.setter
    def sensor_fault(self, fault: Callable[[np.ndarray], np.ndarray] | None) -> None:
        self._sensor_fault = fault
        Grasp.faults_injected += 1

    def wrench_on_object_W(self) -> np.ndarray:
        """``[f; m]`` the gripper applies to the object at the tool point, world axes, as the
        wrist sensor last read it (its last plausible reading)."""
        return self._wrench

    def sense(self) -> str:
        """Read the wrist sensor after a physics step; a fault message if it is faulty."""
        if self._api is not None and self.sensor_fault is None:  # one compiled call
            return self.after_sense(self._sense.call(*self._c_weld))
        self.sensed = True
        raw = self._weld = self._read()
        if self.sensor_fault is not None:
            raw = self.sensor_fault(raw)
        return self.guard.check(raw)

    def read_by_cell(self) -> None:
        """Its wrist is read by a compiled call (its own, or the cell's: `smart.sim.cell_calls`),
        into its raw reading."""
        self.sensed = True
        self._weld = self._raw

    def after_sense(self, found: int) -> str:
        """What its compiled read and check found (`smart.kernels.bullet.sense_weld`): a fault
        message if the reading is not plausible, '' if it is."""
        self.read_by_cell()
        if found == 0:  # plausible
            return ""
        if found == self._bullet.READ_FAILED:
            raise self._unanswered()
        return self.guard.message(found)

    def _bind(self, api: BulletAPI | None) -> None:
        """What the compiled calls take, every tick: the weld's read and check, and its
        stretch (the weld in the object frame, room); with ``api``, through pybullet's C API."""
        from smart.kernels import bullet
        from smart.kernels.jit import Bound

        self._bullet = bullet
        self._p_ot = np.ascontiguousarray(self.X_obj_tool.translation)
        self._R_ot = np.ascontiguousarray(self.X_obj_tool.rotation)
        self._gap, self._gap_scratch = np.zeros(2), np.zeros(bullet.WELD_GAP_SCRATCH)
        self._weld_gap = Bound(bullet.weld_gap)
        self._api = api
        if api is None:
            return
        self._buf, self._raw = np.zeros(bullet.WELD_STATE_DOUBLES), np.zeros(6)
        self._weld_wrench, self._sense = Bound(bullet.weld_wrench), Bound(bullet.sense_weld)
        self._c_weld = (api.table, api.handle, self.cid, self._buf, self._raw, *self.guard.arrays)
        from smart.kernels.cell import WeldIO

        good, state, jump_N, persist = self.guard.arrays
        ids = np.array([self.cid, persist], dtype=np.int64)
        self.arrays = WeldIO(
            ids, self._buf, self._raw, good, state, np.array([jump_N])
        )  # `smart.kernels.cell`

    def _unanswered(self) -> SimError:
        return SimError(f"{self.robot.name}'s weld on '{self.obj.name}': pybullet did not answer")

    def forget_api(self) -> None:
        """From now on through pybullet's Python module (the connection is closing)."""
        self._api = None

    def weaken(self, max_force_N: float) -> None:
        """Lower the grip strength (a gripper losing pressure)."""
        pb.changeConstraint(self.cid, maxForce=max_force_N, physicsClientId=self._client)
        self.grip = replace(self.grip, max_force_N=max_force_N)

    def _read(self) -> np.ndarray:
        """The weld's wrench on the object (a new array: the last reading is kept as it was)."""
        if (api := self._api) is not None:
            out = np.empty(6)
            if not self._weld_wrench.call(api.table, api.handle, self.cid, self._buf, out):
                raise self._unanswered()
            return out
        return -np.array(pb.getConstraintState(self.cid, physicsClientId=self._client))

    def stretch(self, object_W: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[float, float]:
        """How far the weld has been pulled apart (m, degrees): the tool (as its robot read it
        after the last physics step) from where the weld holds it on the object (``object_W``:
        its position and rotation, read now if not given), both as pybullet has them
        (`smart.kernels.bullet.weld_gap`)."""
        p_o, R_o = object_W if object_W is not None else self.obj.placement_W()
        out, r = self._gap, self.robot
        self._weld_gap.call(r.tool_W, r.tool_R, p_o, R_o, self._p_ot, self._R_ot, self._gap_scratch, out)
        return float(out[0]), degrees(float(out[1]))

    def slipped(self, object_W: tuple[np.ndarray, np.ndarray] | None = None) -> str:
        """Why the part is slipping ('' while it holds): stretched past ``slip_m`` or
        ``slip_deg``, or gripping at its force limit at two checks in a row (the part slides in
        the fingers: the stretch would come only later)."""
        m, deg = self.stretch(object_W)
        return self.judge(m, deg, self.pull())

    def pull(self) -> float:
        """The largest of the weld's six values last read, in magnitude (N or N·m)."""
        return float(np.abs(self._weld).max())

    @property
    def gap_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Where the weld holds the tool on the part (position, rotation), and the raw reading
        the compiled wrist read writes (for a held part's compiled slip check)."""
        return self._p_ot, self._R_ot, self._raw

    def judge(self, m: float, deg: float, pull: float) -> str:
        """`slipped` for a stretch of ``m`` (m) and ``deg`` (degrees) and a pull of ``pull``."""
        self._at_limit = self._at_limit + 1 if pull >= LIMIT_SHARE * self.grip.max_force_N else 0
        if m > self.grip.slip_m:
            return f"the weld stretched {m * 1e3:.1f} mm (a slip is {self.grip.slip_m * 1e3:g} mm)"
        if deg > self.grip.slip_deg:
            return f"the weld turned {deg:.1f}° (a slip is {self.grip.slip_deg:g}°)"
        if self._at_limit >= 2:
            return f"the grip at its force limit ({pull:.0f} of {self.grip.max_force_N:g} N) at two checks"
        return ""

    def release(self) -> None:
        pb.removeConstraint(self.cid, physicsClientId=self._client)


def _distance(X_a: pin.SE3, X_b: pin.SE3) -> tuple[float, float]:
    """How far pose ``b`` is from pose ``a`` (m, degrees), as `smart.kernels.kmath.gap` has it."""
    from smart.kernels.kmath import gap

    arrays = (np.ascontiguousarray(a) for X in (X_a, X_b) for a in (X.translation, X.rotation))
    m, rad = gap(*arrays)
    return float(m), degrees(float(rad))
