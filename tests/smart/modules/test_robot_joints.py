"""ROBOT-JOINTS and a joint the robot cannot move (a stalled drive's): held there as at a limit."""

import numpy as np
import pinocchio as pin

from smart.chains import autonomous
from smart.network import Network
from smart.tools.scenes import beam_scene


def _reach(locked: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """An ideal robot asked to move its tool 0.3 m with the joints ``locked`` where they are:
    its joints before and after."""
    scene = beam_scene(1)
    arm = scene.arms[0]
    q0 = arm.robot.q.copy()
    arm.robot.locked = {j: float(q0[j]) for j in locked}
    X = scene.tool_world(0)
    net = Network()
    with net.edit() as e:
        autonomous(arm, target_W=pin.SE3(X.rotation, X.translation + [0.0, 0.3, 0.2]), duration_s=1.0).add_to(
            e
        )
    for _ in range(1500):
        net.step()
        scene.step_robots(net.dt_s)
    return q0, arm.robot.q.copy()


def test_a_locked_joint_stays_where_it_is_and_the_others_move():
    q0, free = _reach(())
    assert abs(free[1] - q0[1]) > 0.02, "the move needs the joint"
    q0, q = _reach((1,))
    assert q[1] == q0[1], "held where it is"
    assert np.abs(np.delete(q - q0, 1)).max() > 0.02, "the others still move"
