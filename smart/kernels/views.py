"""Small matrices viewed in a flat array, for kernels.

The network keeps each module's numbers in flat arrays; a kernel sees a 3×3 rotation or a
6×n Jacobian in them.  numba's ``reshape`` checks and computes strides at run time (about
20 ns a view, and a tick makes some seventy); `mat` makes the same view from the address, at
no cost.  The view is valid while the array it is in lives: within the kernel call.  With
``NUMBA_DISABLE_JIT=1`` it is the slice, reshaped.
"""

from __future__ import annotations

import numpy as np
from numba.core import config

from smart.kernels.jit import kernel

if not config.DISABLE_JIT:
    from llvmlite import ir
    from numba import carray, types
    from numba.extending import intrinsic

    @intrinsic
    def _f64_ptr(typingctx, address):
        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], ir.DoubleType().as_pointer())

        return types.CPointer(types.float64)(types.int64), codegen

    @kernel
    def mat(a: np.ndarray, at: int, rows: int, cols: int) -> np.ndarray:
        """``a[at : at + rows·cols]`` as a ``rows × cols`` matrix (``a``: contiguous float64)."""
        return carray(_f64_ptr(a.ctypes.data + 8 * at), (rows, cols))

else:

    def mat(a: np.ndarray, at: int, rows: int, cols: int) -> np.ndarray:
        """``a[at : at + rows·cols]`` as a ``rows × cols`` matrix (``a``: contiguous float64)."""
        return a[at : at + rows * cols].reshape(rows, cols)


@kernel
def at(f, n: int) -> int:
    """Where the layout field ``f`` (`smart.kernels.layout.Field`) starts for ``n`` joints."""
    return (f.at_nn * n + f.at_n) * n + f.at


@kernel
def part(a: np.ndarray, base: int, f, n: int) -> np.ndarray:
    """The field ``f`` of the layout that starts at ``base`` in ``a``, for ``n`` joints (0 for a
    layout that does not grow with them)."""
    start = base + (f.at_nn * n + f.at_n) * n + f.at
    return a[start : start + (f.size_nn * n + f.size_n) * n + f.size]


@kernel
def size(f, n: int) -> int:
    """How many floats the layout field ``f`` holds for ``n`` joints (a layout's ``total``: its
    size)."""
    return (f.size_nn * n + f.size_n) * n + f.size
