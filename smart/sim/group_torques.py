"""The joint torques of a held part's holders found together, for a tick where one of them
cannot do its share: a drive at its torque limit gives what it gives, a braked joint is
stopped by its brake (or slows as the brake slips), and every other joint's torque is its
servo's as nearly as lets the part go unsqueezed.

The holders and the rigid part are one closed chain.  Each motion it can make is a part
acceleration (and, for a redundant arm, its self-motion); for each, the wrenches at the
grasps that squeeze nothing are the grasp matrix's minimum-norm split of what the part
needs (`smart.geometry.grasp_matrix`), and each arm's torques follow from its dynamics.  Of those
motions the one taken changes the servos' torques least in each arm's inverse mass metric
(``Δτᵀ M⁻¹ Δτ``: Gauss's least constraint, the smallest change of what the servos meant the
arms to do).  A servo's torque beyond its drive's limit is held at the limit and the rest
found again.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from smart.kernels.group_torques import group_torques_into
from smart.kernels.jit import Bound


class JointDrive(IntEnum):
    """What decides a holder's joint torque in `group_torques`."""

    SERVO = 0  # its servo's torque, changed as little as the group needs
    AT_LIMIT = 1  # the torque its drive gives: all it can
    BRAKED = 2  # its brake stops it within the step, or slips at its holding torque (its drive off)


@dataclass(frozen=True)
class HolderDynamics:
    """One holder at this tick (world axes, at its tool point): the joint-space mass matrix
    ``M``, the bias torques ``h_Nm`` (gravity, Coriolis and centrifugal), the tool Jacobian
    ``J_W`` (6×n, ``[v; ω]``) and its drift ``drift_W`` (the tool's acceleration at zero joint
    acceleration), the tool point ``p_W``, the joint speeds ``qd``; its servo's torques
    ``tau_Nm``, what decides each joint's (``drive``: `JointDrive` values) and each drive's
    limit ``cap_Nm`` (a braked joint's: its brake's holding torque)."""

    M: np.ndarray
    h_Nm: np.ndarray
    J_W: np.ndarray
    drift_W: np.ndarray
    p_W: np.ndarray
    qd: np.ndarray
    tau_Nm: np.ndarray
    drive: np.ndarray
    cap_Nm: np.ndarray


@dataclass(frozen=True)
class PartDynamics:
    """The held part: its mass, its inertia about its centre of mass (world axes), where that
    centre is and how fast the part turns (rad/s, world)."""

    mass_kg: float
    I_W: np.ndarray
    c_W: np.ndarray
    omega_W: np.ndarray


class Packed:
    """Holders packed joint by joint, as `smart.kernels.group_torques` takes them: filled in
    place every tick (`put`), so that a tick allocates nothing but its answer."""

    def __init__(self, ns: Sequence[int]) -> None:
        self.ns = np.array(ns, dtype=np.int64)
        N, k = int(self.ns.sum()), len(self.ns)
        self.starts = np.concatenate([[0], np.cumsum(self.ns)[:-1]]).astype(int)
        self.M, self.J = np.zeros((N, N)), np.zeros((6 * k, N))
        self.h, self.qd, self.tau, self.drive, self.cap = (np.zeros(N) for _ in range(5))
        self.drift, self.p_W = np.zeros(6 * k), np.zeros((k, 3))
        self._solve = Bound(group_torques_into)
        self.arrays = (self.M, self.J, self.drift, self.p_W, self.h, self.qd, self.tau, self.drive, self.cap)

    @classmethod
    def of(cls, holders: Sequence[HolderDynamics]) -> Packed:
        packed = cls([len(h.tau_Nm) for h in holders])
        for i, h in enumerate(holders):
            packed.put(i, h)
        return packed

    def joints(self, i: int) -> slice:
        """Holder ``i``'s joints in the packed arrays."""
        return slice(int(self.starts[i]), int(self.starts[i] + self.ns[i]))

    def put(self, i: int, h: HolderDynamics) -> None:
        """Holder ``i``'s dynamics into its place."""
        j = self.joints(i)
        self.M[j, j] = h.M
        self.J[6 * i : 6 * i + 6, j] = h.J_W
        self.drift[6 * i : 6 * i + 6] = h.drift_W
        self.p_W[i] = h.p_W
        self.h[j], self.qd[j], self.tau[j] = h.h_Nm, h.qd, h.tau_Nm
        self.drive[j], self.cap[j] = h.drive, h.cap_Nm

    def torques(
        self, part: PartDynamics, dt_s: float, *, cap: np.ndarray | None = None, rounds: int | None = None
    ) -> np.ndarray | None:
        """Every joint's torque, packed (`group_torques`), or None; ``cap`` in place of the
        drives' limits."""
        out = np.zeros(len(self.tau))
        found = self._solve.call(
            self.ns,
            self.M,
            self.h,
            self.J,
            self.drift,
            self.p_W,
            self.qd,
            self.tau,
            self.drive,
            self.cap if cap is None else cap,
            float(part.mass_kg),
            np.ascontiguousarray(part.I_W, dtype=float),
            np.asarray(part.c_W, dtype=float),
            np.asarray(part.omega_W, dtype=float),
            float(dt_s),
            1 + len(self.tau) if rounds is None else int(rounds),
            out,
        )
        return out if found else None

    def split(self, packed: np.ndarray) -> list[np.ndarray]:
        """A packed array as one per holder."""
        return [packed[self.joints(i)] for i in range(len(self.ns))]


def group_torques(
    holders: Sequence[HolderDynamics], part: PartDynamics, dt_s: float, *, rounds: int | None = None
) -> list[np.ndarray] | None:
    """Each holder's torques for a step of ``dt_s`` (a braked joint's: its servo's, which its
    drive does not give); None when the chain has no such motion (nothing finite solves it).

    A brake that cannot stop its joint within the step slips at its holding torque (as a
    friction brake, and pybullet's velocity motor, do); a servo torque beyond its drive's
    limit is held at it.  One at a time, a slipping brake first, else the torque furthest
    beyond its limit, the rest found again, for at most ``rounds`` solves (by default, one
    more than the joints); None where no motion is left that keeps to them, or none was
    found within the rounds (the servos' torques stand).  Compiled:
    `smart.kernels.group_torques`, on the holders `Packed`."""
    packed = Packed.of(holders)
    out = packed.torques(part, dt_s, rounds=rounds)
    return None if out is None else packed.split(out)
