"""The network: modules, links, a fixed sequential schedule, and energy accounting.

Topology changes go through `Network.edit()`, a transaction applied between
two ticks: everything is checked first, then applied at once.  Modules that
stay keep their state; new ones ``init`` from the measured steady state.
"""

from __future__ import annotations

from collections.abc import Iterable
from types import TracebackType

import numpy as np

from smart.errors import PortConnectionError, TopologyError, UnknownNameError
from smart.events import Event, EventKind
from smart.kernels.layout import FAULT, FAULT_NAN, FAULT_RAISE
from smart.links import DelayLine, FaultyLine, LinkImpairment, LinkSpec
from smart.module import Module
from smart.port import Port, PortState, Role, Slot, slot_size


class NetworkEdit:
    """A pending topology change.  Use as a context manager or call `commit`."""

    def __init__(self, net: Network) -> None:
        self._net = net
        self.added: list[Module] = []
        self.removed: set[str] = set()
        self.links: list[LinkSpec] = []
        self.disconnected: set[str] = set()

    def add(self, *modules: Module) -> NetworkEdit:
        self.added.extend(modules)
        return self

    def remove(self, *names: str) -> NetworkEdit:
        self.removed.update(names)
        return self

    def connect(self, down: str, up: str, *, delay_fwd: int = 0, delay_back: int = 0) -> NetworkEdit:
        """Join ``down`` (a DOWN port, the command side) to ``up`` (an UP port)."""
        self.links.append(LinkSpec(down, up, delay_fwd, delay_back))
        return self

    def disconnect(self, port_path: str) -> NetworkEdit:
        """Remove the link at ``port_path`` (either end)."""
        self.disconnected.add(port_path)
        return self

    def commit(self) -> None:
        self._net._apply(self)

    def __enter__(self) -> NetworkEdit:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.commit()


