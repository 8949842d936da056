"""The grasp matrix of k contacts on one rigid body: load shares and internal wrench.

``G`` maps the wrenches ``[f_i; m_i]`` applied at points ``p_i`` to the net
wrench about a reference point.  About the points' centroid ``Σ r_i = 0``,
so ``G Gᵀ = diag(k I, k I + Σ(|r_i|² I − r_i r_iᵀ))``: the minimum-norm split
``Gᵀ (G Gᵀ)⁻¹ w`` needs one 3×3 solve, cheap enough for every tick.
"""

from __future__ import annotations

from math import sqrt

import numpy as np

from smart.geometry.frames import skew
from smart.gravity import G_MPS2


def grasp_matrix(points_W: np.ndarray, ref_W: np.ndarray) -> np.ndarray:
    """6×6k ``G``: the net wrench about ``ref_W`` from wrenches ``[f_i; m_i]`` applied at the points."""
    blocks = []
    for p in np.asarray(points_W, dtype=float):
        Gi = np.eye(6)
        Gi[3:, :3] = skew(p - ref_W)
        blocks.append(Gi)
    return np.hstack(blocks)


def split_into(points: np.ndarray, F: np.ndarray, M: np.ndarray, out: np.ndarray) -> None:
    """Minimum-norm wrenches (k×6, into ``out``) at ``points`` summing to the force ``F`` and
    the moment ``M`` about their centroid.

    Loops over floats, so that the same code runs as Python (a few calls, at check time) and
    compiled (every tick: `smart.kernels.grasp`)."""
    k = points.shape[0]
    c0 = c1 = c2 = 0.0
    for i in range(k):
        c0, c1, c2 = c0 + points[i, 0] / k, c1 + points[i, 1] / k, c2 + points[i, 2] / k
    rr = a00 = a11 = a22 = a01 = a02 = a12 = 0.0
    for i in range(k):
        x, y, z = points[i, 0] - c0, points[i, 1] - c1, points[i, 2] - c2
        rr += x * x + y * y + z * z
        a00, a11, a22 = a00 - x * x, a11 - y * y, a22 - z * z
        a01, a02, a12 = a01 - x * y, a02 - x * z, a12 - y * z
    a00, a11, a22 = a00 + k + rr, a11 + k + rr, a22 + k + rr
    c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
    c11, c12, c22 = a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    y0 = (c00 * M[0] + c01 * M[1] + c02 * M[2]) / det
    y1 = (c01 * M[0] + c11 * M[1] + c12 * M[2]) / det
    y2 = (c02 * M[0] + c12 * M[1] + c22 * M[2]) / det
    for i in range(k):
        x, y, z = points[i, 0] - c0, points[i, 1] - c1, points[i, 2] - c2
        out[i, 0] = F[0] / k + y1 * z - y2 * y
        out[i, 1] = F[1] / k + y2 * x - y0 * z
        out[i, 2] = F[2] / k + y0 * y - y1 * x
        out[i, 3], out[i, 4], out[i, 5] = y0, y1, y2


def internal_into(points: np.ndarray, wrenches: np.ndarray, out: np.ndarray) -> None:
    """The part (k×6, into ``out``) of the grasp wrenches in the null space of ``G``: it
    squeezes, moves nothing.  Python and compiled alike, as `split_into`."""
    k = points.shape[0]
    c0 = c1 = c2 = 0.0
    for i in range(k):
        c0, c1, c2 = c0 + points[i, 0] / k, c1 + points[i, 1] / k, c2 + points[i, 2] / k
    F = np.zeros(3)
    M = np.zeros(3)
    for i in range(k):
        x, y, z = points[i, 0] - c0, points[i, 1] - c1, points[i, 2] - c2
        w = wrenches[i]
        F[0], F[1], F[2] = F[0] + w[0], F[1] + w[1], F[2] + w[2]
        M[0] += w[3] + y * w[2] - z * w[1]
        M[1] += w[4] + z * w[0] - x * w[2]
        M[2] += w[5] + x * w[1] - y * w[0]
    split_into(points, F, M, out)
    for i in range(k):
        for j in range(6):
            out[i, j] = wrenches[i, j] - out[i, j]


def load_into(points: np.ndarray, ref: np.ndarray, wrench: np.ndarray, out: np.ndarray) -> None:
    """Minimum-norm split ``G⁺ w`` (k×6, into ``out``) of the wrench ``w`` about ``ref``: no
    internal force.  Python and compiled alike, as `split_into`."""
    k = points.shape[0]
    d = np.zeros(3)
    for i in range(k):
        for j in range(3):
            d[j] -= points[i, j] / k
    for j in range(3):
        d[j] += ref[j]
    F = wrench[:3]
    M = np.empty(3)
    M[0] = wrench[3] + d[1] * F[2] - d[2] * F[1]
    M[1] = wrench[4] + d[2] * F[0] - d[0] * F[2]
    M[2] = wrench[5] + d[0] * F[1] - d[1] * F[0]
    split_into(points, F, M, out)


def load_shares(points_W: np.ndarray, ref_W: np.ndarray, wrench_W: np.ndarray) -> np.ndarray:
    """Minimum-norm split ``G⁺ w`` (k×6) of a wrench about ``ref_W``: no internal force."""
    points = np.asarray(points_W, dtype=float)
    out = np.empty((len(points), 6))
    load_into(points, np.asarray(ref_W, dtype=float), np.asarray(wrench_W, dtype=float), out)
    return out


def payload_shares(points_W: np.ndarray, com_W: np.ndarray, mass_kg: float, g: float = G_MPS2) -> np.ndarray:
    """What each grasp must apply (k×6, world axes) to hold up ``mass_kg`` with no internal force."""
    return load_shares(points_W, com_W, np.array([0.0, 0.0, mass_kg * g, 0.0, 0.0, 0.0]))


def internal_wrench(points_W: np.ndarray, wrenches_W: np.ndarray) -> np.ndarray:
    """The part (k×6) of the grasp wrenches in the null space of ``G``: it squeezes, moves nothing."""
    w = np.asarray(wrenches_W, dtype=float)
    out = np.empty_like(w)
    internal_into(np.asarray(points_W, dtype=float), w, out)
    return out


def largest_force(parts: np.ndarray) -> float:
    """The largest of the rows' forces ``|parts[i, :3]|`` (0 for no rows).  Python and
    compiled alike, as `split_into`."""
    best = 0.0
    for i in range(parts.shape[0]):
        best = max(best, parts[i, 0] * parts[i, 0] + parts[i, 1] * parts[i, 1] + parts[i, 2] * parts[i, 2])
    return sqrt(best)


def internal_force_N(points_W: np.ndarray, wrenches_W: np.ndarray) -> float:
    """The largest internal force at any grasp (N): the figure the cell's goals are stated in."""
    return largest_force(internal_wrench(points_W, wrenches_W))
