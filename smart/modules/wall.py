"""WALL: a stiff one-sided virtual plane that a chain's point can press on."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from smart.errors import ConstantsError
from smart.events import EventKind
from smart.module import Module
from smart.port import PortSpec, PortState, Role, Space
from smart.waves import SQRT2, task_impedance


@dataclass(frozen=True)
class WallConstants:
    """A plane through ``point_m`` with outward ``normal``; stiffness N/m, damping N·s/m."""

    point_m: tuple[float, float, float]
    normal: tuple[float, float, float]
    stiffness_N_per_m: float = 1e4
    damping_Ns_per_m: float = 50.0
    B_t: float = 200.0
    B_r: float = 10.0
    drift_gain_per_s: float = 2.0

    def __post_init__(self) -> None:
        if self.drift_gain_per_s < 0:
            raise ConstantsError("WALL: drift_gain_per_s must be ≥ 0")
        if self.stiffness_N_per_m <= 0 or self.damping_Ns_per_m < 0:
            raise ConstantsError("WALL: stiffness must be > 0 and damping ≥ 0")
        if np.linalg.norm(self.normal) < 1e-9:
            raise ConstantsError("WALL: the normal must be a non-zero vector")


class Wall(Module):
    """Port ``contact`` (UP): the point's position is integrated from its wave velocity and
    drawn slowly toward the forward-passed pose, so it agrees with where the robots go.

    In contact the wall pushes back along the normal with an implicit (backward
    Euler) spring and damper, which only dissipates: passive by construction.
    Frictionless: no tangential force, no torque.
    """

    KIND = "WALL"

    def __init__(self, name: str, constants: WallConstants) -> None:
        super().__init__(name)
        self.contact = self._declare(
            PortSpec("contact", 6, Role.UP, Space.TASK, "touching point, world axes"),
            task_impedance(constants.B_t, constants.B_r),
        )
        self.x = np.zeros(3)
        self.force_N = 0.0
        self.set_constants(constants)

    def set_constants(self, constants: WallConstants) -> None:
        self.constants = constants
        self.contact.set_impedance(task_impedance(constants.B_t, constants.B_r))
        self._n = np.array(constants.normal, dtype=float) / np.linalg.norm(constants.normal)
        self._p0 = np.array(constants.point_m, dtype=float)

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        ref = self.contact.fwd.value
        x = ref.x if ref is not None else None
        return {"contact": PortState(x, np.zeros(6), np.zeros(6))}

    def init(self, states: Mapping[str, PortState]) -> None:
        ref = self.contact.fwd.value
        if ref is not None:
            self.x = np.array(ref.x.translation, dtype=float)
        self.contact.b[:] = self.contact.a

    def penetration_m(self) -> float:
        return float(-self._n @ (self.x - self._p0))

    def update(self, t_s: float, dt_s: float) -> None:
        port = self.contact
        c = self.constants
        alpha_vec = SQRT2 * port.W_inv * port.a  # velocity if no force
        n = self._n
        B = port.B[0]
        delta = self.penetration_m()
        kc = c.stiffness_N_per_m * dt_s + c.damping_Ns_per_m
        # Force on the module along n: φ = −K δ⁺ + c u, with δ⁺ = δ − dt u and u = α − φ/B.
        alpha = float(n @ alpha_vec[:3])
        phi = (-c.stiffness_N_per_m * delta + kc * alpha) / (1.0 + kc / B)
        if phi >= 0.0:
            phi = 0.0
        f = np.zeros(6)
        f[:3] = phi * n
        port.b[:] = port.a - SQRT2 * port.W_inv * f
        v = alpha_vec[:3] - f[:3] / B
        self.x = self.x + dt_s * v
        ref = port.fwd.value
        if ref is not None:
            self.x += (c.drift_gain_per_s * dt_s) * (ref.x.translation - self.x)
        self.force_N = -phi
        self._flag("contact", phi < 0.0, EventKind.CONTACT, t_s, f"touching the wall ({-phi:.1f} N)", -phi)
