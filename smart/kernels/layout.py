"""How a compiled module finds its data: one row of integers per module, and the events buffer.

No numba here: the Python side (`smart.module`, `smart.network`) lays rows out, the kernels
read them.
"""

from __future__ import annotations

from collections import namedtuple
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

KIND, INDEX, FAULT, P_OFF, S_OFF, DIV = range(6)  # a row's head
PORTS = 6  # then per port, in declaration order: its b, its a, its reference slot, its size
PORT_B, PORT_A, PORT_SLOT, PORT_DIM = range(4)
PORT_WIDTH = 4
MAX_PORTS = 3
ROW = PORTS + PORT_WIDTH * MAX_PORTS

NO_FAULT, FAULT_RAISE, FAULT_NAN = 0, 1, 2  # injected: the update raises, or writes NaN waves

POSE_SIZE = 12  # a pose as floats: its position (3), then its rotation row by row (9)


def scratch_floats(max_dim: int) -> int:
    """Room for any kernel's intermediate values when no port is wider than ``max_dim`` (the
    network lends one such array to every kernel it runs: they run one after the other)."""
    return 128 + max_dim * (max_dim + 17)


EVENT_WIDTH = 4  # module index, key, two values
EVENT_CAPACITY = 64
RAISED = -1  # the key of the event a module raises when its update fails


def pose_floats(X: pin.SE3) -> np.ndarray:
    """``X`` as the kernels keep a pose (`POSE_SIZE` floats)."""
    return np.concatenate([X.translation, X.rotation.reshape(9)])


def read_pose(buf: np.ndarray, at: int) -> pin.SE3:
    """The pose kept in ``buf`` from ``at`` on (a copy)."""
    return pin.SE3(buf[at + 3 : at + 12].reshape(3, 3), buf[at : at + 3])


def write_pose(buf: np.ndarray, at: int, X: pin.SE3) -> None:
    """Keep ``X`` in ``buf`` from ``at`` on."""
    buf[at : at + 3] = X.translation
    buf[at + 3 : at + 12] = X.rotation.reshape(9)


G_ADDRESS, G_TO, G_ROWS, G_COLS, G_ROW_STEP, G_COL_STEP = range(6)  # a gather row (`smart.kernels.gather`)
G_WIDTH = 6


