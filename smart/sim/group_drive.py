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

from dataclasses import replace

import numpy as np

from smart.sim.group_torques import HolderDynamics, JointDrive, PartDynamics, group_torques
from smart.sim.held import HeldObject
from smart.sim.quiet_pybullet import pb
from smart.sim.sim_robot import SimRobot


class GroupDrive:
    """The holders of one part (``held``) and the part, for `group_torques` when needed."""

    def __init__(self, held: HeldObject, client: int, dt_s: float) -> None:
        self._held, self._client, self._dt_s = held, client, dt_s
        self._robots = [g.robot for g in held.grasps]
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
        holders = [holder_dynamics(r) for r in self._robots]
        c_W, R = self._held.placement_W()
        _, omega = pb.getBaseVelocity(self._held.obj.body, physicsClientId=self._client)
        part = PartDynamics(self._mass_kg, R @ self._I_obj @ R.T, np.array(c_W), np.array(omega))
        taus, share = group_torques(holders, part, self._dt_s), 1.0
        if taus is None and any((h.drive == JointDrive.BRAKED).any() for h in holders):
            share, taus = gentlest_share(holders, part, self._dt_s)
        if taus is None:
            for r in self._robots:
                r.brake_with(1.0)
            return False
        for r, h, tau in zip(self._robots, holders, taus, strict=True):
            r.add_torques(tau - h.tau_Nm)
            r.brake_with(share)
        return True


def holder_dynamics(r: SimRobot) -> HolderDynamics:
    """Robot ``r``'s dynamics at its measured joints and its servo's torques for this step,
    as `group_torques` takes a holder's (world axes): a drive at its limit, or one found
    stalled, gives what it gives, a joint under its brake is stopped by it (or slows as it
    slips at its holding torque, the joint's effort)."""
    io, R = r.io, r.X_W_B.rotation
    M, h, J_B, drift_B, p_B = r.model.tool_dynamics(io.q, io.qd)
    J_W = np.vstack([R @ J_B[:3], R @ J_B[3:]])
    drift_W = np.concatenate([R @ drift_B[:3], R @ drift_B[3:]])
    caps, braked = r.torque_caps_Nm, r.drives_off
    drive = np.where((caps > 0.0) & (np.abs(r.tau) < caps), JointDrive.SERVO, JointDrive.AT_LIMIT)
    drive[list(r.locked)] = JointDrive.AT_LIMIT  # a stalled drive: what it gives is all it gives
    drive[braked] = JointDrive.BRAKED
    caps = np.where(braked, r.model.effort, caps)
    return HolderDynamics(M, h, J_W, drift_W, r.X_W_B.act(p_B), io.qd.copy(), r.tau.copy(), drive, caps)


BRAKE_SEARCH_STEPS = 8  # halvings of the brake's share: to within 0.4 % of its holding torque


def gentlest_share(
    holders: list[HolderDynamics], part: PartDynamics, dt_s: float
) -> tuple[float, list[np.ndarray] | None]:
    """The largest share of their holding torque the holders' brakes can slip at while the
    group, within its drives' limits, slows with them (a brake stopping a heavy joint at once
    outruns its partners, and the part is wrenched from their grips), bisected to within
    ``2**-BRAKE_SEARCH_STEPS``; and the group's torques then (None, share 0: not even a brake
    let go entirely is followed)."""
    lo, found = 0.0, group_torques([_braking(h, 0.0) for h in holders], part, dt_s)
    if found is None:
        return 0.0, None
    hi = 1.0
    for _ in range(BRAKE_SEARCH_STEPS):
        mid = 0.5 * (lo + hi)
        taus = group_torques([_braking(h, mid) for h in holders], part, dt_s)
        if taus is None:
            hi = mid
        else:
            lo, found = mid, taus
    return lo, found


def _braking(h: HolderDynamics, share: float) -> HolderDynamics:
    """``h`` with its brakes slipping at ``share`` of their holding torque at most."""
    cap = np.where(h.drive == JointDrive.BRAKED, share * h.cap_Nm, h.cap_Nm)
    return replace(h, cap_Nm=cap)
