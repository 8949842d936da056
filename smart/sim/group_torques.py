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

from smart.geometry.frames import skew
from smart.gravity import G_W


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


@dataclass(frozen=True)
class ClosedChain:
    """The holders and the part as linear maps of ``z = [part acceleration (a_c, α); each
    arm's q̈]``: the torques ``T z + t`` that squeeze nothing, the grasps' kinematics
    ``kin z = kin_rhs``, and the ``metric`` torques are changed in (each arm's inverse mass
    matrix, block by block)."""

    T: np.ndarray
    t: np.ndarray
    kin: np.ndarray
    kin_rhs: np.ndarray
    metric: np.ndarray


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
    found within the rounds (the servos' torques stand)."""
    if not all(_finite(h) for h in holders) or not _finite(part):
        return None
    drives = [h.drive.copy() for h in holders]
    taus = [h.tau_Nm.copy() for h in holders]  # an AT_LIMIT joint's whole torque, a slipping brake's too
    chain = _chain(holders, part)
    if rounds is None:
        rounds = 1 + sum(len(h.tau_Nm) for h in holders)
    for _ in range(rounds):
        out = _solve(holders, chain, drives, taus, dt_s)
        if out is None:
            return None
        worst = _worst(holders, drives, out)
        if worst is None:
            for h, d, t, new in zip(holders, drives, taus, out, strict=True):
                limit = d == JointDrive.AT_LIMIT
                new[limit] = t[limit]  # exactly: what the drives give
                braked = h.drive == JointDrive.BRAKED
                new[braked] = h.tau_Nm[braked]  # a brake's torque is not sent
            return out
        i, j, base = worst
        drives[i][j] = JointDrive.AT_LIMIT
        taus[i][j] = base + np.sign(out[i][j] - base) * holders[i].cap_Nm[j]
    return None


def _worst(
    holders: Sequence[HolderDynamics], drives: list[np.ndarray], out: list[np.ndarray]
) -> tuple[int, int, float] | None:
    """The next joint to hold at its limit: a brake that slips (the one furthest beyond its
    holding torque), else the servo torque furthest beyond its drive's; with the torque its
    limit adds to (a brake's: its drive's).  None when all are within."""
    best: tuple[float, int, int, float] | None = None
    for brakes in (True, False):
        for i, (h, d, new) in enumerate(zip(holders, drives, out, strict=True)):
            mode = JointDrive.BRAKED if brakes else JointDrive.SERVO
            base = h.tau_Nm if brakes else np.zeros_like(new)
            over = np.where(d == mode, np.abs(new - base) / np.maximum(h.cap_Nm, 1e-12), 0.0)
            j = int(np.argmax(over))
            if over[j] > 1.0 and (best is None or over[j] > best[0]):
                best = (float(over[j]), i, j, float(base[j]))
        if best is not None:
            return best[1:]
    return None


def _solve(
    holders: Sequence[HolderDynamics],
    chain: ClosedChain,
    drives: list[np.ndarray],
    taus: list[np.ndarray],
    dt_s: float,
) -> list[np.ndarray] | None:
    """The least-constraint torques with the joints ``drives`` says at ``taus`` or braked,
    on the closed chain ``_chain`` made."""
    T, t, kin, kin_rhs, metric = chain.T, chain.t, chain.kin, chain.kin_rhs, chain.metric
    nz = T.shape[1]
    drive, tau = np.concatenate(drives), np.concatenate(taus)
    free, limit, still = drive == JointDrive.SERVO, drive == JointDrive.AT_LIMIT, drive == JointDrive.BRAKED
    Wf = metric[np.ix_(free, free)]  # over the joints that servo
    Tf = T[free]
    H = Tf.T @ Wf @ Tf
    g = Tf.T @ Wf @ (tau[free] - t[free])
    accel = np.zeros((int(still.sum()), nz))  # a braked joint: at rest after the step
    accel[np.arange(accel.shape[0]), 6 + np.flatnonzero(still)] = 1.0
    stop = -np.concatenate([h.qd for h in holders])[still] / dt_s
    C = np.vstack([kin, T[limit], accel])
    e = np.concatenate([kin_rhs, tau[limit] - t[limit], stop])
    m = C.shape[0]
    K = np.block([[H, C.T], [C, np.zeros((m, m))]])
    rhs = np.concatenate([g, e])
    try:
        sol = np.linalg.solve(K, rhs)
    except np.linalg.LinAlgError:  # constraints that repeat one another: the least-squares answer
        try:
            sol = np.linalg.lstsq(K, rhs, rcond=1e-12)[0]
        except np.linalg.LinAlgError:
            return None
    z = sol[:nz]
    missed = np.abs(C @ z - e).max(initial=0.0)
    if not np.isfinite(z).all() or missed > 1e-6 * (1.0 + np.abs(e).max(initial=0.0)):
        return None
    new = T @ z + t
    out, k = [], 0
    for h in holders:
        n = len(h.tau_Nm)
        out.append(new[k : k + n])
        k += n
    return out


def _finite(values: HolderDynamics | PartDynamics) -> bool:
    return bool(np.isfinite(np.concatenate([np.ravel(v) for v in vars(values).values()])).all())


def _chain(holders: Sequence[HolderDynamics], part: PartDynamics) -> ClosedChain:
    """The closed chain of ``holders`` and ``part`` (`ClosedChain`)."""
    k = len(holders)
    ns = [len(h.tau_Nm) for h in holders]
    N = sum(ns)
    nz = 6 + N
    points = np.array([h.p_W for h in holders])
    w = part.omega_W
    # The part's wrench from its holders, ``D x + d``: m (a_c − g); I α + ω × I ω.
    D = np.zeros((6, 6))
    D[:3, :3] = part.mass_kg * np.eye(3)
    D[3:, 3:] = part.I_W
    d = np.concatenate([-part.mass_kg * G_W, np.cross(w, part.I_W @ w)])
    # Each holder's share of a part wrench (minimum norm: no squeeze), column by column.
    from smart.kernels.grasp import (
        load_into,  # `smart.geometry.grasp_matrix`'s, compiled: here, not at the top
    )

    S, share = np.empty((6 * k, 6)), np.empty((k, 6))
    for col, e in enumerate(np.eye(6)):
        load_into(points, part.c_W, e, share)
        S[:, col] = share.reshape(6 * k)
    T, t = np.zeros((N, nz)), np.zeros(N)
    kin, kin_rhs = np.zeros((6 * k, nz)), np.zeros(6 * k)
    metric = np.zeros((N, N))
    row = 0
    for i, h in enumerate(holders):
        n, cols = ns[i], slice(6 + row, 6 + row + ns[i])
        S_i = S[6 * i : 6 * i + 6]
        T[row : row + n, :6] = h.J_W.T @ S_i @ D
        T[row : row + n, cols] = h.M
        t[row : row + n] = h.h_Nm + h.J_W.T @ S_i @ d
        r = h.p_W - part.c_W
        # The tool's acceleration is the part's at its grasp: J q̈ + drift = [a_c + α × r + ω × (ω × r); α].
        kin[6 * i : 6 * i + 6, cols] = h.J_W
        kin[6 * i : 6 * i + 3, :3] = -np.eye(3)
        kin[6 * i : 6 * i + 3, 3:6] = skew(r)  # −(α × r) = r × α
        kin[6 * i + 3 : 6 * i + 6, 3:6] = -np.eye(3)
        kin_rhs[6 * i : 6 * i + 3] = np.cross(w, np.cross(w, r))
        kin_rhs[6 * i : 6 * i + 6] -= h.drift_W
        metric[row : row + n, row : row + n] = np.linalg.inv(h.M)
        row += n
    return ClosedChain(T=T, t=t, kin=kin, kin_rhs=kin_rhs, metric=metric)
