"""The network's per-tick mathematics, compiled: one kernel per module kind, and the plan that
runs them in schedule order over the network's flat arrays.

A module kind is two files: its module (``smart.modules.X``, a `smart.module.Module` whose
``KERNEL`` names the kernel) and its kernel (``smart.kernels.X``: the layouts of the module's
arrays, `smart.kernels.layout.layout`, and its compiled ``update``).  A module class registers
its kernel when it is defined; the plan's dispatch is generated for the kernels registered
(`smart.kernels.dispatch`), so nothing else names a kind.

Importing this package does not import numba (``smart check`` never pays for it): the
kernels live in its submodules, which the modules load.
"""

from __future__ import annotations

from types import ModuleType

_REGISTERED: dict[str, ModuleType] = {}


def register(kernel: ModuleType) -> None:
    """Make ``kernel`` (a module with a compiled ``update``) one the plan dispatches to."""
    if not callable(getattr(kernel, "update", None)):
        raise TypeError(f"kernel {kernel.__name__} has no update(row, waves, refs, ...) to compile")
    _REGISTERED.setdefault(kernel.__name__, kernel)


def registered() -> tuple[ModuleType, ...]:
    """The kernels registered so far, by their module's name (the order the plan numbers them)."""
    return tuple(_REGISTERED[name] for name in sorted(_REGISTERED))


def number(kernel: ModuleType | None, kernels: tuple[ModuleType, ...]) -> int:
    """``kernel``'s number in a plan dispatching to ``kernels``: its place from 1 (0: none, the
    module's own Python ``update``)."""
    return 0 if kernel is None else kernels.index(kernel) + 1


__all__ = ["number", "register", "registered"]
