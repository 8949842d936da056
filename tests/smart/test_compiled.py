"""The compiled kernels and the same code run as Python (``NUMBA_DISABLE_JIT=1``, for debugging)
give the same run: a coordinated carry of two ideal robots, to the last bit."""

from jit_modes import run_script

SCRIPT = """
import json, numpy as np, pinocchio as pin
from smart import Network, coordinated
from smart.tools.scenes import beam_scene, rotz
scene = beam_scene(2)
target = pin.SE3(rotz(0.5), scene.X_W_obj.translation + [0, 0.3, 0.4])
net = Network()
with net.edit() as e:
    coordinated("beam", scene.arms, scene.grasps, target_W=target, duration_s=0.5).add_to(e)
for _ in range(600):
    net.step()
    scene.step_robots(net.dt_s)
print(json.dumps({"q": [list(r.q) for r in scene.robots], "waves": list(net._buf), "energy": net.module_energy()}))
"""


def _run(disable_jit: bool) -> dict:
    return run_script(SCRIPT, disable_jit)


def test_the_kernels_compiled_and_run_as_python_give_the_same_run():
    compiled, python = _run(False), _run(True)
    assert compiled == python, "to the last bit: no fast-math, the same operations in the same order"
    assert len(compiled["waves"]) > 50 and any(compiled["waves"]), "a network under way"


def test_the_scratch_a_network_lends_its_kernels_holds_what_each_needs():
    from smart.kernels import dual_kin, kbi, path, robot_joints, robot_kin, teleop, wall
    from smart.kernels.layout import floats, scratch_floats

    for n in range(1, 13):  # joints; task ports are 6 wide
        room = scratch_floats(max(n, 6))
        laid_out = [
            floats(k.SCRATCH.total, n) for k in (robot_kin, robot_joints, kbi, dual_kin, teleop, wall)
        ]
        assert room >= max([*laid_out, path.scratch_size(n)]), n
