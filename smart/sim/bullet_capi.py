"""pybullet's own C API (``PhysicsClientC_API.h``), for the calls made every tick.

The Python module is a thin layer over that API: each call parses its arguments, makes
the C calls and builds Python tuples of the results, about 1–2 µs a call, which for three
robots is as much as a quarter of the physics step.  The compiled robot side
(`smart.kernels.bullet`) makes the same C calls on the same client instead: bodies,
welds and settings are still made through the Python module.

The client's handle is the one pybullet keeps for a connection id (a table internal to
the module, found through the module's symbol table); the handle is checked on this
connection before use (`open_api`: a probe body read back through it), and where the table
or a function is missing the robot side uses the Python module, with the same results.
"""

from __future__ import annotations

import ctypes
import functools
import mmap
from dataclasses import dataclass

import numpy as np

from smart.sim.quiet_pybullet import pb

# The C functions the compiled side calls, in the order of `BulletAPI.table`; then the
# status codes it checks, read from this build (`_status_codes`).
FUNCTIONS = (
    "b3SubmitClientCommandAndWaitStatus",
    "b3GetStatusType",
    "b3RequestActualStateCommandInit",
    "b3GetJointState",
    "b3JointControlCommandInit2",
    "b3JointControlSetDesiredForceTorque",
    "b3InitGetUserConstraintStateCommand",
    "b3GetStatusUserConstraintState",
    "b3GetStatusActualState",
    "b3GetLinkState",
    "b3InitStepSimulationCommand",
)
STATE_OK, CONSTRAINT_OK = len(FUNCTIONS), len(FUNCTIONS) + 1
_CLIENTS = "sPhysicsClients1"  # pybullet.c: the handle of each connection id
_ANCHOR = "b3ConnectPhysicsDirect"  # exported: where the module was loaded


@dataclass(frozen=True)
class BulletAPI:
    """A connection's C handle and the addresses of the functions the robot side calls
    (``table``: `FUNCTIONS`, then the status codes of a state read and a weld read)."""

    handle: int
    table: np.ndarray


@functools.cache
def _module_symbols() -> tuple[int, int] | None:
    """The offsets of `_ANCHOR` and `_CLIENTS` in the pybullet module's file, from its ELF
    symbol table (``None`` when it has none: a stripped build, another platform)."""
    try:
        with open(pb.__file__, "rb") as f:
            raw = mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
    except (OSError, ValueError):
        return None
    if raw[:5] != b"\x7fELF\x02" or raw[5] != 1:  # 64-bit, little-endian
        return None
    shoff = int.from_bytes(raw[0x28:0x30], "little")
    shnum = int.from_bytes(raw[0x3C:0x3E], "little")
    sections = np.frombuffer(raw, dtype=_SECTION, count=shnum, offset=shoff)
    symtab = np.flatnonzero(sections["type"] == 2)  # SHT_SYMTAB
    if not len(symtab):
        return None
    sym = sections[symtab[0]]
    strs = sections[sym["link"]]
    names = raw[strs["offset"] : strs["offset"] + strs["size"]]
    table = np.frombuffer(raw, dtype=_SYMBOL, count=sym["size"] // _SYMBOL.itemsize, offset=sym["offset"])
    found = []
    for name in (_ANCHOR, _CLIENTS):
        at = names.find(b"\0" + name.encode() + b"\0")
        hits = table["value"][table["name"] == at + 1] if at >= 0 else ()
        if not len(hits):
            return None
        found.append(int(hits[0]))
    return found[0], found[1]


_SECTION = np.dtype(
    [
        ("name", "<u4"),
        ("type", "<u4"),
        ("flags", "<u8"),
        ("addr", "<u8"),
        ("offset", "<u8"),
        ("size", "<u8"),
        ("link", "<u4"),
        ("info", "<u4"),
        ("align", "<u8"),
        ("entsize", "<u8"),
    ]
)
_SYMBOL = np.dtype(
    [("name", "<u4"), ("info", "u1"), ("other", "u1"), ("shndx", "<u2"), ("value", "<u8"), ("size", "<u8")]
)


@functools.cache
def _library() -> ctypes.CDLL | None:
    try:
        return ctypes.CDLL(pb.__file__)
    except OSError:
        return None


def open_api(client: int) -> tuple[BulletAPI | None, str]:
    """The C API of pybullet connection ``client``, checked on it; or ``None`` and why not."""
    lib, symbols = _library(), _module_symbols()
    if lib is None or symbols is None:
        return None, "pybullet's module has no symbol table to find its connections in"
    try:
        addresses = [ctypes.cast(getattr(lib, f), ctypes.c_void_p).value or 0 for f in (_ANCHOR, *FUNCTIONS)]
    except AttributeError as e:
        return None, f"pybullet's module lacks a C function: {e}"
    base = addresses[0] - symbols[0]
    handle = ctypes.c_void_p.from_address(base + symbols[1] + 8 * client).value or 0
    if not handle:
        return None, f"no C handle for pybullet connection {client}"
    codes = _status_codes(lib, handle, client)
    if codes is None:
        return None, "pybullet's C API did not answer as this connection does"
    return BulletAPI(handle, np.array([*addresses[1:], *codes], dtype=np.int64)), ""


def _status_codes(lib: ctypes.CDLL, handle: int, client: int) -> tuple[int, int] | None:
    """The status types of a state read and of a weld read, if the handle is ``client``'s:
    a body made here must be the one the C API reads (its base where it was put)."""
    V = ctypes.c_void_p
    for name, res, args in (
        ("b3RequestActualStateCommandInit", V, [V, ctypes.c_int]),
        ("b3SubmitClientCommandAndWaitStatus", V, [V, V]),
        ("b3GetStatusType", ctypes.c_int, [V]),
        ("b3GetStatusActualState", ctypes.c_int, [V] * 8),
    ):
        getattr(lib, name).restype, getattr(lib, name).argtypes = res, args
    probe = pb.createMultiBody(baseMass=1.0, basePosition=[0.125, -0.375, 0.625], physicsClientId=client)
    try:
        submit = lib.b3SubmitClientCommandAndWaitStatus
        status = submit(handle, lib.b3RequestActualStateCommandInit(handle, probe))
        state_ok = lib.b3GetStatusType(status)
        q = ctypes.POINTER(ctypes.c_double)()
        got = lib.b3GetStatusActualState(status, None, None, None, None, ctypes.byref(q), None, None)
        if not got or not q or [q[0], q[1], q[2]] != [0.125, -0.375, 0.625]:
            return None
        # A weld's read answers with its own status; one made and removed here gives it.
        zero = [0.0, 0.0, 0.0]
        cid = pb.createConstraint(probe, -1, -1, -1, pb.JOINT_FIXED, zero, zero, zero, physicsClientId=client)
        if cid < 0:
            return None
        lib.b3InitGetUserConstraintStateCommand.restype = V
        lib.b3InitGetUserConstraintStateCommand.argtypes = [V, ctypes.c_int]
        status = submit(handle, lib.b3InitGetUserConstraintStateCommand(handle, cid))
        constraint_ok = lib.b3GetStatusType(status)
        pb.removeConstraint(cid, physicsClientId=client)
    finally:
        pb.removeBody(probe, physicsClientId=client)
    return state_ok, constraint_ok
