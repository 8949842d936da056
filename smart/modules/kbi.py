"""KBI: a virtual mass–spring–damper that filters a command and terminates a chain."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from smart.errors import ConstantsError
from smart.events import EventKind
from smart.fastmath import clip
from smart.module import Module
from smart.port import PortSpec, PortState, Reference, Role, Space
from smart.waves import SQRT2, task_impedance


@dataclass(frozen=True)
class KbiConstants:
    """Filter constants (SI).  Defaults from the working dual-lift prototype (NOTES.md).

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
    Integration is the implicit midpoint rule, exact for the linear regime.
    """

    KIND = "KBI"

    def __init__(self, name: str, constants: KbiConstants | None = None) -> None:
        super().__init__(name)
        c = constants or KbiConstants()
        B = task_impedance(c.B_t, c.B_r)
        self.up = self._declare(PortSpec("up", 6, Role.UP, Space.TASK, "spring anchor"), B)
        self.down = self._declare(PortSpec("down", 6, Role.DOWN, Space.TASK, "virtual body"), B)
        self.X_body = pin.SE3.Identity()
        self.V = np.zeros(6)
        self.stretch = np.zeros(6)  # anchor ⊖ body, world axes
        self.offset = np.zeros(6)  # anchor ⊖ reference
        self.X_anchor = pin.SE3.Identity()
        self.spring_force = np.zeros(6)
        self.set_constants(c)

    def set_constants(self, constants: KbiConstants) -> None:
        c = constants
        self.constants = c
        B = task_impedance(c.B_t, c.B_r)
        self.up.set_impedance(B)
        self.down.set_impedance(B)
        self._M = np.array([c.mass_kg] * 3 + [c.inertia_kgm2] * 3)
        self._K = np.array([c.K_t] * 3 + [c.K_r] * 3)
        self._C = np.array([c.damping_t] * 3 + [c.damping_r] * 3)
        self._Fmax = np.array([c.force_max_N] * 3 + [c.torque_max_Nm] * 3)

    @property
    def saturated(self) -> bool:
        return "saturated" in self._active_flags

    # -- start where the robots are ------------------------------------------------
    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        down = known["down"]
        F = -down.f  # steady state: the spring carries what the robots need
        e = clip(F, -0.999 * self._Fmax, 0.999 * self._Fmax) / self._K
        return {"down": down, "up": PortState(_plus(down.x, e), down.v, F)}

    def init(self, states: Mapping[str, PortState]) -> None:
        down, up = states["down"], states["up"]
        self.X_body = pin.SE3(down.x)
        self.V = np.array(down.v, dtype=float)
        self.X_anchor = pin.SE3(up.x)
        self.stretch = _minus(self.X_anchor, self.X_body)
        ref = self.up.fwd.value
        self.offset = _minus(self.X_anchor, ref.x) if ref is not None else np.zeros(6)
        self.spring_force = np.array(up.f, dtype=float)
        self.up.emit_state(up)
        self.down.emit_state(down)
        self.down.fwd.value = Reference(pin.SE3(self.X_body), self.V.copy())

    # -- one tick ------------------------------------------------------------------
    def update(self, t_s: float, dt_s: float) -> None:
        up, down = self.up, self.down
        h = 0.5 * dt_s
        K, C = self._K, self._C
        g = SQRT2 * down.W * down.a  # f_down = g − B V_mid
        Bd = down.B
        ref = up.fwd.value
        if ref is not None:
            self.offset *= max(0.0, 1.0 - self.constants.offset_decay_per_s * dt_s)
            self.X_anchor = _plus(ref.x, self.offset)
            self.stretch = _minus(self.X_anchor, self.X_body)
            u0, ku = ref.v - self.constants.offset_decay_per_s * self.offset, 0.0
        else:
            u0, ku = SQRT2 * up.W_inv * up.a, 1.0 / up.B  # u = u0 − ku F
        e = self.stretch
        kc = K * h + C
        F, Vm, u = self._solve(K * e, kc, u0, ku, g, Bd, h)
        spring = K * (e + h * (u - Vm))
        Fmax = self._Fmax
        spring_sat = np.abs(spring) > Fmax
        sat = spring_sat | (np.abs(F) > Fmax)
        if sat.any():
            # Past its limit the spring pushes with that limit; where the total would pass it too,
            # the force is held at the limit (the damper reduced, never reversed): both passive.
            limit = np.sign(spring) * Fmax
            capped = np.abs(F) > Fmax
            for _ in range(7):  # each pass caps at least one more of the 6 axes, or ends
                P = np.where(capped, np.sign(F) * Fmax, np.where(spring_sat, limit, K * e))
                c = np.where(capped, 0.0, np.where(spring_sat, C, kc))
                F, Vm, u = self._solve(P, c, u0, ku, g, Bd, h)
                over = ~capped & (np.abs(F) > Fmax)
                if not over.any():
                    break
                capped |= over
            spring = np.where(spring_sat, limit, K * (e + h * (u - Vm)))
        self._flag(
            "saturated",
            bool(sat.any()),
            EventKind.FORCE_SATURATED,
            t_s,
            f"spring force at its limit ({np.abs(spring[:3]).max():.1f} N, "
            f"{np.abs(spring[3:]).max():.1f} N·m)",
            float(np.abs(spring[:3]).max()),
        )
        V_new = 2.0 * Vm - self.V
        self.stretch = self.stretch + dt_s * (u - Vm)
        if ref is None:
            self.X_anchor = _plus(self.X_anchor, dt_s * u)
        self.X_body = _plus(self.X_body, dt_s * Vm)
        self.V = V_new
        self.spring_force = spring
        up.b[:] = up.a - SQRT2 * up.W_inv * F
        down.b[:] = SQRT2 * down.W * Vm - down.a
        down.fwd.value = Reference(self.X_body, Vm)

    def _solve(self, P, c, u0, ku, g, Bd, h):
        """Midpoint step of ``F = P + c (u − Vm)``, ``u = u0 − ku F``, ``M (Vm − V) = h (F + g − Bd Vm)``.

        ``(P, c)`` is ``(K e, K h + C)`` for a linear spring or ``(±F_max, C)`` for a saturated one.
        Returns the force on the body, its mid-step velocity and the anchor's velocity.
        """
        den = 1.0 + c * ku
        F0 = (P + c * u0) / den
        kv = c / den
        hM = h / self._M
        Vm = (self.V + hM * (F0 + g)) / (1.0 + hM * (Bd + kv))
        F = F0 - kv * Vm
        return F, Vm, u0 - ku * F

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
    return pin.SE3(pin.exp3(d[3:]) @ X.rotation, X.translation + d[:3])


def _minus(X: pin.SE3, Y: pin.SE3) -> np.ndarray:
    """The world-axes displacement that carries ``Y`` onto ``X``."""
    return np.concatenate([X.translation - Y.translation, pin.log3(X.rotation @ Y.rotation.T)])
