"""The nearest a robot's tool gets to a pose it cannot reach: a search of its whole joint space.

"Nearest" is the least of ``√(‖Δp‖² + (ℓ·θ)²)`` over the joints within their limits, with
``Δp`` the tool point's distance from the pose's, ``θ`` the angle between their rotations and
``ℓ = LENGTH_PER_RAD_M`` (a radian weighs as a metre, as in `smart.geometry.kinematics.pose_error`);
with ``position_only``, the least ``‖Δp‖``.

The search is a bounded Levenberg–Marquardt descent (joints at a limit that the step would
push through are held there) from the robot's start joints and from a fixed spread of
`SEEDS` starts over its joint box.  Its answer is the least found, so a result that flips
with the last bits of one descent (a start on the edge of two basins) does not flip the
answer: other starts find the same minimum.  Among minima within `TIE_M` of the least, the
one nearest the start joints is told (and of those as near, a fixed order's first), so that
two equal answers (a wrist flipped, a yaw of ±180°) are not chosen by rounding either.
`tests/smart/geometry/test_nearest.py` holds it to a dense sampling of each catalog robot's joints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.geometry.kinematics import RobotModel, pose_error

LENGTH_PER_RAD_M = 1.0
SEEDS = 32
SEED = 20261222  # the spread of starts is the same on every run and machine
TIE_M = 1e-6  # minima nearer each other than this are one answer
ITERATIONS = 400
_ORDER = 1.0 / np.arange(1.0, 65.0)  # of minima as near the start as each other, the least q·_ORDER


@dataclass(frozen=True)
class Nearest:
    """The joints ``q`` where the tool gets nearest, how far its point stays (m) and how far
    it stays turned (rad)."""

    q: np.ndarray
    position_m: float
    angle_rad: float
    position_only: bool = False

    @property
    def distance_m(self) -> float:
        """What the search minimised: the position alone, or with the angle weighed by ℓ."""
        if self.position_only:
            return self.position_m
        return float(np.hypot(self.position_m, LENGTH_PER_RAD_M * self.angle_rad))


def _residual(model: RobotModel, X: pin.SE3, q: np.ndarray, rows: int) -> tuple[np.ndarray, np.ndarray]:
    X_q, J = model.fk_jacobian(q)
    e = pose_error(X, X_q)[:rows]
    e[3:] *= LENGTH_PER_RAD_M
    J = J[:rows].copy()
    J[3:] *= LENGTH_PER_RAD_M
    return e, J


def descend(
    model: RobotModel, X_target: pin.SE3, q0: np.ndarray, *, position_only: bool = False
) -> np.ndarray:
    """The joints of the local minimum of the distance that a bounded Levenberg–Marquardt
    descent from ``q0`` ends at (a point where no joint can move the tool nearer)."""
    rows = 3 if position_only else 6
    lo, hi = model.q_min, model.q_max
    q = np.clip(np.array(q0, dtype=float), lo, hi)
    e, J = _residual(model, X_target, q, rows)
    f = float(e @ e)
    lam = 1e-3
    for _ in range(ITERATIONS):
        g = J.T @ e  # the way down (e is target minus tool)
        held = ((q <= lo) & (g < 0)) | ((q >= hi) & (g > 0))
        free = ~held
        if not free.any():
            break
        Jf = J[:, free]
        A = Jf.T @ Jf
        A.flat[:: A.shape[0] + 1] *= 1.0 + lam
        A.flat[:: A.shape[0] + 1] += lam
        q_new = q.copy()
        q_new[free] += np.linalg.solve(A, g[free])
        np.clip(q_new, lo, hi, out=q_new)
        e_new, J_new = _residual(model, X_target, q_new, rows)
        f_new = float(e_new @ e_new)
        if f_new < f:
            done = f - f_new <= 1e-15 * (1.0 + f) or np.abs(q_new - q).max() < 1e-12
            q, e, J, f = q_new, e_new, J_new, f_new
            lam = max(lam / 3.0, 1e-12)
            if done or f < 1e-24:
                break
        else:
            lam *= 8.0
            if lam > 1e10:
                break
    return q


def spread(model: RobotModel, count: int = SEEDS) -> np.ndarray:
    """``count`` starts spread over the joint box, the same on every call."""
    u = np.random.default_rng(SEED).uniform(0.0, 1.0, (count, model.dof))
    return model.q_min + u * (model.q_max - model.q_min)


def _nearest_at(model: RobotModel, X: pin.SE3, q: np.ndarray, position_only: bool) -> Nearest:
    err = pose_error(X, model.fk(q))
    return Nearest(q, float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:])), position_only)


def nearest(
    model: RobotModel,
    X_target: pin.SE3,
    start_q: np.ndarray,
    *,
    position_only: bool = False,
    seeds: int = SEEDS,
) -> Nearest:
    """Where ``model``'s tool gets nearest ``X_target`` (base frame), searched from ``start_q``
    and `spread`'s starts; of equal answers, the one nearest ``start_q``."""
    starts = [np.asarray(start_q, dtype=float), *spread(model, seeds)]
    found = [
        _nearest_at(model, X_target, descend(model, X_target, q0, position_only=position_only), position_only)
        for q0 in starts
    ]
    least = min(n.distance_m for n in found)
    ties = [n for n in found if n.distance_m <= least + TIE_M]
    gap = {id(n): float(np.linalg.norm(n.q - start_q)) for n in ties}
    nearest_start = min(gap.values())
    ties = [n for n in ties if gap[id(n)] <= nearest_start + TIE_M]  # a yaw of ±180° from 0°
    return min(ties, key=lambda n: float(n.q @ _ORDER[: model.dof]))


__all__ = ["LENGTH_PER_RAD_M", "Nearest", "descend", "nearest", "spread"]
