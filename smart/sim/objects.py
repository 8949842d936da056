"""Objects of the cell: boxes a robot can hold (beams, plates) and fixed obstacles (tables)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from smart.cells.box import BoxSpec
from smart.errors import SimError
from smart.sim.quiet_pybullet import pb


class SimObject:
    """A box in pybullet; its frame is its centre of mass."""

    def __init__(self, spec: BoxSpec, client: int) -> None:
        self.spec = spec
        self.name = spec.name
        self._client = client
        half = [s / 2 for s in spec.size_m]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=spec.rgba, physicsClientId=client)
        quat = pin.Quaternion(spec.X_W.rotation).coeffs()  # x, y, z, w
        self.body = pb.createMultiBody(
            spec.mass_kg,
            col,
            vis,
            spec.X_W.translation.tolist(),
            quat.tolist(),
            physicsClientId=client,
        )
        if spec.mass_kg > 0:
            pb.changeDynamics(self.body, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)

    def pose_W(self) -> pin.SE3:
        p, R = self.placement_W()
        return pin.SE3(R, p)

    def pose_row(self) -> np.ndarray:
        """Where it is now as ``[x, y, z, qx, qy, qz, qw]`` (world), straight from pybullet."""
        pos, quat = pb.getBasePositionAndOrientation(self.body, physicsClientId=self._client)
        return np.array(pos + quat)

    def placement_W(self) -> tuple[np.ndarray, np.ndarray]:
        """Where it is now: its centre (3) and rotation (3×3), as pybullet has them."""
        pos, quat = pb.getBasePositionAndOrientation(self.body, physicsClientId=self._client)
        return np.array(pos), np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)

    def velocity_W(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The velocity (m/s) of the object's centre and its angular velocity (rad/s)."""
        return pb.getBaseVelocity(self.body, physicsClientId=self._client)

    def point_velocity_W(self, p_W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The velocity (m/s) of the object's point at ``p_W``, and its angular velocity (rad/s)."""
        v, w = pb.getBaseVelocity(self.body, physicsClientId=self._client)
        c, _ = self.placement_W()
        return np.array(v) + np.cross(w, p_W - c), np.array(w)

    def grasp_W(self, grasp: str) -> pin.SE3:
        if grasp not in self.spec.grasps:
            choices = ", ".join(sorted(self.spec.grasps)) or "(none)"
            raise SimError(f"object '{self.name}' has no grasp '{grasp}'; valid choices: {choices}")
        return self.pose_W() * self.spec.grasps[grasp]