class Network:
    """A SMART network stepped at a fixed tick ``dt_s`` (default 1 kHz).

    Order: modules update heads first (sources) to tails (robots), following
    DOWN→UP links; ties keep insertion order.  So references and forward waves
    arrive in the same tick, and reflected waves one tick later, unless a link
    adds delay.
    """

    def __init__(self, dt_s: float = 1e-3) -> None:
        if not dt_s > 0:
            raise ValueError(f"dt_s must be positive, got {dt_s}")
        self.dt_s = dt_s
        self.tick = 0
        self.layout_revision = 0  # counts the edits applied: ports' arrays move at each
        self._modules: dict[str, Module] = {}
        self._links: dict[tuple[str, str], LinkSpec] = {}
        self._partner: dict[Port, Port] = {}
        self._order: list[Module] = []
        self._plan: list[tuple[Module, int]] = []
        self._transfers: list = []
        self._delay_lines: dict[tuple[str, str, str], DelayLine] = {}
        self._sink: list[Event] = []
        self._energy: dict[Port, float] = {}
        self._ports: list[Port] = []
        self._buf = np.zeros(0)
        self._refs = np.zeros(0)  # every reference slot (`Slot`), laid out with the waves
        self._nb = 0
        self._a_idx = np.zeros(0, dtype=np.intp)
        self._offsets = np.zeros(0, dtype=np.intp)
        self._E = np.zeros(0)
        self._link_base: dict[tuple[str, str], float] = {}  # ports' energies when each link was made
        self._link_table = ([], np.zeros(0), np.zeros((0, 2), dtype=np.intp))  # names, bases, end ports
        self._impaired: dict[tuple[str, str], LinkImpairment] = {}
        self._fades: dict[str, _Fade] = {}  # a failed module's name → what runs in its place
        # Compiled modules: a row each (where its data is), their constants and states, and the
        # plan cut into calls: runs of compiled modules between the Python ones.
        self._rows = np.zeros((0, 0), dtype=np.int64)
        self._P = np.zeros(0)
        self._S = np.zeros(0)
        self._ev = np.zeros(0)
        self._segments: list = []
        self._injected: dict[str, tuple[int, str]] = {}  # module → (fault mode, why it fails)
        self._prepare: list = []
        self._deliver: list = []
        self._completing: list[Module] = []  # modules whose waves come in at the tick's end
        self._G = np.zeros((0, 6), dtype=np.int64)  # what the tick gathers from outside (`gather_row`)
        self._gathered: list[np.ndarray] = []  # the arrays it reads, kept alive
        self._run_plan = None  # the compiled plan and the tick's bookkeeping, loaded at the first edit
        self._settle_kernel = None
        self._run_all = None
        self._gather = None  # `smart.kernels.gather.gather`, loaded with them
        self._whole_call = None  # `_run_all`, bound anew to each layout's argument types (`Bound`)
        self._whole: np.ndarray | None = None  # the plan, when every module is compiled
        self._X = np.zeros(0)  # scratch lent to every kernel (`scratch_floats`), laid out with the rest

    # -- inspection ------------------------------------------------------------
    @property
    def t_s(self) -> float:
        return self.tick * self.dt_s

    @property
    def modules(self) -> dict[str, Module]:
        return dict(self._modules)

    @property
    def links(self) -> list[LinkSpec]:
        return list(self._links.values())

    @property
    def order(self) -> list[str]:
        return [m.name for m in self._order]

    def module(self, name: str) -> Module:
        try:
            return self._modules[name]
        except KeyError:
            raise UnknownNameError("module", name, self._modules) from None

    def port(self, path: str) -> Port:
        return _resolve(path, self._modules)

    @property
    def failed(self) -> dict[str, str]:
        """Modules that raised or wrote a non-finite wave, and why: they no longer run."""
        return {name: fade.why for name, fade in self._fades.items()}

    # -- faults ----------------------------------------------------------------
    def impair(self, down: str, up: str) -> LinkImpairment:
        """Route the link ``down -> up`` through a `FaultyLine` each way (one tick of delay
        when healthy) and return what controls it: set its ``mode`` to drop or delay waves."""
        key = (down, up)
        if key not in self._links:
            raise UnknownNameError(
                "link (down -> up)", f"{down} -> {up}", [f"{d} -> {u}" for d, u in self._links]
            )
        if key not in self._impaired:
            self._impaired[key] = LinkImpairment()
            self.edit().commit()  # re-lays the buffers: the link's ends get their own waves
        return self._impaired[key]

    def _fail(self, m: Module, why: str) -> None:
        """Stop running ``m``: its outgoing waves fade from their last values to zero (a matched
        termination) over FADE_TICKS, so what it fed is not stopped dead in one tick."""
        nb = self._nb
        prev = self._buf[len(self._buf) - nb :]
        last = []
        for p in m.ports.values():
            off = int(self._offsets[self._ports.index(p)])
            last.append((p, prev[off : off + p.dim].copy()))
        fade = _Fade(m, last, why)
        fade.update(self.t_s, self.dt_s)
        self._fades[m.name] = fade
        self._plan = [(fade if x is m else x, k) for x, k in self._plan]
        self._hooks()
        self._set_segments(self._cut(self._plan))
        self._sink.append(
            Event(
                EventKind.FAULT,
                m.name,
                self.t_s,
                f"{m.KIND} '{m.name}' {why}; it no longer runs, its waves fade to zero",
            )
        )

    # -- topology --------------------------------------------------------------
    def edit(self) -> NetworkEdit:
        return NetworkEdit(self)

    def rewired_below(self, name: str) -> None:
        """What module ``name`` feeds through its DOWN ports hands over to a new command side
        (`Module.rewired`), as if those ports' partners had changed: a wire's far end did."""
        m = self._modules[name]
        start = {self._partner[p].module for p in m.ports.values() if p.spec.role is Role.DOWN}
        for fed in _downstream_of(start, self._partner, set()):
            fed.rewired()

    def build(self, modules: Iterable[Module], links: Iterable[tuple[str, str] | LinkSpec]) -> Network:
        """Shorthand for one edit adding ``modules`` and ``links``."""
        e = self.edit().add(*modules)
        for link in links:
            spec = link if isinstance(link, LinkSpec) else LinkSpec(*link)
            e.links.append(spec)
        e.commit()
        return self

    def _apply(self, edit: NetworkEdit) -> None:
        modules = _next_modules(self._modules, edit)
        links = _next_links(self._links, modules, edit)
        partner = _check_links(links, modules)
        order = _schedule(modules, links)
        new = [m for m in order if m.name not in self._modules or self._modules[m.name] is not m]
        rewired = _downstream_of(
            {p.module for p, q in partner.items() if p.module not in new and self._partner.get(p) is not q},
            partner,
            set(new),
        )
        # Everything checked: apply.
        old_values = {p: (p.a.copy(), p.b.copy()) for p in self._partner}
        old_partner = self._partner
        self._energy = dict(zip(self._ports, self._E.tolist(), strict=True))
        self._modules, self._links, self._partner, self._order = modules, links, partner, order
        # Waves that passed a failed module say nothing of the motion: start from the measurement.
        trust_waves = not any(n in self._fades for n in edit.removed)
        self._fades = {n: f for n, f in self._fades.items() if n in modules}
        self._impaired = {k: v for k, v in self._impaired.items() if k in links}
        self._plan = [(self._fades.get(m.name, m), m.rate_divisor) for m in order]
        self._injected = {n: f for n, f in self._injected.items() if n in modules}
        for m in modules.values():
            m._events = self._sink
        self._rebind(old_values)
        self._lay_out_compiled()
        self._rebase_links(old_partner)
        self._init_new(new, old_values if trust_waves else {})
        for m in rewired:
            m.rewired()
        self.layout_revision += 1

    def _rebind(self, old_values: dict[Port, tuple[np.ndarray, np.ndarray]]) -> None:
        """Lay out every port's waves in one buffer: ``[b | own a | previous b]``."""
        ports = [p for m in self._order for p in m.ports.values()]
        position = {m.name: i for i, m in enumerate(self._order)}
        nb = sum(p.dim for p in ports)
        b_off: dict[Port, int] = {}
        off = 0
        for p in ports:
            b_off[p] = off
            off += p.dim
        own = [p for p in ports if self._needs_own_a(p)]
        own_set = set(own)
        na = sum(p.dim for p in own)
        buf = np.zeros(nb + na + nb)
        a_idx = np.zeros(nb, dtype=np.intp)
        own_off = nb
        for p in own:
            p.a = buf[own_off : own_off + p.dim]
            a_idx[b_off[p] : b_off[p] + p.dim] = np.arange(own_off, own_off + p.dim)
            own_off += p.dim
        for p in ports:
            p.b = buf[b_off[p] : b_off[p] + p.dim]
        for p in ports:
            if p in own_set:
                continue
            q = self._partner[p]
            p.a = q.b
            # A writer later in the schedule was read before it ran: the a used is last tick's.
            later = position[q.module.name] > position[p.module.name]
            start = b_off[q] + (nb + na if later else 0)
            a_idx[b_off[p] : b_off[p] + p.dim] = np.arange(start, start + p.dim)
        self._bind_slots(ports)
        for p, (a_val, b_val) in old_values.items():
            if p in b_off:
                p.b[:] = b_val
                if p in own_set:
                    p.a[:] = a_val
        buf[nb + na :] = buf[:nb]
        self._transfers = self._make_transfers(ports)
        self._E = np.array([self._energy.get(p, 0.0) for p in ports])
        self._energy = {}
        self._ports, self._buf, self._nb, self._a_idx = ports, buf, nb, a_idx
        self._offsets = np.array([b_off[p] for p in ports], dtype=np.intp)

    def _bind_slots(self, ports: list[Port]) -> None:
        """Lay out the references in one buffer: a slot per DOWN port, and per UP port whose
        link delays them (the others read their partner's); each keeps what it held."""
        owners = [p for p in ports if p.spec.role is Role.DOWN or self._fwd_delay(p)]
        sizes = [slot_size(p.spec.space, p.dim) for p in owners]
        refs = np.zeros(sum(sizes))
        off = 0
        for p, n in zip(owners, sizes, strict=True):
            slot = Slot(p.spec.space, p.dim, refs, off)
            slot.copy_from(p.fwd)
            p.fwd = slot
            off += n
        for p in ports:
            if p.spec.role is Role.UP and not self._fwd_delay(p):
                p.fwd = self._partner[p].fwd
        self._refs = refs

    def _lay_out_compiled(self) -> None:
        """One row per module (used by the compiled ones), their floats in two arrays (the
        modules keep views of them), and the plan cut into calls."""
        from smart.kernels.layout import ROW, events_buffer, fill_row, scratch_floats

        compiled = [m for m in self._order if m.compiled]
        from smart.kernels import number, registered
        from smart.kernels.dispatch import plan_for

        kernels = registered()  # a kind defined since the last edit gets its branch
        dispatch = plan_for(kernels)
        if self._run_plan is not dispatch.run_plan:
            from smart.kernels.gather import gather
            from smart.kernels.plan import settle

            self._run_plan, self._settle_kernel, self._run_all = dispatch.run_plan, settle, dispatch.run_all
            self._gather = gather
        from smart.kernels.jit import Bound

        self._whole_call = Bound(self._run_all)
        self._P = np.concatenate([m.P for m in compiled]) if compiled else np.zeros(0)
        self._S = np.concatenate([m.S for m in compiled]) if compiled else np.zeros(0)
        rows = np.zeros((len(self._order), ROW), dtype=np.int64)
        b_off = dict(zip(self._ports, self._offsets.tolist(), strict=True))
        p = s = 0
        for i, m in enumerate(self._order):
            fault = self._injected.get(m.name, (0, ""))[0]
            if not m.compiled:
                fill_row(rows[i], 0, i, m.rate_divisor, fault, 0, 0, [])
                continue
            ports = [(b_off[q], self._a_idx[b_off[q]], q.fwd.off, q.dim) for q in m.ports.values()]
            fill_row(rows[i], number(m.KERNEL, kernels), i, m.rate_divisor, fault, p, s, ports)
            m.P, m.S = self._P[p : p + len(m.P)], self._S[s : s + len(m.S)]
            m.rebound()
            p, s = p + len(m.P), s + len(m.S)
        self._rows = rows
        self._ev = events_buffer()
        self._X = np.empty(scratch_floats(max((p.dim for p in self._ports), default=0)))
        self._hooks()
        self._set_segments(self._cut(self._plan))

    def _set_segments(self, segments: list) -> None:
        self._segments = segments
        whole = len(segments) == 1 and segments[0].__class__ is np.ndarray
        self._whole = segments[0] if whole else None
        if self._whole is not None:  # what `_step_whole` passes, as one argument
            from smart.kernels.plan import NetArrays

            self._net_arrays = NetArrays(
                self._whole, self._rows, self._buf, self._refs, self._P, self._S, self._X, self._ev,
                self._a_idx, self._offsets, self._E, self._G,
            )  # fmt: skip

    def _hooks(self) -> None:
        """What the compiled modules need from outside each tick (measurements), and give back
        (commands); a failed module gives nothing."""
        running = [m for m in self._order if m.compiled and m.name not in self._fades]
        for m in running:
            m.attach()
        self._prepare = list(dict.fromkeys(f for m in running for f in m.measurements()))
        self._gather_sources(running)
        self._deliver = [m.deliver for m in running if hasattr(m, "deliver")]
        self._completing = [m for m in self._order if hasattr(m, "complete") and m.name not in self._fades]

    def _gather_sources(self, running: list[Module]) -> None:
        """The gather rows of the running modules' sources (`Module.sources`), at their state's
        places in the network's."""
        from smart.kernels.layout import S_OFF, gather_rows

        index = {m.name: i for i, m in enumerate(self._order)}
        rows, self._gathered = [], []
        for m in running:
            sources = m.sources()
            self._gathered += [a for a, _ in sources]
            rows.append(gather_rows(sources, int(self._rows[index[m.name], S_OFF])))
        self._G = np.concatenate(rows) if rows else np.zeros((0, 6), dtype=np.int64)

    def _cut(self, plan: list) -> list:
        """The plan as calls: each run of compiled modules one array of rows, each Python module
        (or fade) on its own."""
        index = {m.name: i for i, m in enumerate(self._order)}
        out: list = []
        run: list[int] = []
        for x, k in plan:
            if isinstance(x, Module) and x.compiled:
                run.append(index[x.name])
                continue
            if run:
                out.append(np.array(run, dtype=np.int64))
                run = []
            out.append((x, k))
        if run:
            out.append(np.array(run, dtype=np.int64))
        return out

    def _rebase_links(self, old_partner: dict[Port, Port]) -> None:
        """A new link starts empty: its observer counts from its ports' energies now."""
        E = dict(zip(self._ports, self._E.tolist(), strict=True))
        base = {}
        for key in self._links:
            pd, pu = self.port(key[0]), self.port(key[1])
            same = key in self._link_base and old_partner.get(pd) is pu
            base[key] = self._link_base[key] if same else E[pd] + E[pu]
        self._link_base = base
        index = {p: i for i, p in enumerate(self._ports)}
        self._link_table = (
            [f"{down}->{up}" for down, up in base],
            np.array(list(base.values())),
            np.array([[index[self.port(d)], index[self.port(u)]] for d, u in base], dtype=np.intp).reshape(
                -1, 2
            ),
        )

    def _fwd_delay(self, p: Port) -> int:
        spec = self._link_of(p)
        d = spec.delay_fwd if p.spec.role is Role.UP else spec.delay_back
        return max(d, 1) if (spec.down, spec.up) in self._impaired else d

    def _needs_own_a(self, p: Port) -> bool:
        return self._fwd_delay(p) > 0 or p.module.rate_divisor > 1

    def _link_of(self, p: Port) -> LinkSpec:
        q = self._partner[p]
        down, up = (p, q) if p.spec.role is Role.DOWN else (q, p)
        return self._links[(down.path, up.path)]

    def _make_transfers(self, ports: list[Port]) -> list:
        transfers: list = []
        kept: dict[tuple[str, str, str], DelayLine | FaultyLine] = {}
        for p in ports:
            d = self._fwd_delay(p)
            if d > 0:
                q = self._partner[p]
                key = (q.path, p.path, "")
                spec = self._link_of(p)
                impairment = self._impaired.get((spec.down, spec.up))
                line = self._delay_lines.get(key)
                if line is None or not line.serves(q, p, d if impairment is None else impairment):
                    line = (
                        DelayLine(q, p, d, with_reference=p.spec.role is Role.UP)
                        if impairment is None
                        else FaultyLine(q, p, impairment, self._sink, self.dt_s)
                    )
                kept[key] = line
                transfers.append(line)
        self._delay_lines = kept
        for p in ports:
            if p.module.rate_divisor > 1:
                transfers.append(_Average(p, self._partner[p], self._fwd_delay(p) > 0))
        return transfers

    def _init_new(self, new: list[Module], old_values: dict[Port, tuple[np.ndarray, np.ndarray]]) -> None:
        """Measure tails first, then start each new module from its ports' states.

        Where a module that stays meets a new one, the state is what its waves
        really carry (the motion under way, accelerations included); elsewhere
        it is the steady state at the measured velocities.
        """
        if not new:
            return
        new_set = set(new)
        states: dict[Port, PortState] = {}
        for m in reversed(self._order):
            known = {
                p.name: states[self._partner[p]].seen_from_partner()
                for p in m.ports.values()
                if p.spec.role is Role.DOWN and self._partner[p] in states
            }
            measured = m.measure(known)
            for name, st in measured.items():
                p = m.ports[name]
                if m not in new_set and p in old_values and self._partner[p].module in new_set:
                    st = p.state_from_waves(st.x, *old_values[p])
                states[p] = st
        for m in self._order:  # heads first, so references exist before their readers start
            if m in new_set:
                m.now_s = self.t_s
                m.init({n: states[p] for n, p in m.ports.items() if p in states})
        for line in self._delay_lines.values():
            if line.fresh:
                line.prime()
                line.fresh = False
        self._buf[len(self._buf) - self._nb :] = self._buf[: self._nb]

    # -- running ---------------------------------------------------------------
    def step(self) -> list[Event]:
        """Advance one tick; return the events raised during it."""
        tick = self.tick
        dt = self.dt_s
        t = tick * dt
        for tr in self._transfers:
            tr.run(tick)
        for prepare in self._prepare:
            prepare()
        if self._whole is not None:
            return self._step_whole(t, dt, tick)
        if self._G.shape[0]:
            self._gather(self._G, self._S)
        for seg in self._segments:
            if seg.__class__ is np.ndarray:
                self._run_plan(
                    seg, self._rows, self._buf, self._refs, self._P, self._S, self._X, self._ev, t, dt, tick
                )
                if self._ev[0]:
                    self._kernel_events(t)
                continue
            m, k = seg
            if k > 1 and tick % k:
                continue
            mode, why = self._injected.get(getattr(m, "name", ""), (0, ""))
            if mode == FAULT_RAISE:
                self._fail(m, f"raised {why}")
                continue
            try:
                m.update(t, dt * k)
            except Exception as err:
                self._fail(m, f"raised {type(err).__name__}: {err}")
                continue
            if mode == FAULT_NAN:
                for p in m.ports.values():
                    p.b[:] = np.nan
        for m in self._completing:
            try:
                m.complete(t, dt)
            except Exception as err:
                self._fail(m, f"raised {type(err).__name__}: {err}")
        self._settle(dt)
        return self._finish(tick)

    def _step_whole(self, t: float, dt: float, tick: int) -> list[Event]:
        """`step` for a network of compiled modules only: one call for the tick, its arrays one
        argument (`smart.kernels.plan.NetArrays`)."""
        status = self._whole_call.call(self._net_arrays, t, dt, tick, self._nb)
        if status:
            if self._ev[0]:
                self._kernel_events(t)
            self._settle(dt)
        return self._finish(tick)

    def _finish(self, tick: int) -> list[Event]:
        """After the modules and the bookkeeping: commands out, the clock on, the events."""
        for deliver in self._deliver:
            deliver()
        self.tick = tick + 1
        if self._sink:
            events = list(self._sink)
            self._sink.clear()
            return events
        return []

    def _kernel_events(self, t: float) -> None:
        from smart.kernels.layout import RAISED, pending_events

        for i, key, v1, v2 in pending_events(self._ev):
            m = self._order[i]
            if key == RAISED:
                self._fail(m, f"raised {self._injected[m.name][1]}")
            else:
                m.kernel_event(key, v1, v2, t)

    def _settle(self, dt: float) -> None:
        buf, nb, settle = self._buf, self._nb, self._settle_kernel
        if settle is None:  # nothing laid out yet: an empty network
            return
        if not settle(buf, self._a_idx, self._offsets, self._E, nb, dt):
            self._fail_nonfinite()
            settle(buf, self._a_idx, self._offsets, self._E, nb, dt)

    def inject(self, module: str, mode: int, why: str = "") -> None:
        """Make ``module`` fail from the next tick (testing fault handling): ``FAULT_RAISE`` (its
        update raises; ``why`` says what), ``FAULT_NAN`` (it writes NaN waves), 0 heals it."""
        m = self.module(module)
        if mode:
            self._injected[m.name] = (mode, why)
        else:
            self._injected.pop(m.name, None)
        if self._rows.size:
            self._rows[self._order.index(m), FAULT] = mode

    def _fail_nonfinite(self) -> None:
        """The first module in the schedule to write NaN or Inf is the fault; those after it
        only read it this tick, so their waves are zeroed and they go on running."""
        bad = [p for p in self._ports if not np.isfinite(p.b).all()]
        self._fail(bad[0].module, "wrote a non-finite wave")
        for p in bad:
            if not np.isfinite(p.b).all():
                p.b[:] = 0.0

    def run(self, n_ticks: int) -> list[Event]:
        events: list[Event] = []
        for _ in range(n_ticks):
            events.extend(self.step())
        return events

    # -- passivity observers -----------------------------------------------------
    def port_energy(self) -> dict[str, float]:
        """Energy that entered each module through each port since it was added (J)."""
        return {p.path: float(e) for p, e in zip(self._ports, self._E, strict=True)}

    def module_energy(self) -> dict[str, float]:
        """Net energy absorbed by each module (J); a passive module stays ≥ −E0."""
        out: dict[str, float] = {}
        for p, e in zip(self._ports, self._E, strict=True):
            out[p.module.name] = out.get(p.module.name, 0.0) + float(e)
        return out

    def link_energy_parts(self) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
        """What `link_energy` is found from (`held_energy`): the links' names, every port's
        energy (kept in place each tick until the next layout, `layout_revision`), each link's
        energy when it was made and its two ports' places."""
        names, base, ends = self._link_table
        return names, self._E, base, ends

    def link_energy(self) -> dict[str, float]:
        """Energy held by each link since it was made (waves in flight), ``down->up`` (J).

        Never below minus the waves it was primed with (a bounded initial store).
        """
        names, base, ends = self._link_table
        return dict(zip(names, held_energy(base, ends, self._E).tolist(), strict=True))


