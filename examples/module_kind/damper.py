"""DAMPER: a viscous damper that ends a chain (the template of a module kind, with
`damper_kernel.py`).

A module kind is this file and its kernel's.  The module declares its ports, fills its
parameters by the names its kernel's layout gives them (`fill`), reads its state back by name
(`part`), and names the kernel as its ``KERNEL``; its ``update`` runs that kernel on its own
(a network runs it in its compiled plan instead).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.kernels.layout import fill, floats, part
from smart.module import Module
from smart.port import PortSpec, PortState, Role, Space
from smart.waves import task_impedance

from . import damper_kernel as kernel


@dataclass(frozen=True)
class DamperConstants:
    """Damping per axis, and the port's impedance (``B_t``, ``B_r``)."""

    damping_t: float = 100.0  # N·s/m
    damping_r: float = 5.0  # N·m·s/rad
    B_t: float = 200.0
    B_r: float = 10.0

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (np.isfinite(value) and value >= 0 and (value > 0 or name.startswith("damping"))):
                raise ConstantsError(f"DAMPER constant {name} must be non-negative (B positive), got {value}")


class Damper(Module):
    """Port ``contact`` (UP, task space): whatever drives it meets a force ``c·v`` against its
    motion."""

    KIND = "DAMPER"
    KERNEL = kernel

    def __init__(
        self, name: str, constants: DamperConstants | None = None, X_W: pin.SE3 | None = None
    ) -> None:
        super().__init__(name)
        self.X_W = X_W if X_W is not None else pin.SE3.Identity()  # where the damped point starts
        c = constants or DamperConstants()
        self.contact = self._declare(
            PortSpec("contact", 6, Role.UP, Space.TASK, "damped point"), task_impedance(c.B_t, c.B_r)
        )
        self.P = np.zeros(floats(kernel.PARAMS.total))
        self.S = np.zeros(floats(kernel.STATE.total))
        self.set_constants(c)

    def set_constants(self, constants: DamperConstants) -> None:
        self.constants = c = constants
        self.contact.set_impedance(task_impedance(c.B_t, c.B_r))
        damping = [c.damping_t] * 3 + [c.damping_r] * 3
        fill(self.P, kernel.PARAMS, damping=damping, w=self.contact.W)

    @property
    def force(self) -> np.ndarray:
        """The force it took last tick (N, N·m), against the motion."""
        return part(self.S, kernel.STATE.force)

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        """At rest where it starts, taking no force: what drives it starts there."""
        return {"contact": PortState(self.X_W, np.zeros(6), np.zeros(6))}

    def update(self, t_s: float, dt_s: float) -> None:
        self._run(kernel.update, t_s, dt_s)
