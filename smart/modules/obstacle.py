"""A fixed box of the cell (a table, a wall) as the keep-off modules see it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class Obstacle:
    """A fixed box of the cell: centre pose in the world and half sizes (m)."""

    name: str
    X_W: pin.SE3
    half_m: tuple[float, float, float]

    @classmethod
    def of_box(cls, box) -> Obstacle:
        """The obstacle a fixed box of the cell (a `BoxSpec`: name, size, pose) makes."""
        return cls(box.name, box.X_W, tuple(s / 2 for s in box.size_m))

    def offsets(self, points_W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each point in the box's frame, and its offset from the box there (zero inside)."""
        from smart.kernels.obstacle import box_offsets

        points = np.ascontiguousarray(points_W, dtype=float).reshape(-1, 3)
        local, off = np.empty_like(points), np.empty_like(points)
        R = np.ascontiguousarray(self.X_W.rotation)
        box_offsets(points, self.X_W.translation, R, np.array(self.half_m), local, off)
        return local, off
