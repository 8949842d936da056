import numpy as np
import pytest

from smart.kernels.gather import gather
from smart.kernels.layout import gather_rows


def test_a_gather_copies_each_array_row_by_row_whatever_its_strides():
    J = np.asfortranarray(np.arange(12.0).reshape(6, 2))  # column-major, as Pinocchio keeps it
    every_other = np.arange(10.0)[::2]
    S = np.full(20, -1.0)
    gather(gather_rows([(J, 0), (every_other, 13)], base=1), S)
    assert S[1:13].tolist() == J.reshape(12).tolist(), "row by row, not in memory order"
    assert S[14:19].tolist() == [0.0, 2.0, 4.0, 6.0, 8.0]
    assert S[0] == S[13] == S[19] == -1.0, "nothing written outside the rows"


def test_a_gather_reads_the_arrays_as_they_are_when_it_runs():
    q = np.zeros(3)
    rows = gather_rows([(q, 0)])
    S = np.zeros(3)
    q[:] = [1.0, 2.0, 3.0]  # the robot's new measurement, in place
    gather(rows, S)
    assert S.tolist() == [1.0, 2.0, 3.0]


def test_only_float_arrays_of_one_or_two_dimensions_are_gathered():
    with pytest.raises(TypeError, match="float64 with one or two dimensions, not int64"):
        gather_rows([(np.zeros(3, dtype=np.int64), 0)])
    with pytest.raises(TypeError, match=r"not float64 \(2, 2, 2\)"):
        gather_rows([(np.zeros((2, 2, 2)), 0)])
