"""WALL: a stiff one-sided virtual plane that a chain's point can press on."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from smart.errors import ConstantsError
from smart.events import Event, EventKind
from smart.kernels import wall as kernel
from smart.kernels.layout import fill, floats, part
from smart.kernels.wall import PARAMS, STATE
from smart.module import Module
from smart.port import PortSpec, PortState, Role, Space
from smart.waves import task_impedance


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
    Frictionless: no tangential force, no torque (`smart.kernels.wall`).
    """

    KIND = "WALL"
    KERNEL = kernel

    def __init__(self, name: str, constants: WallConstants) -> None:
        super().__init__(name)
        self.contact = self._declare(
            PortSpec("contact", 6, Role.UP, Space.TASK, "touching point, world axes"),
            task_impedance(constants.B_t, constants.B_r),
        )
        self.P = np.zeros(floats(PARAMS.total))
        self.S = np.zeros(floats(STATE.total))
        self.set_constants(constants)

    def set_constants(self, constants: WallConstants) -> None:
        self.constants = c = constants
        self.contact.set_impedance(task_impedance(c.B_t, c.B_r))
        self._n = np.array(c.normal, dtype=float) / np.linalg.norm(c.normal)
        self._p0 = np.array(c.point_m, dtype=float)
        fill(
            self.P,
            PARAMS,
            normal=self._n,
            point=self._p0,
            stiffness=c.stiffness_N_per_m,
            damping=c.damping_Ns_per_m,
            gain=c.drift_gain_per_s,
            w=self.contact.W,
        )

    @property
    def x(self) -> np.ndarray:
        """Where the touching point is (world)."""
        return part(self.S, STATE.point)

    @property
    def force_N(self) -> float:
        return float(self.S[STATE.force.at])

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        ref = self.contact.fwd.value
        x = ref.x if ref is not None else None
        return {"contact": PortState(x, np.zeros(6), np.zeros(6))}

    def init(self, states: Mapping[str, PortState]) -> None:
        ref = self.contact.fwd.value
        if ref is not None:
            self.x[:] = ref.x.translation
        self.contact.b[:] = self.contact.a

    def penetration_m(self) -> float:
        return float(-self._n @ (self.x - self._p0))

    def update(self, t_s: float, dt_s: float) -> None:
        self._run(kernel.update, t_s, dt_s)

    def kernel_event(self, key: int, v1: float, v2: float, t_s: float) -> None:
        self._events.append(Event(EventKind.CONTACT, self.name, t_s, f"touching the wall ({v1:.1f} N)", v1))
