"""A bundle holds its arrays, not copies; `mat` views a flat array as a matrix; both behave the
same compiled and run as Python (``NUMBA_DISABLE_JIT=1``)."""

import numpy as np
import pytest
from jit_modes import run_script

from smart.kernels.plan import NetArrays
from smart.kernels.robot_io import RobotIO
from smart.kernels.views import mat

SCRIPT = """
import json, numpy as np
from smart.kernels.dispatch import plan_for
from smart.kernels.plan import NetArrays
from smart.kernels.views import mat
run_all = plan_for(()).run_all  # the dispatch for no module kind
from smart.kernels.layout import ROW, events_buffer, gather_rows
# A network of no modules: run_all gathers a measurement and settles its two waves through the bundle.
W, E, S = np.array([3.0, 1.0, 0.0, 0.0]), np.zeros(1), np.zeros(2)
outside = np.array([7.0, 8.0])
G = gather_rows([(outside, 0)])
i, rows, v = np.zeros(0, dtype=np.int64), np.zeros((0, ROW), dtype=np.int64), np.zeros(0)
net = NetArrays(i, rows, W, v, v, S, v, events_buffer(), np.array([1, 1]), np.array([0]), E, G)
status = run_all(net, 0.0, 1e-3, 0, 2)
a = np.arange(12.0)
m = mat(a, 3, 3, 3)
m[2, 2] = -1.0
print(json.dumps({"status": status, "E": E.tolist(), "kept": W[2:].tolist(), "S": S.tolist(), "a": a.tolist(), "m00": m[0, 0]}))
"""


def _run(disable_jit: bool) -> dict:
    return run_script(SCRIPT, disable_jit)


def test_a_kernel_writes_the_arrays_a_bundle_holds_compiled_and_as_python():
    compiled, python = _run(False), _run(True)
    assert compiled == python
    assert compiled["status"] == 0, "no module, no event: settled"
    # the port's energy, ½·dt·Σ(a² − b²), both waves reading W[1] = 1 as a: 0.5e-3 · ((1 − 9) + (1 − 1))
    assert compiled["E"] == [pytest.approx(-0.004, abs=1e-15)]
    assert compiled["kept"] == [3.0, 1.0], "this tick's waves kept for the next tick's readers"
    assert compiled["S"] == [7.0, 8.0], "the measurement gathered into the state first"
    assert compiled["m00"] == 3.0 and compiled["a"][11] == -1.0, "the view is the array's memory"


def test_a_bundle_shares_the_memory_of_its_arrays():
    from smart.kernels.jit import kernel

    q = np.zeros(3)
    arrays = [np.zeros(3) for _ in RobotIO.FIELDS]
    arrays[0] = arrays[1] = np.zeros(3, dtype=np.int64)
    arrays[3] = q
    r = RobotIO(*arrays)

    @kernel
    def set_q(r, x):
        r.q[1] = x

    set_q(r, 2.5)
    assert q[1] == 2.5


def test_a_bundle_made_with_the_wrong_arrays_says_which_it_takes():
    with pytest.raises(
        TypeError,
        match=r"NetArrays bundles plan, rows, waves, refs, params, state, scratch, events, a_idx, offsets, energy, "
        r"gathers: got 2",
    ):
        NetArrays(np.zeros(1), np.zeros(1))


def test_a_matrix_view_is_the_slice_reshaped():
    a = np.arange(30.0)
    assert np.array_equal(mat(a, 4, 2, 3), a[4:10].reshape(2, 3))
