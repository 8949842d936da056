"""Calls to a C function by its address, from a kernel.

The address is an argument (an ``int64``), not a constant compiled in, so the machine code
is cached on disk like every other kernel's.  Arguments are passed as C passes them on
x86-64 and arm64: an ``int64`` as a pointer or a 64-bit integer, an ``int32`` as ``int``,
a ``float64`` as ``double``.  ``ptrN`` (N arguments) returns a pointer (as ``int64``), ``intN``
an ``int``; ``f64_at`` reads a double a C function pointed to.  With ``NUMBA_DISABLE_JIT=1``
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
    from numba.extending import intrinsic

    def _codegen(context, builder, signature, args):
        arg_types = [context.get_value_type(t) for t in signature.args[1:]]
        fn_type = ir.FunctionType(context.get_value_type(signature.return_type), arg_types)
        fn = builder.inttoptr(args[0], fn_type.as_pointer())
        return builder.call(fn, args[1:])

    # numba's intrinsics take a fixed number of arguments: one of each arity used.
    @intrinsic
    def _ptr1(typingctx, address, a):
        return types.int64(types.int64, a), _codegen

    @intrinsic
    def _ptr2(typingctx, address, a, b):
        return types.int64(types.int64, a, b), _codegen

    @intrinsic
    def _ptr3(typingctx, address, a, b, c):
        return types.int64(types.int64, a, b, c), _codegen

    @intrinsic
    def _int1(typingctx, address, a):
        return types.int32(types.int64, a), _codegen

    @intrinsic
    def _int2(typingctx, address, a, b):
        return types.int32(types.int64, a, b), _codegen

    @intrinsic
    def _int3(typingctx, address, a, b, c):
        return types.int32(types.int64, a, b, c), _codegen

    @intrinsic
    def _int4(typingctx, address, a, b, c, d):
        return types.int32(types.int64, a, b, c, d), _codegen

    @intrinsic
    def _int8(typingctx, address, a, b, c, d, e, f, g, h):
        return types.int32(types.int64, a, b, c, d, e, f, g, h), _codegen

    @intrinsic
    def _f64_at(typingctx, address, index):
        """The double at ``address`` + 8 · ``index`` (memory a C function pointed to)."""

        def codegen(context, builder, signature, args):
            at = builder.inttoptr(args[0], ir.DoubleType().as_pointer())
            return builder.load(builder.gep(at, [args[1]]))

        return types.float64(types.int64, types.int64), codegen

    ptr1, ptr2, ptr3, int1, int2, int3, int4, int8 = _ptr1, _ptr2, _ptr3, _int1, _int2, _int3, _int4, _int8
    f64_at = _f64_at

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

    ptr1 = ptr2 = ptr3 = _caller(ctypes.c_int64)
    int1 = int2 = int3 = int4 = int8 = _caller(ctypes.c_int32)

    def f64_at(address, index):
        return ctypes.c_double.from_address(int(address) + 8 * int(index)).value
