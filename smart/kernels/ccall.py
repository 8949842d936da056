"""Calls to a C function by its address, from a kernel.

The address is an argument (an ``int64``), not a constant compiled in, so the machine code
is cached on disk like every other kernel's.  Arguments are passed as C passes them on
x86-64 and arm64: an ``int64`` as a pointer or a 64-bit integer, an ``int32`` as ``int``,
a ``float64`` as ``double``.  ``ptr_call`` returns a pointer (as ``int64``), ``int_call`` an
``int``; ``f64_at`` reads a double a C function pointed to.  With ``NUMBA_DISABLE_JIT=1``
the same calls go through ctypes.
"""

from __future__ import annotations

import ctypes
import functools

import numpy as np
from numba import types
from numba.core import config

if not config.DISABLE_JIT:
    from llvmlite import ir
    from numba.core import cgutils
    from numba.extending import intrinsic

    def _calling(returns):
        """An intrinsic ``(address, *args)`` calling the C function at ``address`` with ``args``
        and returning ``returns``."""

        def typer(typingctx, address, *args):
            def codegen(context, builder, signature, values):
                arg_types = [context.get_value_type(t) for t in args]
                fn_type = ir.FunctionType(context.get_value_type(returns), arg_types)
                fn = builder.inttoptr(values[0], fn_type.as_pointer())
                return builder.call(fn, cgutils.unpack_tuple(builder, values[1]))

            return returns(types.int64, types.StarArgTuple.from_types(args)), codegen

        return intrinsic(typer)

    ptr_call, int_call = _calling(types.int64), _calling(types.int32)

    @intrinsic
    def f64_at(typingctx, address, index):
        """The double at ``address`` + 8 · ``index`` (memory a C function pointed to)."""

        def codegen(context, builder, signature, args):
            at = builder.inttoptr(args[0], ir.DoubleType().as_pointer())
            return builder.load(builder.gep(at, [args[1]]))

        return types.float64(types.int64, types.int64), codegen

else:

    def _ctype(value) -> type:
        if isinstance(value, np.int32):
            return ctypes.c_int32
        if isinstance(value, float | np.floating):
            return ctypes.c_double
        return ctypes.c_int64

    @functools.cache
    def _function(address: int, returns: type, args: tuple[type, ...]):
        return ctypes.CFUNCTYPE(returns, *args)(address)

    def _caller(returns: type):
        def call(address, *args):
            fn = _function(int(address), returns, tuple(_ctype(a) for a in args))
            return fn(*[a.item() if isinstance(a, np.generic) else a for a in args])

        return call

    ptr_call, int_call = _caller(ctypes.c_int64), _caller(ctypes.c_int32)

    def f64_at(address, index):
        return ctypes.c_double.from_address(int(address) + 8 * int(index)).value