def gather_row(a: np.ndarray, to: int) -> np.ndarray:
    """The gather row that copies ``a`` (float64, one or two dimensions, any strides) into the
    state from index ``to`` on, row by row.  ``a`` must outlive the row: it is read by address."""
    if a.dtype != np.float64 or a.ndim not in (1, 2):
        raise TypeError(f"a gathered array is float64 with one or two dimensions, not {a.dtype} {a.shape}")
    rows, cols = (1, a.shape[0]) if a.ndim == 1 else a.shape
    steps = (0, a.strides[0] // 8) if a.ndim == 1 else (a.strides[0] // 8, a.strides[1] // 8)
    return np.array([a.ctypes.data, to, rows, cols, *steps], dtype=np.int64)


def gather_rows(sources, base: int = 0) -> np.ndarray:
    """``(array, index)`` pairs as gather rows, each index counted from ``base``."""
    rows = [gather_row(a, base + to) for a, to in sources]
    return np.array(rows, dtype=np.int64).reshape(-1, G_WIDTH)


def events_buffer() -> np.ndarray:
    """``[count, (module, key, value, value) × capacity]``."""
    return np.zeros(1 + EVENT_WIDTH * EVENT_CAPACITY)


def pending_events(ev: np.ndarray) -> list[tuple[int, int, float, float]]:
    """The events written since the buffer was last cleared; clears it."""
    n = min(int(ev[0]), EVENT_CAPACITY)
    out = []
    for k in range(n):
        m, key, v1, v2 = ev[1 + EVENT_WIDTH * k : 1 + EVENT_WIDTH * (k + 1)]
        out.append((int(m), int(key), float(v1), float(v2)))
    ev[0] = 0.0
    return out


def fill_row(
    row: np.ndarray, kind: int, index: int, divisor: int, fault: int, p_off: int, s_off: int, ports
) -> None:
    """Lay out one module's row: its head, then ``(b, a, slot, dim)`` for each of its ports."""
    row[KIND], row[INDEX], row[DIV], row[FAULT], row[P_OFF], row[S_OFF] = (
        kind,
        index,
        divisor,
        fault,
        p_off,
        s_off,
    )
    for j, port in enumerate(ports):
        k = PORTS + PORT_WIDTH * j
        row[k + PORT_B], row[k + PORT_A], row[k + PORT_SLOT], row[k + PORT_DIM] = port


class PerJoint(NamedTuple):
    """A size that grows with a robot's joint count ``n``: ``per_nn·n² + per_n·n + fixed``
    floats (``N * N``: an n×n matrix)."""

    per_n: int
    fixed: int = 0
    per_nn: int = 0

    def __add__(self, other: object) -> PerJoint:
        o = _per_joint(other)
        return PerJoint(self.per_n + o.per_n, self.fixed + o.fixed, self.per_nn + o.per_nn)

    __radd__ = __add__

    def __mul__(self, k: object) -> PerJoint:
        if isinstance(k, PerJoint):
            if self.per_nn or k.per_nn:
                return NotImplemented
            nn, n = self.per_n * k.per_n, self.per_n * k.fixed + self.fixed * k.per_n
            return PerJoint(n, self.fixed * k.fixed, nn)
        if not isinstance(k, int) or isinstance(k, bool):
            return NotImplemented
        return PerJoint(self.per_n * k, self.fixed * k, self.per_nn * k)

    __rmul__ = __mul__


N = PerJoint(1)  # one float per joint


def _per_joint(size: object) -> PerJoint:
    if isinstance(size, PerJoint):
        return size
    if isinstance(size, int) and not isinstance(size, bool):
        return PerJoint(0, size)
    raise TypeError(f"a field's size is a count of floats or a multiple of N, not {size!r}")


class Field(NamedTuple):
    """Where a named field of a layout is, for ``n`` joints: from ``at_nn·n² + at_n·n + at`` on,
    ``size_nn·n² + size_n·n + size`` floats (the ``_nn`` and ``_n`` parts are 0 in a layout that
    does not grow with the joints)."""

    at_nn: int
    at_n: int
    at: int
    size_nn: int
    size_n: int
    size: int


def layout(name: str, **sizes: int | PerJoint) -> Any:
    """A module's parameters, state or scratch, laid out from its fields' names and sizes (in
    floats, or multiples of `N`), in the order given: a named tuple of `Field`, plus ``total``,
    the layout's own size as a `Field` (`floats` of it).

    Kernels read it as a compiled-in constant (``PARAMS.mass.at``; `smart.kernels.views.part`
    views a field); the module reads it to fill its arrays.  Declared once, in its kernel's
    file, and nowhere counted by hand."""
    if "total" in sizes:
        raise ValueError(f"{name}: 'total' is the layout's own size, not a field's name")
    at = PerJoint(0)
    fields = []
    for size in sizes.values():
        s = _per_joint(size)
        if min(s) < 0:
            raise ValueError(f"{name}: a field's size is not negative, got {size!r}")
        fields.append(Field(at.per_nn, at.per_n, at.fixed, s.per_nn, s.per_n, s.fixed))
        at = at + s
    kind = namedtuple(name, [*sizes, "total"])  # type: ignore[misc]
    return kind(*fields, Field(0, 0, 0, at.per_nn, at.per_n, at.fixed))


def extent(layout_: Any) -> PerJoint:
    """A layout's size as a size of a field (a layout nested in another's field)."""
    t = layout_.total
    return PerJoint(t.size_n, t.size, t.size_nn)


def at(f: Field, n: int = 0) -> int:
    """Where ``f`` starts, for ``n`` joints (the same sum the kernels compute)."""
    return (f.at_nn * n + f.at_n) * n + f.at


def floats(f: Field, n: int = 0) -> int:
    """How many floats ``f`` holds, for ``n`` joints (a layout's ``total``: its size)."""
    return (f.size_nn * n + f.size_n) * n + f.size


def part(buf: np.ndarray, f: Field, n: int = 0) -> np.ndarray:
    """The view of field ``f`` in a module's own ``buf`` (its ``P`` or ``S``)."""
    start = at(f, n)
    return buf[start : start + floats(f, n)]


# A reference slot, as a DOWN port writes it and the UP port it feeds reads it.
TASK_REF = layout("TaskReference", valid=1, p=3, R=9, twist=6)  # a tool pose and its twist
JOINT_REF = layout("JointReference", valid=1, q=N, qd=N)  # joints and their speeds


def fill(buf: np.ndarray, layout_: Any, n: int = 0, **values: Any) -> None:
    """Write every field of ``layout_`` into ``buf`` by name (each value broadcast to its field):
    a field left out or one the layout does not have is an error, not a silent zero."""
    names = [f for f in layout_._fields if f != "total"]
    if missing := [f for f in names if f not in values]:
        raise ValueError(f"{type(layout_).__name__}: no value for {', '.join(missing)}")
    if unknown := [f for f in values if f not in names]:
        raise ValueError(
            f"{type(layout_).__name__} has no field {', '.join(unknown)}; valid: {', '.join(names)}"
        )
    for name in names:
        part(buf, getattr(layout_, name), n)[:] = values[name]
