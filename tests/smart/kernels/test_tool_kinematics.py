import numpy as np
import pytest

from smart.geometry.kinematics import RobotModel
from smart.kernels.kmath import tool_kinematics
from smart.robots.catalog import par_gantry, puma560, puma760


@pytest.mark.parametrize("spec", [puma760(), puma560(), par_gantry()], ids=lambda s: s.name)
def test_the_ticks_tool_pose_and_jacobian_are_pinocchios(spec):
    """What the compiled tick finds from Pinocchio's world-frame Jacobian equals Pinocchio's own
    frame Jacobian (LOCAL_WORLD_ALIGNED) and tool pose, to rounding."""
    m = RobotModel.from_spec(spec)
    rng = np.random.default_rng(7)
    H, J = np.empty((3, 4)), np.empty((6, m.dof))
    for _ in range(50):
        q = rng.uniform(m.q_min, m.q_max)
        H_pin, J_pin = m.pose_jacobian(q)
        m.update_kinematics(q)
        tool_kinematics(*m.kinematics_sources(), m.tool_placement, H, J)
        assert np.abs(H - H_pin).max() < 1e-12
        assert np.abs(J - J_pin).max() < 1e-12


def test_the_ticks_kinematics_follow_the_joints_given_and_leave_the_models_other_calls_alone():
    m = RobotModel.from_spec(puma760())
    q1, q2 = np.full(m.dof, 0.1), np.full(m.dof, -0.2)
    m.update_kinematics(q1)
    Jw = m.kinematics_sources()[0]
    at_q1 = Jw.copy()
    m.fk_jacobian(q2)  # another pose asked of the model
    assert np.array_equal(m.kinematics_sources()[0], at_q1), "the tick's kinematics kept"
    m.update_kinematics(q2)
    assert not np.array_equal(Jw, at_q1), "updated in place, where the tick reads them"
