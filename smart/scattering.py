"""Scattering operators in closed form (normalized waves), shared by modules and tests."""

from __future__ import annotations

import numpy as np

from smart.geometry.frames import skew


def rigid_jacobians(points: np.ndarray, centre: np.ndarray, s: float) -> np.ndarray:
    """Stacked normalized ``J̃_i = [[I, −s[d_i]×], [0, I]]`` (6N×6), ``d_i = x_i − centre``."""
    blocks = []
    for x in np.asarray(points, dtype=float):
        J = np.eye(6)
        J[:3, 3:] = -s * skew(x - centre)
        blocks.append(J)
    return np.vstack(blocks)


def rigid_junction_general(points: np.ndarray, B_t: float, B_r: float) -> np.ndarray:
    """``b = (2 J (JᵀJ)⁻¹ Jᵀ − I) a`` with a full 6×6 inverse, about the first point."""
    points = np.asarray(points, dtype=float)
    J = rigid_jacobians(points, points[0], np.sqrt(B_t / B_r))
    return 2.0 * J @ np.linalg.solve(J.T @ J, J.T) - np.eye(J.shape[0])


def rigid_junction(
    points: np.ndarray, B_t: float, B_r: float, *, internal_absorption: float = 0.0
) -> np.ndarray:
    """The same operator about the centroid, where ``JᵀJ = diag(N I, N I + s² Σ XᵢᵀXᵢ)``.

    This is the paper's ``D_cr`` form: one 3×3 inverse instead of 6×6.

    ``internal_absorption`` α: of the incoming wave's internal part (``(I − P) a``, with
    ``P = J (JᵀJ)⁻¹ Jᵀ`` the rigid motions: what squeezes the object) the junction returns only
    ``1 − α``, reflected as before; the rigid part passes as before.  ``S + α (I − S)/2``: its
    eigenvalues are 1 on the rigid motions and ``α − 1`` on the internal ones, so it stays
    passive (norm 1), lossless only at α = 0.  A robot held in a rigid grasp reflects the
    internal part fully too, so behind a delayed link a lossless junction and its robots keep
    a squeeze's wave going back and forth; absorbing part of it lets the echo die out.
    """
    points = np.asarray(points, dtype=float)
    n = len(points)
    s = np.sqrt(B_t / B_r)
    c = points.mean(axis=0)
    J = rigid_jacobians(points, c, s)
    rot = n * np.eye(3)
    for x in points:
        X = skew(x - c)
        rot += s * s * X.T @ X
    inv = np.zeros((6, 6))
    inv[:3, :3] = np.eye(3) / n
    inv[3:, 3:] = np.linalg.inv(rot)
    S = 2.0 * J @ inv @ J.T - np.eye(6 * n)
    return S + internal_absorption * 0.5 * (np.eye(6 * n) - S) if internal_absorption else S


def robot_kin_scattering(Jn: np.ndarray) -> np.ndarray:
    """ROBOT-KIN as one matrix on ``[a_task; a_joint]`` → ``[b_task; b_joint]``."""
    m, n = Jn.shape
    A = np.linalg.inv(np.eye(n) + Jn.T @ Jn)
    S22 = -A @ (Jn.T @ Jn - np.eye(n))
    S21 = 2.0 * A @ Jn.T
    S11 = Jn @ S21 - np.eye(m)
    S12 = Jn @ (np.eye(n) + S22)
    return np.block([[S11, S12], [S21, S22]])


def normalized_jacobian(J: np.ndarray, B_task: np.ndarray, B_joint: np.ndarray) -> np.ndarray:
    """``J̃ = W_task J W_joint⁻¹``."""
    return np.sqrt(B_task)[:, None] * J / np.sqrt(B_joint)[None, :]
