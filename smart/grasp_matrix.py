"""The grasp matrix of k contacts on one rigid body: load shares and internal wrench.

``G`` maps the wrenches ``[f_i; m_i]`` applied at points ``p_i`` to the net
wrench about a reference point.  About the points' centroid ``Σ r_i = 0``,
so ``G Gᵀ = diag(k I, k I + Σ(|r_i|² I − r_i r_iᵀ))``: the minimum-norm split
``Gᵀ (G Gᵀ)⁻¹ w`` needs one 3×3 solve, cheap enough for every tick.
"""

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


def _split(r: list[tuple[float, float, float]], F, M) -> np.ndarray:
    """Minimum-norm wrenches (k×6) at points ``r`` (about their centroid) summing to ``(F, M)``.

    Plain floats: for two or three grasps this is ten times faster than numpy's small-array calls.
    """
    k = len(r)
    rr = sum(x * x + y * y + z * z for x, y, z in r)
    d = k + rr
    a00 = d - sum(x * x for x, _, _ in r)
    a11 = d - sum(y * y for _, y, _ in r)
    a22 = d - sum(z * z for _, _, z in r)
    a01 = -sum(x * y for x, y, _ in r)
    a02 = -sum(x * z for x, _, z in r)
    a12 = -sum(y * z for _, y, z in r)
    c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
    c11, c12, c22 = a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    m0, m1, m2 = M
    y0 = (c00 * m0 + c01 * m1 + c02 * m2) / det
    y1 = (c01 * m0 + c11 * m1 + c12 * m2) / det
    y2 = (c02 * m0 + c12 * m1 + c22 * m2) / det
    f0, f1, f2 = F[0] / k, F[1] / k, F[2] / k
    return np.array(
        [(f0 + y1 * z - y2 * y, f1 + y2 * x - y0 * z, f2 + y0 * y - y1 * x, y0, y1, y2) for x, y, z in r]
    )


def _centred(points_W) -> tuple[list[tuple[float, float, float]], tuple[float, float, float]]:
    pts = [(float(p[0]), float(p[1]), float(p[2])) for p in points_W]
    k = len(pts)
    c = (sum(p[0] for p in pts) / k, sum(p[1] for p in pts) / k, sum(p[2] for p in pts) / k)
    return [(x - c[0], y - c[1], z - c[2]) for x, y, z in pts], c


def load_shares(points_W: np.ndarray, ref_W: np.ndarray, wrench_W: np.ndarray) -> np.ndarray:
    """Minimum-norm split ``G⁺ w`` (k×6) of a wrench about ``ref_W``: no internal force."""
    r, c = _centred(points_W)
    F = [float(x) for x in wrench_W[:3]]
    d = (ref_W[0] - c[0], ref_W[1] - c[1], ref_W[2] - c[2])
    M = (
        wrench_W[3] + d[1] * F[2] - d[2] * F[1],
        wrench_W[4] + d[2] * F[0] - d[0] * F[2],
        wrench_W[5] + d[0] * F[1] - d[1] * F[0],
    )
    return _split(r, F, M)


def payload_shares(points_W: np.ndarray, com_W: np.ndarray, mass_kg: float, g: float = 9.81) -> np.ndarray:
    """What each grasp must apply (k×6, world axes) to hold up ``mass_kg`` with no internal force."""
    return load_shares(points_W, com_W, np.array([0.0, 0.0, mass_kg * g, 0.0, 0.0, 0.0]))


def internal_wrench(points_W: np.ndarray, wrenches_W: np.ndarray) -> np.ndarray:
    """The part (k×6) of the grasp wrenches in the null space of ``G``: it squeezes, moves nothing."""
    w = np.asarray(wrenches_W, dtype=float)
    r, _ = _centred(points_W)
    rows = w.tolist()
    F = [sum(row[i] for row in rows) for i in range(3)]
    M = [
        sum(row[3] + y * row[2] - z * row[1] for row, (x, y, z) in zip(rows, r, strict=True)),
        sum(row[4] + z * row[0] - x * row[2] for row, (x, y, z) in zip(rows, r, strict=True)),
        sum(row[5] + x * row[1] - y * row[0] for row, (x, y, z) in zip(rows, r, strict=True)),
    ]
    return w - _split(r, F, M)


def internal_force_N(points_W: np.ndarray, wrenches_W: np.ndarray) -> float:
    """The largest internal force at any grasp (N): the figure the cell's goals are stated in."""
    internal = internal_wrench(points_W, wrenches_W)
    return float(np.linalg.norm(internal[:, :3], axis=1).max())
