"""KBI: a virtual mass–spring–damper that filters a command and terminates a chain."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.events import Event, EventKind
from smart.fastmath import clip
from smart.kernels import kbi as kernel
from smart.kernels.kbi import PARAMS, STATE
from smart.kernels.kmath import MINUS_SCRATCH, PLUS_SCRATCH, minus, plus
from smart.kernels.layout import fill, floats, part, read_pose, write_pose
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space
from smart.waves import task_impedance


@dataclass(frozen=True)
class KbiConstants:
    """Filter constants (SI).  The defaults are those of a working dual-lift prototype.

    The spring force saturates at ``force_max_N`` / ``torque_max_Nm`` per axis:
    it must exceed the robots' damping at the top speed (``Z_c v_max``).
    ``offset_decay_per_s`` is how fast a stretch inherited at insertion is
    handed back to the reference.  The defaults scale rotation like the port
    impedance (``I/m = K_r/K_t = B_r/B_t``), so translation and rotation filter
    alike and chains that follow one rigid path stay rigid with each other.
    """

    B_t: float = 200.0
    B_r: float = 10.0
    mass_kg: float = 10.0
    inertia_kgm2: float = 0.5
    K_t: float = 4e4
    K_r: float = 2e3
    damping_t: float = 200.0
    damping_r: float = 10.0
    force_max_N: float = 300.0
    torque_max_Nm: float = 100.0
    offset_decay_per_s: float = 1.0

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (np.isfinite(value) and (value > 0 or (name == "offset_decay_per_s" and value >= 0))):
                raise ConstantsError(f"KBI constant {name} must be positive, got {value}")


class Kbi(Module):
    """Upstream port ``up`` drives a spring and damper on a virtual body; ``down`` moves with it.

    The body's pose goes forward.  A blocked robot downstream reflects a wave
    that decelerates the body; the spring's stretch is what an operator feels.
    With a reference from upstream the spring's anchor is that reference
    (plus any stretch inherited at insertion, decaying); without one the anchor
    moves with the upstream port's velocity and the module is passive.
    Integration is the implicit midpoint rule, exact for the linear regime
    (`smart.kernels.kbi`).
    """

    KIND = "KBI"
    KERNEL = kernel

    def __init__(self, name: str, constants: KbiConstants | None = None) -> None:
        super().__init__(name)
        c = constants or KbiConstants()
        B = task_impedance(c.B_t, c.B_r)
        self.up = self._declare(PortSpec("up", 6, Role.UP, Space.TASK, "spring anchor"), B)
        self.down = self._declare(PortSpec("down", 6, Role.DOWN, Space.TASK, "virtual body"), B)
        self.P = np.zeros(floats(PARAMS.total))
        self.S = np.zeros(floats(STATE.total))
        self.X_body = self.X_anchor = pin.SE3.Identity()
        self.set_constants(c)

    def set_constants(self, constants: KbiConstants) -> None:
        c = constants
        self.constants = c
        B = task_impedance(c.B_t, c.B_r)
        self.up.set_impedance(B)
        self.down.set_impedance(B)
        self._M = np.array([c.mass_kg] * 3 + [c.inertia_kgm2] * 3)
        self._K = np.array([c.K_t] * 3 + [c.K_r] * 3)
        self._Fmax = np.array([c.force_max_N] * 3 + [c.torque_max_Nm] * 3)
        damping = [c.damping_t] * 3 + [c.damping_r] * 3
        fill(
            self.P,
            PARAMS,
            mass=self._M,
            stiffness=self._K,
            damping=damping,
            limit=self._Fmax,
            decay=c.offset_decay_per_s,
            w_up=self.up.W,
            w_down=self.down.W,
        )

    # -- the state, as the kernel keeps it ------------------------------------------
    @property
    def X_body(self) -> pin.SE3:
        return read_pose(self.S, STATE.body_p.at)

    @X_body.setter
    def X_body(self, X: pin.SE3) -> None:
        write_pose(self.S, STATE.body_p.at, X)

    @property
    def X_anchor(self) -> pin.SE3:
        return read_pose(self.S, STATE.anchor_p.at)

    @X_anchor.setter
    def X_anchor(self, X: pin.SE3) -> None:
        write_pose(self.S, STATE.anchor_p.at, X)

    @property
    def V(self) -> np.ndarray:
        return part(self.S, STATE.vel)

    @property
    def stretch(self) -> np.ndarray:
        """Anchor ⊖ body, world axes."""
        return part(self.S, STATE.stretch)

    @property
    def offset(self) -> np.ndarray:
        """Anchor ⊖ reference: the stretch inherited at insertion, decaying."""
        return part(self.S, STATE.offset)

    @property
    def spring_force(self) -> np.ndarray:
        return part(self.S, STATE.force)

    @property
    def saturated(self) -> bool:
        return bool(self.S[STATE.saturated.at])

    # -- start where the robots are ------------------------------------------------
    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        down = known["down"]
        F = -down.f  # steady state: the spring carries what the robots need
        e = clip(F, -0.999 * self._Fmax, 0.999 * self._Fmax) / self._K
        return {"down": down, "up": PortState(_plus(down.x, e), down.v, F)}

    def init(self, states: Mapping[str, PortState]) -> None:
        down, up = states["down"], states["up"]
        self.X_body = pin.SE3(down.x)
        self.V[:] = down.v
        self.X_anchor = pin.SE3(up.x)
        self.stretch[:] = _minus(self.X_anchor, self.X_body)
        ref = self.up.fwd.value
        self.offset[:] = _minus(self.X_anchor, ref.x) if ref is not None else 0.0
        self.spring_force[:] = up.f
        self.up.emit_state(up)
        self.down.emit_state(down)
        self.down.fwd.value = Reference(self.X_body, self.V.copy())

    def update(self, t_s: float, dt_s: float) -> None:
        self._run(kernel.update, t_s, dt_s)

    def kernel_event(self, key: int, v1: float, v2: float, t_s: float) -> None:
        self._events.append(
            Event(
                EventKind.FORCE_SATURATED,
                self.name,
                t_s,
                f"spring force at its limit ({v1:.1f} N, {v2:.1f} N·m)",
                v1,
            )
        )

    def stored_energy(self) -> float:
        """Kinetic plus spring energy (J), for passivity checks."""
        e = self.stretch
        quad = 0.5 * self._K * e * e
        lim = self._Fmax / self._K
        lin = self._Fmax * (np.abs(e) - lim) + 0.5 * self._K * lim * lim
        U = np.where(np.abs(e) <= lim, quad, lin)
        return float(0.5 * np.sum(self._M * self.V * self.V) + np.sum(U))


def _plus(X: pin.SE3, d: np.ndarray) -> pin.SE3:
    """``X`` displaced by the world-axes twist ``d`` (translation, rotation vector)."""
    p, R, d = np.empty(3), np.empty((3, 3)), np.asarray(d, dtype=float)
    plus(X.translation, np.ascontiguousarray(X.rotation), d, p, R, np.empty(PLUS_SCRATCH))
    return pin.SE3(R, p)


def _minus(X: pin.SE3, Y: pin.SE3) -> np.ndarray:
    """The world-axes displacement that carries ``Y`` onto ``X``."""
    out = np.empty(6)
    Ra, Rb = np.ascontiguousarray(X.rotation), np.ascontiguousarray(Y.rotation)
    minus(X.translation, Ra, Y.translation, Rb, out, np.empty(MINUS_SCRATCH))
    return out
