"""Arrays bundled into one kernel argument.

A call from Python into a kernel unboxes each array argument (about 65 ns each, more once
pybullet's step has emptied the caches); a call made every tick with a dozen arrays spent
more on that than on its arithmetic.  A bundle is a numba StructRef that holds the arrays
themselves, not copies: the kernel reads and writes the memory the Python side's arrays
view, and the call unboxes one argument.  A bundle holds what it was made with: when one of
its arrays is replaced (a robot's joint signals bound to a new network), make a new bundle.

Each kind of bundle is a `Bundle` subclass naming its ``FIELDS``, with a type class (a
`BundleType` subclass) and a maker kernel of its own, so that the kernels taking it cache on
disk (`declare`).  With ``NUMBA_DISABLE_JIT=1`` a bundle is a plain object with the same
attributes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

from numba.core import types

from smart.kernels.jit import compiled

if compiled():
    from numba.experimental import structref

    _Proxy: type = structref.StructRefProxy
else:

    class _Proxy:  # type: ignore[no-redef]
        pass


class BundleType(types.StructRef):
    """The numba type of a kind of bundle (one subclass per kind)."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(t)) for name, t in fields)


class Bundle(_Proxy):
    """Arrays passed to kernels as one argument; ``Kind(*arrays)`` in ``FIELDS``' order."""

    FIELDS: ClassVar[tuple[str, ...]] = ()
    _make: ClassVar[Callable[..., Any]]

    def __new__(cls, *arrays):
        if len(arrays) != len(cls.FIELDS):
            raise TypeError(f"{cls.__name__} bundles {', '.join(cls.FIELDS)}: got {len(arrays)} arrays")
        if compiled():
            return cls._make(*arrays)
        self = object.__new__(cls)
        for name, a in zip(cls.FIELDS, arrays, strict=True):
            setattr(self, name, a)
        return self


def declare(kind: type[Bundle], type_class: type[BundleType], make: Callable[..., Any]) -> None:
    """Tie ``kind`` to its numba type and its maker (a kernel returning ``kind(*arrays)``)."""
    kind._make = make
    if compiled():
        structref.register(type_class)
        structref.define_proxy(kind, type_class, list(kind.FIELDS))
