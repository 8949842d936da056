"""The robot side's calls on pybullet's C API: found on the connection, reading what the Python
module reads, and giving the very run the Python module's calls give."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smart.kernels import bullet
from smart.sim.bullet_capi import open_api
from smart.sim.lift import Lift, LiftPlan
from smart.sim.quiet_pybullet import pb

ROOT = Path(__file__).resolve().parents[3]
TWO = LiftPlan(("puma_a", "puma_b"), ("left", "right"), duration_s=1.0)


def test_each_connection_has_its_own_handle_and_the_same_functions():
    a, b = pb.connect(pb.DIRECT), pb.connect(pb.DIRECT)
    try:
        (api_a, why_a), (api_b, why_b) = open_api(a), open_api(b)
        assert api_a is not None and api_b is not None, (why_a, why_b)
        assert api_a.handle != api_b.handle
        np.testing.assert_array_equal(api_a.table, api_b.table)
        assert pb.getNumBodies(physicsClientId=a) == 0, "the probe body is gone again"
    finally:
        pb.disconnect(a)
        pb.disconnect(b)


def test_the_compiled_calls_read_what_pybullet_reads():
    with Lift(TWO, compiled_io=True) as lift:
        w = lift.world
        assert w.api is not None, w.api_why
        for _ in range(50):
            w.step()
        r, g = w.robot("puma_a"), w.grasps["puma_a"]
        q, qd, buf = np.zeros(r.model.dof), np.zeros(r.model.dof), np.zeros(bullet.JOINT_STATE_DOUBLES)
        assert bullet.read_joints(w.api.table, w.api.handle, r.body, np.array(r.joint_ids), buf, q, qd)
        states = pb.getJointStates(r.body, r.joint_ids, physicsClientId=w.client)
        np.testing.assert_array_equal(q, [s[0] for s in states])
        np.testing.assert_array_equal(qd, [s[1] for s in states])
        out = np.zeros(6)
        assert bullet.weld_wrench(w.api.table, w.api.handle, g.cid, np.zeros(bullet.WELD_STATE_DOUBLES), out)
        np.testing.assert_array_equal(out, -np.array(pb.getConstraintState(g.cid, physicsClientId=w.client)))


def test_a_body_or_weld_pybullet_does_not_know_is_a_failed_read_not_a_crash():
    with Lift(TWO, compiled_io=True) as lift:
        w = lift.world
        q = np.zeros(6)
        assert not bullet.read_joints(w.api.table, w.api.handle, 999, np.arange(6), np.zeros(9), q, q.copy())
        assert not bullet.weld_wrench(w.api.table, w.api.handle, 999, np.zeros(7), np.zeros(6))


def _carry(compiled_io: bool) -> tuple[np.ndarray, np.ndarray]:
    with Lift(TWO, compiled_io=compiled_io) as lift:
        assert (lift.world.api is not None) == compiled_io
        lift.build()
        net, w = lift.network, lift.world
        q, f = [], []
        for _ in range(600):
            net.step()
            w.step()
            q.append(np.concatenate([r.io.q for r in w.robots.values()]))
            f.append(w.grasps["puma_a"].wrench_on_object_W().copy())
        return np.array(q), np.array(f)


def test_a_carry_through_the_c_api_is_the_carry_through_the_python_module_to_the_last_bit():
    (q_c, f_c), (q_py, f_py) = _carry(True), _carry(False)
    assert np.abs(q_c[-1] - q_c[0]).max() > 0.05, "the robots moved"
    np.testing.assert_array_equal(q_c, q_py)
    np.testing.assert_array_equal(f_c, f_py)


SCRIPT = """
import json, numpy as np
from smart.sim.lift import Lift, LiftPlan
with Lift(LiftPlan(("puma_a", "puma_b"), ("left", "right"), duration_s=1.0), compiled_io=True) as lift:
    assert lift.world.api is not None, lift.world.api_why
    lift.build()
    for _ in range(150):
        lift.network.step()
        lift.world.step()
    print(json.dumps([list(r.io.q) for r in lift.world.robots.values()]))
"""


def test_the_c_calls_run_as_python_too():
    """With ``NUMBA_DISABLE_JIT=1`` the same calls go through ctypes: the same run."""
    runs = []
    for off in (False, True):
        env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
        env.pop("NUMBA_DISABLE_JIT", None)
        if off:
            env["NUMBA_DISABLE_JIT"] = "1"
        r = subprocess.run(
            [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, timeout=300
        )
        assert r.returncode == 0, r.stderr
        runs.append(json.loads(r.stdout))
    assert runs[0] == runs[1]


def test_a_world_used_after_it_closed_says_so_instead_of_crashing():
    lift = Lift(TWO)
    lift.world.close()
    with pytest.raises(pb.error, match="Not connected"):
        lift.world.step()


def test_a_weld_stretch_read_through_the_c_api_is_the_python_modules_to_the_last_bit():
    stretches = []
    for compiled_io in (True, False):
        with Lift(TWO, compiled_io=compiled_io) as lift:
            lift.build()
            g = lift.world.grasps["puma_a"]
            got = []
            for _ in range(300):
                lift.network.step()
                lift.world.step()
                got.append(g.stretch())
            stretches.append(got)
    assert stretches[0] == stretches[1]
    assert 0.0 < max(m for m, _ in stretches[0]) < 1e-3, "a weld stretches, a little"
