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
        local = (points_W - self.X_W.translation) @ self.X_W.rotation
        half = np.array(self.half_m)
        return local, local - np.clip(local, -half, half)
