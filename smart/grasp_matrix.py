"""The grasp matrix of k contacts on one rigid body: payload shares and internal wrench."""

from __future__ import annotations

import numpy as np

from smart.scattering import skew


def grasp_matrix(points_W: np.ndarray, ref_W: np.ndarray) -> np.ndarray:
    """6×6k ``G``: the net wrench about ``ref_W`` from wrenches ``[f_i; m_i]`` applied at the points."""
    blocks = []
    for p in np.asarray(points_W, dtype=float):
        Gi = np.eye(6)
        Gi[3:, :3] = skew(p - ref_W)
        blocks.append(Gi)
    return np.hstack(blocks)


def load_shares(points_W: np.ndarray, ref_W: np.ndarray, wrench_W: np.ndarray) -> np.ndarray:
    """Minimum-norm split ``G⁺ w`` (k×6) of a wrench about ``ref_W``: no internal force."""
    G = grasp_matrix(points_W, ref_W)
    return (np.linalg.pinv(G) @ wrench_W).reshape(-1, 6)


def payload_shares(points_W: np.ndarray, com_W: np.ndarray, mass_kg: float, g: float = 9.81) -> np.ndarray:
    """What each grasp must apply (k×6, world axes) to hold up ``mass_kg`` with no internal force."""
    return load_shares(points_W, com_W, np.array([0.0, 0.0, mass_kg * g, 0.0, 0.0, 0.0]))


def internal_wrench(points_W: np.ndarray, wrenches_W: np.ndarray, ref_W: np.ndarray) -> np.ndarray:
    """The part (k×6) of the grasp wrenches in the null space of ``G``: it squeezes, moves nothing."""
    G = grasp_matrix(points_W, ref_W)
    w = np.asarray(wrenches_W, dtype=float).reshape(-1)
    return (w - np.linalg.pinv(G) @ (G @ w)).reshape(-1, 6)


def internal_force_N(points_W: np.ndarray, wrenches_W: np.ndarray, ref_W: np.ndarray) -> float:
    """The largest internal force at any grasp (N): the figure the cell's goals are stated in."""
    internal = internal_wrench(points_W, wrenches_W, ref_W)
    return float(np.linalg.norm(internal[:, :3], axis=1).max())
