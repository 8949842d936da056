"""A box: a part a robot can hold (beam, plate) or a fixed obstacle (table)."""

from __future__ import annotations

from dataclasses import dataclass, field

import pinocchio as pin

from smart.errors import SimError
from smart.gravity import G_MPS2


@dataclass(frozen=True)
class BoxSpec:
    """A box: full size in m, mass in kg (0 = fixed obstacle), pose of its centre in the world.

    ``grasps`` names grasp frames in the object frame (tool z pointing into the
    object, as a gripper approaches it).
    """

    name: str
    size_m: tuple[float, float, float]
    mass_kg: float
    X_W: pin.SE3
    grasps: dict[str, pin.SE3] = field(default_factory=dict)
    rgba: tuple[float, float, float, float] = (0.8, 0.6, 0.2, 1.0)

    def __post_init__(self) -> None:
        if min(self.size_m) <= 0:
            raise SimError(f"object '{self.name}': every size must be > 0 m, got {self.size_m}")
        if self.mass_kg < 0:
            raise SimError(f"object '{self.name}': mass must be ≥ 0 kg, got {self.mass_kg}")

    @property
    def weight_N(self) -> float:
        return G_MPS2 * self.mass_kg