def held_energy(base: np.ndarray, ends: np.ndarray, E: np.ndarray) -> np.ndarray:
    """The energy each link holds (`Network.link_energy`): what its two ports' energies ``E``
    (one row of every port's, or a row a tick) gave since it was made with ``base``."""
    return base - (E[..., ends[:, 0]] + E[..., ends[:, 1]])


FADE_TICKS = 50  # a failed module's waves fade to zero over this many ticks


class _Fade:
    """Runs in a failed module's place: its last outgoing waves, scaled down linearly to zero.

    What it gives out is bounded by ``½·dt·|b|²·FADE_TICKS/3`` per port: a bounded store,
    as the priming of a new module is."""

    def __init__(self, module: Module, last: list[tuple[Port, np.ndarray]], why: str) -> None:
        self.module = module
        self.last = last
        self.why = why
        self.left = FADE_TICKS

    def update(self, t_s: float, dt_s: float) -> None:
        k = self.left / FADE_TICKS
        for p, b in self.last:
            p.b[:] = k * b
        self.left = max(self.left - 1, 0)


class _Average:
    """Feeds a slow module the mean of its incoming waves over its period (passive)."""

    def __init__(self, port: Port, partner: Port, delayed: bool) -> None:
        self.port = port
        self.partner = partner
        self.delayed = delayed
        self.k = port.module.rate_divisor
        self.acc = np.zeros(port.dim)
        self.n = 0

    def run(self, tick: int) -> None:
        self.acc += self.port.a if self.delayed else self.partner.b
        self.n += 1
        if tick % self.k == 0:
            self.port.a[:] = self.acc / self.n
            self.acc[:] = 0.0
            self.n = 0


