"""The grasp matrix's split and internal wrench, compiled from `smart.geometry.grasp_matrix` (the same
functions: they run as Python at check time and as machine code every tick), and the squeeze
on a held object from its holders' wrist sensors."""

from __future__ import annotations

from numba.extending import register_jitable

from smart.geometry import grasp_matrix as _gm
from smart.kernels.gather import gather
from smart.kernels.jit import kernel
from smart.kernels.kmath import rotate

register_jitable(_gm.split_into)  # what the compiled ones call
internal_into = kernel(_gm.internal_into)
load_into = kernel(_gm.load_into)
largest_force = kernel(_gm.largest_force)


@kernel
def points_into(obj_p, obj_R, offsets, points) -> None:
    """Where the holders at ``offsets`` (k×3, object frame) are in the world, the object at
    ``obj_p``, ``obj_R``."""
    for i in range(offsets.shape[0]):
        rotate(obj_R, offsets[i], points[i])
        for j in range(3):
            points[i, j] += obj_p[j]


@kernel
def excess_into(parts, R_BW, out) -> None:
    """Each holder's load from the squeeze (rows of ``out``): minus its internal force
    (``parts``, world axes) in its base axes (``R_BW``, k×3×3); moments left out."""
    for i in range(parts.shape[0]):
        rotate(R_BW[i], parts[i, :3], out[i, :3])
        for r in range(3):
            out[i, r] = -out[i, r]
            out[i, 3 + r] = 0.0


@kernel
def squeeze_excess(points, wrenches, parts, R_BW, excess, rows, loads, peak) -> None:
    """The internal part of each holder's wrench (rows of ``parts``: holders with their tools
    at ``points`` applying ``wrenches``), then `excess_into`: what every holder's wrist sensing
    needs once a tick; each holder's load also into its row (``rows``) of ``loads`` (a robot's
    ``excess_load``), and the largest internal force into ``peak[0]``."""
    internal_into(points, wrenches, parts)
    excess_into(parts, R_BW, excess)
    peak[0] = largest_force(parts)
    for i in range(rows.shape[0]):
        for x in range(6):
            loads[rows[i], x] = excess[i, x]


@kernel
def shares_into(obj_p, obj_R, offsets, weight, points, shares, R_BW, shares_B) -> None:
    """Each holder's share of the object's ``weight`` (world axes, about its centre; rows of
    ``shares``: the minimum-norm split, no internal force), and the same in its base axes
    (``R_BW``, k×3×3) into ``shares_B``; holders at ``offsets`` (object frame), ``points``
    scratch."""
    points_into(obj_p, obj_R, offsets, points)
    load_into(points, obj_p, weight, shares)
    for i in range(shares.shape[0]):
        rotate(R_BW[i], shares[i, :3], shares_B[i, :3])
        rotate(R_BW[i], shares[i, 3:], shares_B[i, 3:])


@kernel
def squeeze_held(h) -> None:
    """A held part's squeeze (`squeeze_excess`), its holders' wrist readings and tool positions
    gathered first where they are kept (``h``: a `smart.kernels.held_io.HeldIO`)."""
    gather(h.G, h.readings)
    squeeze_excess(h.points, h.wrenches, h.parts, h.R_BW, h.excess, h.rows, h.loads, h.peak)
