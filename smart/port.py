"""Ports: where a module meets a link.  Waves travel both ways, references forward."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from smart.kernels.layout import JOINT_REF, TASK_REF, at, floats, read_pose, write_pose
from smart.waves import SQRT2

if TYPE_CHECKING:
    from smart.module import Module


class Role(Enum):
    """Which way a port faces.  References (poses) flow from DOWN ports to UP ports."""

    UP = "up"  # faces upstream (the command side): receives the reference
    DOWN = "down"  # faces downstream (the robot side): sends the reference


class Space(Enum):
    """What a port's vectors mean."""

    TASK = "task"  # [linear; angular] twist/wrench of a point, in the port's frame axes
    JOINT = "joint"  # joint velocities / torques


class Reference(NamedTuple):
    """What a module passes forward alongside its waves.

    ``x`` is a pose (``pinocchio.SE3``) on task ports or a joint vector on joint
    ports; ``v`` the matching twist (point velocity, angular velocity) or joint
    velocity.  Immutable once emitted, so delay lines may keep references.
    """

    x: Any
    v: np.ndarray


@dataclass(frozen=True)
class PortState:
    """A port's steady state: where it is, how fast it moves, what force acts on it."""

    x: Any
    v: np.ndarray
    f: np.ndarray

    def seen_from_partner(self) -> PortState:
        """The same link seen from the other end: same motion, opposite force."""
        return PortState(self.x, self.v, -self.f)


TASK_SLOT = floats(TASK_REF.total)


def slot_size(space: Space, dim: int) -> int:
    """Floats a reference of this port takes in a slot buffer (`TASK_REF`, `JOINT_REF`)."""
    return TASK_SLOT if space is Space.TASK else floats(JOINT_REF.total, dim)


class Slot:
    """A reference's cell, kept as floats in a buffer (``buf[off]`` is 1 when it holds one), so
    compiled modules read and write it in place; linked ports share one when there is no delay.

    ``value`` gives and takes a `Reference` (a copy: what a module emitted stays as it was)."""

    __slots__ = ("buf", "dim", "off", "space")

    def __init__(self, space: Space, dim: int, buf: np.ndarray | None = None, off: int = 0) -> None:
        self.space, self.dim = space, dim
        self.buf = np.zeros(slot_size(space, dim)) if buf is None else buf
        self.off = off

    @property
    def value(self) -> Reference | None:
        b, o = self.buf, self.off
        if b[o] == 0.0:
            return None
        if self.space is Space.TASK:
            v = o + TASK_REF.twist.at
            return Reference(read_pose(b, o + TASK_REF.p.at), b[v : v + 6].copy())
        n = self.dim
        q, qd = o + at(JOINT_REF.q, n), o + at(JOINT_REF.qd, n)
        return Reference(b[q : q + n].copy(), b[qd : qd + n].copy())

    @value.setter
    def value(self, ref: Reference | None) -> None:
        b, o = self.buf, self.off
        if ref is None:
            b[o] = 0.0
            return
        if self.space is Space.TASK:
            write_pose(b, o + TASK_REF.p.at, ref.x)
            v = o + TASK_REF.twist.at
            b[v : v + 6] = ref.v
        else:
            n = self.dim
            q, qd = o + at(JOINT_REF.q, n), o + at(JOINT_REF.qd, n)
            b[q : q + n] = ref.x
            b[qd : qd + n] = ref.v
        b[o] = 1.0

    def copy_from(self, other: Slot) -> None:
        """Take ``other``'s reference as it is now (floats copied)."""
        n = slot_size(self.space, self.dim)
        self.buf[self.off : self.off + n] = other.buf[other.off : other.off + n]


@dataclass(frozen=True)
class PortSpec:
    """The declaration of a port: its name, size, direction and meaning."""

    name: str
    dim: int
    role: Role
    space: Space
    doc: str = ""


@dataclass(eq=False)
class Port:
    """A port instance.  ``a`` is read by the module, ``b`` written in place (``b[:] = ...``)."""

    module: Module
    spec: PortSpec
    B: np.ndarray
    W: np.ndarray = field(init=False)
    W_inv: np.ndarray = field(init=False)
    a: np.ndarray = field(init=False)
    b: np.ndarray = field(init=False)
    fwd: Slot = field(init=False)

    def __post_init__(self) -> None:
        self.set_impedance(self.B)
        self.a = np.zeros(self.spec.dim)
        self.b = np.zeros(self.spec.dim)
        self.fwd = Slot(self.spec.space, self.spec.dim)

    def set_impedance(self, B: np.ndarray) -> None:
        B = np.asarray(B, dtype=float).reshape(-1)
        if B.shape != (self.spec.dim,) or np.any(B <= 0) or not np.all(np.isfinite(B)):
            raise ValueError(f"port {self.path}: impedance must be {self.spec.dim} positive numbers, got {B}")
        self.B = B
        self.W = np.sqrt(B)
        self.W_inv = 1.0 / self.W

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def dim(self) -> int:
        return self.spec.dim

    @property
    def path(self) -> str:
        """``module.port``, the name used in messages and in `Network.connect`."""
        return f"{self.module.name}.{self.spec.name}"

    def velocity(self) -> np.ndarray:
        """Port velocity from the current waves."""
        return self.W_inv * (self.a + self.b) / SQRT2

    def force(self) -> np.ndarray:
        """Force on the module at this port from the current waves."""
        return self.W * (self.a - self.b) / SQRT2

    def state_from_waves(self, x: Any, a: np.ndarray, b: np.ndarray) -> PortState:
        """The state (at pose ``x``) that the waves ``a`` in and ``b`` out carry."""
        return PortState(x, self.W_inv * (a + b) / SQRT2, self.W * (a - b) / SQRT2)

    def emit_state(self, state: PortState) -> None:
        """Write the outgoing wave that realises ``state`` (used to prime a new port)."""
        self.b[:] = (self.W * state.v - self.W_inv * state.f) / SQRT2

    def incoming_for(self, state: PortState) -> np.ndarray:
        """The incoming wave this port sees when it is in ``state``."""
        return (self.W_inv * state.f + self.W * state.v) / SQRT2