def _downstream_of(start: set[Module], partner: dict[Port, Port], skip: set[Module]) -> list[Module]:
    """``start`` and every module fed by it through DOWN ports, minus ``skip``."""
    seen: list[Module] = []
    todo = list(start)
    while todo:
        m = todo.pop()
        if m in seen or m in skip:
            continue
        seen.append(m)
        todo.extend(partner[p].module for p in m.ports.values() if p.spec.role is Role.DOWN)
    return seen


def _resolve(path: str, modules: dict[str, Module]) -> Port:
    name, dot, port = path.partition(".")
    if not dot:
        raise UnknownNameError(
            "port path (use module.port)",
            path,
            [f"{m}.{p}" for m, mod in modules.items() for p in mod.ports],
        )
    if name not in modules:
        raise UnknownNameError("module", name, modules)
    return modules[name].port(port)


def _next_modules(current: dict[str, Module], edit: NetworkEdit) -> dict[str, Module]:
    for name in edit.removed:
        if name not in current:
            raise UnknownNameError("module to remove", name, current)
    modules = {n: m for n, m in current.items() if n not in edit.removed}
    for m in edit.added:
        if m.name in modules:
            raise TopologyError(f"a module named '{m.name}' is already in the network")
        modules[m.name] = m
    return modules


def _next_links(
    current: dict[tuple[str, str], LinkSpec], modules: dict[str, Module], edit: NetworkEdit
) -> dict[tuple[str, str], LinkSpec]:
    for path in edit.disconnected:
        if not any(path in key for key in current):
            raise UnknownNameError("linked port to disconnect", path, [p for k in current for p in k])
    links = {}
    for key, spec in current.items():
        gone = key[0] in edit.disconnected or key[1] in edit.disconnected
        if gone or key[0].split(".")[0] not in modules or key[1].split(".")[0] not in modules:
            continue
        links[key] = spec
    for spec in edit.links:
        links[(spec.down, spec.up)] = spec
    return links


