"""A run moved by the last bits: start joints nudged, the physics' gravity scaled.

A different CPU, BLAS or library build changes the last bits of a run; a figure that only
holds on the machine it was measured on is not a figure of the product.  A `Perturbation`
does on purpose what another machine does by accident, so that a test (or a user) can see
whether a result holds: every simulated robot, pybullet's or an ideal one, starts with each
joint moved by ``±joints_rad``, and pybullet's gravity is scaled by ``1 + gravity_rel``
(the controller's models keep the nominal value, as a real cell's would differ from them).

The environment variable ``SMART_PERTURB`` sets the perturbation of every cell and ideal
robot a process builds, e.g. ``SMART_PERTURB="joints=1e-9,gravity=1e-12,seed=2"``; unset or
empty, runs are exact.
"""

from __future__ import annotations

import os
import zlib
from dataclasses import dataclass

import numpy as np

from smart.errors import SmartError

ENV = "SMART_PERTURB"


class PerturbationError(SmartError, ValueError):
    """A perturbation spec that cannot be read."""


@dataclass(frozen=True)
class Perturbation:
    """How far a run is moved from the exact one: ``joints_rad`` on each start joint (m for a
    prismatic one), signs drawn per robot from ``seed``; pybullet's gravity times
    ``1 + gravity_rel``."""

    joints_rad: float = 0.0
    gravity_rel: float = 0.0
    seed: int = 1

    def __post_init__(self) -> None:
        for name in ("joints_rad", "gravity_rel"):
            value = getattr(self, name)
            if not np.isfinite(value) or abs(value) > 1e-3:
                raise PerturbationError(f"perturbation {name}={value}: needs a finite size within 1e-3")

    @property
    def exact(self) -> bool:
        return self.joints_rad == 0.0 and self.gravity_rel == 0.0

    def start_joints(self, robot: str, q: np.ndarray) -> np.ndarray:
        """``q`` moved by ``±joints_rad`` on each joint, the same signs for the same robot and seed."""
        q = np.array(q, dtype=float)
        if self.joints_rad == 0.0:
            return q
        rng = np.random.default_rng([self.seed, zlib.crc32(robot.encode())])
        return q + self.joints_rad * rng.choice((-1.0, 1.0), q.shape)

    def gravity(self, g_mps2: float) -> float:
        return g_mps2 * (1.0 + self.gravity_rel)

    @classmethod
    def parse(cls, spec: str) -> Perturbation:
        """``joints=1e-9,gravity=1e-12,seed=2`` (any of the three; empty: exact)."""
        keys = {"joints": "joints_rad", "gravity": "gravity_rel", "seed": "seed"}
        values: dict[str, float | int] = {}
        for item in filter(None, (part.strip() for part in spec.split(","))):
            key, sep, text = item.partition("=")
            if not sep or key.strip() not in keys:
                raise PerturbationError(
                    f"perturbation '{item}': expected KEY=VALUE with KEY one of {', '.join(keys)}"
                )
            try:
                value = int(text) if key.strip() == "seed" else float(text)
            except ValueError:
                raise PerturbationError(f"perturbation '{item}': '{text}' is not a number") from None
            values[keys[key.strip()]] = value
        return cls(**values)  # type: ignore[arg-type]

    @classmethod
    def from_env(cls) -> Perturbation:
        """The perturbation ``SMART_PERTURB`` asks for (exact when unset)."""
        return cls.parse(os.environ.get(ENV, ""))


__all__ = ["ENV", "Perturbation", "PerturbationError"]
