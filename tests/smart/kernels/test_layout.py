"""Layouts declared from names and sizes: offsets end to end, sizes that grow with the joints,
filled by name with errors that say what is missing, viewed alike in Python and in a kernel."""

import numpy as np
import pytest

from smart.kernels.layout import N, at, extent, fill, floats, layout, part


def test_fields_lie_end_to_end_in_the_order_given():
    L = layout("Example", mass=6, decay=1, pose=12)
    assert [at(f) for f in L[:-1]] == [0, 6, 7]
    assert floats(L.total) == 19 and floats(L.pose) == 12


def test_sizes_that_grow_with_the_joints_place_every_later_field():
    L = layout("Arm", q=N, J=6 * N, H=12, tool=12 + N, M=N * N, y=N)
    for n in (1, 6, 7):
        starts = [0, n, 7 * n, 7 * n + 12, 8 * n + 24, 8 * n + 24 + n * n]
        assert [at(f, n) for f in L[:-1]] == starts
        assert floats(L.total, n) == n * n + 9 * n + 24
    inner = layout("Inner", a=N, b=6)
    outer = layout("Outer", head=3, inner=extent(inner), tail=1)
    assert at(outer.tail, 5) == 3 + 5 + 6


def test_fill_writes_each_field_by_name_and_refuses_a_missing_or_unknown_one():
    L = layout("Example", w=N, gain=1, tool=12 + N)
    buf = np.zeros(floats(L.total, 2))
    fill(buf, L, 2, w=[1.0, 2.0], gain=3.0, tool=np.arange(14.0))
    assert buf.tolist() == [1.0, 2.0, 3.0, *np.arange(14.0)]
    with pytest.raises(ValueError, match="Example: no value for gain"):
        fill(buf, L, 2, w=[1.0, 2.0], tool=np.zeros(14))
    with pytest.raises(ValueError, match="Example has no field gian; valid: w, gain, tool"):
        fill(buf, L, 2, w=[1.0, 2.0], gain=1.0, gian=1.0, tool=np.zeros(14))


def test_a_field_named_total_or_a_size_that_is_not_a_count_is_refused():
    with pytest.raises(ValueError, match="'total' is the layout's own size"):
        layout("Bad", total=3)
    with pytest.raises(TypeError, match="a count of floats or a multiple of N"):
        layout("Bad", x=1.5)


def test_a_kernel_views_a_field_where_python_does():
    from smart.kernels.jit import kernel
    from smart.kernels.views import part as kernel_part

    L = layout("Example", q=N, J=6 * N, M=N * N)

    @kernel
    def mark(buf, base, n):
        m = kernel_part(buf, base, L.M, n)
        for i in range(m.shape[0]):
            m[i] = 1.0

    buf = np.zeros(4 + floats(L.total, 3))
    mark(buf, 4, 3)
    expected = np.zeros_like(buf)
    part(expected[4:], L.M, 3)[:] = 1.0
    assert buf.tolist() == expected.tolist() and buf.sum() == 9.0