def _check_links(links: dict[tuple[str, str], LinkSpec], modules: dict[str, Module]) -> dict[Port, Port]:
    partner: dict[Port, Port] = {}
    for spec in links.values():
        pd, pu = _resolve(spec.down, modules), _resolve(spec.up, modules)
        where = f"{spec.down} ({pd.module.KIND}) -> {spec.up} ({pu.module.KIND})"
        if pd.spec.role is not Role.DOWN or pu.spec.role is not Role.UP:
            raise PortConnectionError(
                f"cannot connect {where}: a link goes from a DOWN port to an UP port, "
                f"but {spec.down} is {pd.spec.role.value} and {spec.up} is {pu.spec.role.value}"
            )
        if pd.dim != pu.dim:
            raise PortConnectionError(f"cannot connect {where}: sizes differ ({pd.dim} vs {pu.dim})")
        if pd.spec.space is not pu.spec.space:
            raise PortConnectionError(
                f"cannot connect {where}: {spec.down} is {pd.spec.space.value} space, "
                f"{spec.up} is {pu.spec.space.value} space"
            )
        if not np.allclose(pd.B, pu.B, rtol=1e-9, atol=0.0):
            raise PortConnectionError(
                f"cannot connect {where}: impedances differ ({_fmt(pd.B)} vs {_fmt(pu.B)}); "
                "connected ports must share one impedance B"
            )
        for p, q in ((pd, pu), (pu, pd)):
            if p in partner:
                raise PortConnectionError(
                    f"cannot connect {where}: {p.path} is already linked to {partner[p].path}"
                )
            partner[p] = q
    loose = [p.path for m in modules.values() for p in m.ports.values() if p not in partner]
    if loose:
        raise TopologyError("unconnected ports: " + ", ".join(sorted(loose)))
    return partner


def _schedule(modules: dict[str, Module], links: dict[tuple[str, str], LinkSpec]) -> list[Module]:
    names = list(modules)
    downstream: dict[str, list[str]] = {n: [] for n in names}
    indegree = dict.fromkeys(names, 0)
    for down, up in links:
        a, b = down.split(".")[0], up.split(".")[0]
        downstream[a].append(b)
        indegree[b] += 1
    ready = [n for n in names if indegree[n] == 0]
    order: list[str] = []
    while ready:
        n = ready.pop(0)
        order.append(n)
        for m in downstream[n]:
            indegree[m] -= 1
            if indegree[m] == 0:
                ready.append(m)
        ready.sort(key=names.index)
    if len(order) != len(names):
        stuck = sorted(set(names) - set(order))
        raise TopologyError("links form a cycle through: " + ", ".join(stuck))
    return [modules[n] for n in order]


def _fmt(B: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:g}" for x in B) + "]"
