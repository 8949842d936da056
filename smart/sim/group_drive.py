"""A held part's holders driven together in a tick where one cannot do its share.

A drive at its torque limit (a stalled drive's, its torque cut by a fault) or a joint its
brake holds leaves the rest of its arm, its partners and the part to take what it does not
give.  Left to their servos, each pushes on along its own path and the difference goes into
the welds: a 20 kg beam squeezed with 104 N in the five ticks after a shoulder drive kept a
tenth of its torque.  Found together (`smart.sim.group_torques`), the group's torques move it
along what the short joint allows, with nothing squeezed; the servos' torques are changed
as little as that needs, in the very step the drive falls short (its limit is the servo's
to know: the drive says what it can give).
"""

from __future__ import annotations

import numpy as np

from smart.kernels import group_torques as kernel
from smart.kernels.jit import Bound
from smart.sim.group_torques import JointDrive, Packed, PartDynamics
from smart.sim.held import HeldObject
from smart.sim.quiet_pybullet import pb
from smart.sim.sim_robot import SimRobot


class GroupDrive:
    """The holders of one part (``held``) and the part, for `group_torques` when needed."""

    def __init__(self, held: HeldObject, client: int, dt_s: float) -> None:
        self._held, self._client, self._dt_s = held, client, dt_s
        self._robots = [g.robot for g in held.grasps]
        self._packed = Packed([r.model.dof for r in self._robots])
        self._put = [Bound(kernel.put_holder) for _ in self._robots]  # each holder's types its own
        spec = held.obj.spec
        sx, sy, sz = spec.size_m
        m = spec.mass_kg
        self._mass_kg = m
        self._I_obj = m / 12.0 * np.diag([sy * sy + sz * sz, sx * sx + sz * sz, sx * sx + sy * sy])  # a box

    def needed(self) -> bool:
        """Whether a holder's joint cannot follow its servo this step (at its limit, braked, or
        left by a stalled drive), every holder servoing."""
        return not any(r.braked for r in self._robots) and any(r.short() or r.locked for r in self._robots)

    def drive(self) -> bool:
        """Each holder's torques for this step found together and sent (what its servo sent
        changed); False, nothing changed, when the chain has no finite answer."""
        packed = self._packed
        for i, r in enumerate(self._robots):
            put_holder(packed, i, r, self._put[i].call)
        c_W, R = self._held.placement_W()
        _, omega = pb.getBaseVelocity(self._held.obj.body, physicsClientId=self._client)
        part = PartDynamics(self._mass_kg, R @ self._I_obj @ R.T, np.array(c_W), np.array(omega))
        taus, share = packed.torques(part, self._dt_s), 1.0
        if taus is None and (packed.drive == JointDrive.BRAKED).any():
            share, taus = gentlest_share(packed, part, self._dt_s)
        if taus is None:
            for r in self._robots:
                r.brake_with(1.0)
            return False
        delta = taus - packed.tau
        for i, r in enumerate(self._robots):
            r.add_torques(delta[packed.joints(i)])
            r.brake_with(share)
        return True


def put_holder(packed: Packed, i: int, r: SimRobot, put=kernel.put_holder) -> None:
    """Robot ``r``'s dynamics at its measured joints and its servo's torques for this step into
    holder ``i``'s place (world axes, at its tool point; `HolderDynamics`): a drive at its limit,
    or one found stalled, gives what it gives, a joint under its brake is stopped by it (or
    slows as it slips at its holding torque, the joint's effort).  ``put``: the kernel, or its
    machine code bound to this robot's types (`smart.kernels.jit.Bound`)."""
    io, X = r.io, r.X_W_B
    dynamics = r.model.tool_dynamics(io.q, io.qd, full=False)
    locked = np.zeros(r.model.dof, dtype=np.bool_)
    locked[list(r.locked)] = True
    start, caps, off = int(packed.starts[i]), r.torque_caps_Nm, r.drives_off
    put(
        packed.arrays,
        i,
        start,
        dynamics,
        X.rotation,
        X.translation,
        io.qd,
        r.tau,
        caps,
        off,
        locked,
        r.model.effort,
    )


BRAKE_SEARCH_STEPS = 8  # halvings of the brake's share: to within 0.4 % of its holding torque


def gentlest_share(packed: Packed, part: PartDynamics, dt_s: float) -> tuple[float, np.ndarray | None]:
    """The largest share of their holding torque the holders' brakes can slip at while the
    group, within its drives' limits, slows with them (a brake stopping a heavy joint at once
    outruns its partners, and the part is wrenched from their grips), bisected to within
    ``2**-BRAKE_SEARCH_STEPS``; and the group's torques then, packed (None, share 0: not even a
    brake let go entirely is followed)."""
    lo, found = 0.0, packed.torques(part, dt_s, cap=braking_caps(packed, 0.0))
    if found is None:
        return 0.0, None
    hi = 1.0
    for _ in range(BRAKE_SEARCH_STEPS):
        mid = 0.5 * (lo + hi)
        taus = packed.torques(part, dt_s, cap=braking_caps(packed, mid))
        if taus is None:
            hi = mid
        else:
            lo, found = mid, taus
    return lo, found


def braking_caps(packed: Packed, share: float) -> np.ndarray:
    """The holders' limits with their brakes slipping at ``share`` of their holding torque at most."""
    return np.where(packed.drive == JointDrive.BRAKED, share * packed.cap, packed.cap)
