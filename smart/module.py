"""The module base class: the paper's three routines, ``init``, ``set_constants``, ``update``."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import fields, is_dataclass
from typing import Any, ClassVar

import numpy as np

from smart.errors import UnknownNameError
from smart.events import Event, EventKind
from smart.port import Port, PortSpec, PortState


class Module(ABC):
    """A SMART module: named ports exchanging waves, references passed forward.

    Lifecycle: construct (declares ports, applies constants), connect in a
    `Network`, ``init`` from the measured state when the network starts or the
    module is inserted, then ``update`` once per tick (or every
    ``rate_divisor`` ticks).  ``update`` reads ``port.a`` and ``port.fwd`` and
    writes ``port.b[:]`` in place and the forward reference of DOWN ports.
    """

    KIND: ClassVar[str] = "MODULE"
    PASSIVE: ClassVar[bool] = True  # False for sources (PATH, robots' motors)

    def __init__(self, name: str, *, rate_divisor: int = 1) -> None:
        if not name or not name.replace("_", "").replace("-", "").isalnum():
            raise ValueError(f"module name must be a non-empty identifier, got {name!r}")
        if rate_divisor < 1:
            raise ValueError(f"{name}: rate_divisor must be ≥ 1, got {rate_divisor}")
        self.name = name
        self.rate_divisor = rate_divisor
        self.ports: dict[str, Port] = {}
        self._events: list[Event] = []
        self._active_flags: set[str] = set()
        self.now_s = 0.0  # the network's time when the module was (re)initialised

    # -- declaration -------------------------------------------------------
    def _declare(self, spec: PortSpec, B: np.ndarray) -> Port:
        port = Port(self, spec, np.asarray(B, dtype=float))
        self.ports[spec.name] = port
        return port

    def port(self, name: str) -> Port:
        try:
            return self.ports[name]
        except KeyError:
            raise UnknownNameError(f"port of {self.KIND} '{self.name}'", name, self.ports) from None

    # -- the three routines ------------------------------------------------
    @abstractmethod
    def set_constants(self, constants: Any) -> None:
        """Apply the module's filter constants (impedances, gains, offsets)."""

    def measure(self, known: Mapping[str, PortState]) -> dict[str, PortState]:
        """Steady state of every port, given the states of the downstream ports.

        Called tails first (robots up to the head) when modules are inserted, so
        that a new module can start where the robots are and carry the forces
        the robots already need.  The default knows nothing beyond ``known``.
        """
        return dict(known)

    def init(self, states: Mapping[str, PortState]) -> None:
        """Start from the measured steady state: no jump on the first tick."""
        for name, state in states.items():
            self.ports[name].emit_state(state)

    @abstractmethod
    def update(self, t_s: float, dt_s: float) -> None:
        """One tick: read incoming waves and references, write outgoing ones."""

    def rewired(self) -> None:  # noqa: B027 - optional hook
        """Called when a module that stays gets a new neighbour; default: nothing."""

    # -- events --------------------------------------------------------------
    def _flag(self, key: str, active: bool, kind: EventKind, t_s: float, msg: str, value: float):
        """Raise an event on the rising edge of a condition named ``key``."""
        if active and key not in self._active_flags:
            self._active_flags.add(key)
            self._events.append(Event(kind, self.name, t_s, msg, value))
        elif not active and key in self._active_flags:
            self._active_flags.discard(key)

    def drain_events(self) -> list[Event]:
        events, self._events = self._events, []
        return events

    # -- description -----------------------------------------------------------
    def constants_dict(self) -> dict[str, Any]:
        c = getattr(self, "constants", None)
        if c is None or not is_dataclass(c):
            return {}
        return {f.name: getattr(c, f.name) for f in fields(c)}

    def __repr__(self) -> str:
        return f"{self.KIND}({self.name!r})"
