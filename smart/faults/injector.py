"""Injects `FaultSpec`s into a running cell and network, and times how soon each is detected."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace

import numpy as np

from smart.errors import FaultSpecError, UnknownNameError
from smart.events import Event, EventKind
from smart.faults.spec import JOINT_TARGETS, MODULE_TARGETS, FaultKind, FaultSpec
from smart.kernels.layout import FAULT_NAN, FAULT_RAISE
from smart.links import LinkImpairment, LinkMode
from smart.network import Network
from smart.sim.world import World


@dataclass(frozen=True)
class FaultReport:
    """What became of one injected fault: when it acted, when (and by what) it was detected."""

    fault: str
    injected_s: float
    ended_s: float | None
    detected_s: float | None
    detected_ticks: int | None  # ticks from the first it acted in to the one it was seen in, both counted
    event: str

    def as_dict(self) -> dict:
        return {
            "fault": self.fault,
            "injected_s": round(self.injected_s, 6),
            "ended_s": None if self.ended_s is None else round(self.ended_s, 6),
            "detected_s": None if self.detected_s is None else round(self.detected_s, 6),
            "detected_ticks": self.detected_ticks,
            "event": self.event,
        }


class FaultInjector:
    """Call `step` at the start of every tick and `observe` with the tick's events.

    ``tail_links`` maps each robot to its link into ROBOT-JOINTS (``down``, ``up``),
    the one a faulty network between the cell controller and the robot would cut.
    """

    def __init__(
        self,
        faults: tuple[FaultSpec, ...],
        world: World,
        network: Network,
        tail_links: Mapping[str, tuple[str, str]],
        log: Callable[[str], None],
    ) -> None:
        self.world, self.network, self.tail_links, self._log = world, network, tail_links, log
        for f in faults:
            _check(f, world)
        self._due = sorted(faults, key=lambda f: f.at_s)
        self._specs: list[FaultSpec] = []  # by report index
        self._undo: dict[int, Callable[[], None] | None] = {}  # acting now, by report index
        self._waiting: dict[int, str] = {}  # not yet detected: the module it is in, if any
        self.reports: list[FaultReport] = []

    def step(self) -> None:
        t = self.world.t_s
        for i, undo in list(self._undo.items()):
            spec = self._specs[i]
            if spec.for_s is not None and t >= self.reports[i].injected_s + spec.for_s - 1e-9:
                if undo is not None:
                    undo()
                del self._undo[i]
                self.reports[i] = replace(self.reports[i], ended_s=t)
                self._log(f"[{t:8.3f} s] fault over: {spec}")
        while self._due and self._due[0].at_s <= t + 1e-9:
            spec = self._due.pop(0)
            module = self._module_of(spec)
            undo, note = self._start(spec, module)
            self._log(f"[{t:8.3f} s] fault injected: {spec}{note}")
            i = len(self.reports)
            self._specs.append(spec)
            self._undo[i] = undo
            self._waiting[i] = module
            self.reports.append(FaultReport(str(spec), t, None, None, None, ""))

    def observe(self, events: list[Event]) -> None:
        dt = self.world.dt_s
        for ev in events:
            for i, module in list(self._waiting.items()):
                spec = self._specs[i]
                if _detects(ev, spec, module):
                    ticks = round((ev.t_s - self.reports[i].injected_s) / dt) + 1
                    self.reports[i] = replace(
                        self.reports[i], detected_s=ev.t_s, detected_ticks=ticks, event=ev.message
                    )
                    del self._waiting[i]
                    plural = "" if ticks == 1 else "s"
                    self._log(
                        f"[{ev.t_s:8.3f} s] fault {spec} detected in {ticks} tick{plural}: {ev.message}"
                    )

    # -- the faults ------------------------------------------------------------------
    def _start(self, spec: FaultSpec, name: str) -> tuple[Callable[[], None] | None, str]:
        """Make the fault act (``name``: the module it is in, for a module's fault); return how
        to end it, and a note for the log."""
        k, w = spec.kind, self.world
        if k in (FaultKind.SLIP, FaultKind.FT_NAN, FaultKind.FT_SPIKE):
            g = w.grasps.get(spec.robot)
            if g is None:
                return None, f" ({spec.robot} holds nothing: no effect)"
            if k is FaultKind.SLIP:
                g.weaken(spec.amount)
                return None, f" (grip strength {spec.amount:g} N)"
            bad = np.full(6, np.nan) if k is FaultKind.FT_NAN else np.array([spec.amount, 0, 0, 0, 0, 0.0])
            g.sensor_fault = (lambda raw: bad) if k is FaultKind.FT_NAN else (lambda raw: raw + bad)

            def clear() -> None:
                g.sensor_fault = None

            return clear, ""
        if k in JOINT_TARGETS:
            r = w.robot(spec.robot)
            j = _joint(spec, w)
            if k is FaultKind.STALL:
                r.effort_scale[j] = spec.amount
                return lambda: r.effort_scale.__setitem__(j, 1.0), f" (drive keeps {spec.amount:.0%})"
            r.frozen[j] = float(r.measure().q[j])
            return lambda: r.frozen.pop(j, None), ""
        if k in (FaultKind.LINK_DROP, FaultKind.LINK_DELAY):
            imp = self.network.impair(*self.tail_links[spec.robot])
            return self._impair(spec, imp)
        if name not in self.network.modules:
            kinds = sorted({m.KIND for m in self.network.modules.values()})
            raise FaultSpecError(
                f"fault '{spec}': no module '{name}' in the network at {self.world.t_s:.3f} s; valid "
                f"choices: a robot, a kind ({', '.join(kinds)}) or a module ({', '.join(self.network.order)})"
            )
        if k is FaultKind.RAISE:
            self.network.inject(name, FAULT_RAISE, f"RuntimeError: injected fault {spec}")
        else:
            self.network.inject(name, FAULT_NAN)
        return None, f" (module {name})"

    def _impair(self, spec: FaultSpec, imp: LinkImpairment) -> tuple[Callable[[], None], str]:
        if spec.kind is FaultKind.LINK_DROP:
            imp.mode = LinkMode.DROP
            note = ""
        else:
            imp.mode, imp.delay_ticks = LinkMode.DELAY, max(1, round(spec.amount / self.world.dt_s))
            note = f" (delay {imp.delay_ticks} ticks)"

        def heal() -> None:
            imp.mode, imp.delay_ticks = LinkMode.HEALTHY, 1

        return heal, note

    def _module_of(self, spec: FaultSpec) -> str:
        """A module's name, a robot (its ROBOT-KIN), or a kind (the first such module, e.g. KBI)."""
        if spec.kind not in MODULE_TARGETS:
            return spec.target
        if spec.target in self.world.robots:
            return f"{spec.target}_kin"
        of_kind = [n for n in self.network.order if spec.target == self.network.module(n).KIND]
        return of_kind[0] if of_kind else spec.target


def _detects(ev: Event, spec: FaultSpec, module: str) -> bool:
    if ev.kind is not (EventKind.SLIP if spec.kind is FaultKind.SLIP else EventKind.FAULT):
        return False
    if spec.kind in MODULE_TARGETS:
        return ev.source == module
    return ev.source == spec.robot or ev.source.startswith(spec.robot + "_")


def _joint(spec: FaultSpec, world: World) -> int:
    names = world.robot(spec.robot).model.joint_names
    joint = spec.target.partition(".")[2]
    if joint not in names:
        raise UnknownNameError(f"joint of {spec.robot} in fault '{spec}'", joint, names)
    return names.index(joint)


def _check(spec: FaultSpec, world: World) -> None:
    """Robots and joints must exist before the run starts; modules are known only when built."""
    if spec.kind in MODULE_TARGETS:
        return
    if spec.robot not in world.robots:
        raise FaultSpecError(
            f"fault '{spec}': unknown robot '{spec.robot}'; valid choices: {', '.join(sorted(world.robots))}"
        )
    if spec.kind in JOINT_TARGETS:
        _joint(spec, world)
