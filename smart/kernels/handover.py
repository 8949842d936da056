"""Bumpless hand-over, compiled: a jump seen when a module's neighbours change, faded out.

``H``: ``[armed, offset under way, offset (d)]``.  Armed (at a rewiring), the next blend
takes the jump from where the signal was heading (``expected``) to where it is; the offset
then decays to nothing over ``time_s``: a bounded store, so the module stays passive.
"""

from __future__ import annotations

from smart.kernels.jit import kernel


@kernel
def blend(value, expected, has_expected: bool, H, dt_s: float, time_s: float, out) -> None:
    """``out = value`` plus the fading offset."""
    d = value.shape[0]
    if H[0] != 0.0 and has_expected:
        for i in range(d):
            H[2 + i] = expected[i] - value[i]
        H[1] = 1.0
    H[0] = 0.0
    if H[1] == 0.0:
        for i in range(d):
            out[i] = value[i]
        return
    keep = max(0.0, 1.0 - dt_s / time_s)
    for i in range(d):
        H[2 + i] *= keep
        out[i] = value[i] + H[2 + i]
