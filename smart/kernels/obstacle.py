"""Where points are relative to a fixed box of the cell: the one implementation CLEARANCE (in
Python) and KEEP-OUT (compiled) share."""

from __future__ import annotations

from smart.kernels.jit import kernel


@kernel
def box_offsets(points, p, R, half, local, off) -> None:
    """Each point (rows of ``points``, world) in the box's frame (``p``, ``R``: its centre pose),
    and its offset from the box there (zero inside)."""
    for k in range(points.shape[0]):
        for j in range(3):
            x = 0.0
            for i in range(3):
                x += (points[k, i] - p[i]) * R[i, j]
            local[k, j] = x
            off[k, j] = x - min(max(x, -half[j]), half[j])
