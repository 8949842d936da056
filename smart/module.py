"""The module base class: the paper's three routines, ``init``, ``set_constants``, ``update``."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import fields, is_dataclass
from types import ModuleType
from typing import Any, ClassVar

import numpy as np

from smart.errors import UnknownNameError
from smart.events import Event, EventKind
from smart.kernels import number, register, registered
from smart.port import Port, PortSpec, PortState, Role, slot_size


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
    KERNEL: ClassVar[ModuleType | None] = None  # its compiled update's module (`smart.kernels`)

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if cls.__dict__.get("KERNEL") is not None:
            register(cls.KERNEL)  # type: ignore[arg-type]
            cls._compiled_update = cls.update  # a subclass that overrides it runs in Python

    @property
    def compiled(self) -> bool:
        """Whether the network runs this module's kernel rather than its Python ``update``."""
        return (
            self.KERNEL is not None
            and "update" not in self.__dict__
            and type(self).update is getattr(type(self), "_compiled_update", None)
        )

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
        # A compiled module's constants and state as floats (the network lays them out with
        # every other module's; properties read them back).
        self.P = np.zeros(0)
        self.S = np.zeros(0)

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

    # A Python module may also define ``complete(t_s, dt_s)``: run once every module of the tick
    # has updated, before the tick's waves are kept; its outgoing waves may be written there
    # (a wire's end writes there what came over it).

    def rewired(self) -> None:  # noqa: B027 - optional hook
        """Called when a module that stays gets a new neighbour; default: nothing."""

    # -- a compiled update, run on this module alone ------------------------------
    def _run(self, fn, t_s: float = 0.0, dt_s: float = 0.0) -> None:
        """Run the kernel ``fn`` over this module's own ports, references and state (at a
        switch, or in a test): what a network does for every compiled module each tick."""
        from smart.kernels.layout import (
            ROW,
            events_buffer,
            fill_row,
            gather_rows,
            pending_events,
            scratch_floats,
        )

        ports = list(self.ports.values())
        waves = np.concatenate([np.concatenate([p.b, p.a]) for p in ports])
        refs = np.concatenate([p.fwd.buf[p.fwd.off : p.fwd.off + _slot_len(p)] for p in ports])
        places, w, r = [], 0, 0
        for p in ports:
            places.append((w, w + p.dim, r, p.dim))
            w += 2 * p.dim
            r += _slot_len(p)
        row = np.zeros(ROW, dtype=np.int64)
        fill_row(row, number(self.KERNEL, registered()), 0, 1, 0, 0, 0, places)
        events = events_buffer()
        scratch = np.empty(scratch_floats(max(p.dim for p in ports)))
        if sources := self.sources():
            from smart.kernels.gather import gather

            gather(gather_rows(sources), self.S)
        fn(row, waves, refs, self.P, self.S, scratch, events, t_s, dt_s)
        w = r = 0
        for p in ports:
            p.b[:] = waves[w : w + p.dim]
            n = _slot_len(p)
            if p.spec.role is Role.DOWN:
                p.fwd.buf[p.fwd.off : p.fwd.off + n] = refs[r : r + n]
            w += 2 * p.dim
            r += n
        for _, key, v1, v2 in pending_events(events):
            self.kernel_event(key, v1, v2, t_s)

    def rebound(self) -> None:  # noqa: B027 - optional hook
        """``P`` and ``S`` were laid out anew (views of a network's arrays); default: nothing."""

    def attach(self) -> None:  # noqa: B027 - optional hook
        """It runs in a network from now on (laid out, not failed): connect to what it drives
        outside the network; default: nothing."""

    def measurements(self) -> list[Callable[[], None]]:
        """What must run in Python before each tick's compiled update (measuring outside the
        network; the network runs a call two modules share once); default: the module's
        ``prepare``, if it has one."""
        prepare = getattr(self, "prepare", None)
        return [] if prepare is None else [prepare]

    def sources(self) -> list[tuple[np.ndarray, int]]:
        """What the compiled update reads from outside the network, copied into its state by
        each tick before the modules run (`smart.kernels.gather`): ``(array, index in S)``
        pairs, asked again whenever the module is attached; default: nothing."""
        return []

    def kernel_event(self, key: int, v1: float, v2: float, t_s: float) -> None:
        """An event the compiled update raised: ``key`` and two values it gave."""
        raise NotImplementedError(f"{self.KIND} raised kernel event {key} but does not describe it")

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


def _slot_len(p: Port) -> int:
    return slot_size(p.spec.space, p.dim)
