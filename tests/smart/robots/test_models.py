"""Robot tables give URDFs that Pinocchio reads, with the documented kinematics."""

import numpy as np
import pytest

from smart.errors import RobotModelError
from smart.geometry.kinematics import RobotModel, solve_ik
from smart.robots import CATALOG, puma760


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_every_robot_builds_and_its_home_pose_is_regular(name):
    spec = CATALOG[name]()
    model = RobotModel.from_spec(spec)
    assert model.dof == spec.dof == (4 if name == "par4" else 6)
    q = spec.home_q()
    assert model.within_limits(q)
    assert np.linalg.matrix_rank(model.jacobian(q), tol=1e-6) == min(6, model.dof)


def test_puma760_reach_and_shoulder_height():
    """Wrist centre at most sqrt((a2 + d4)² + d3²) = 1.264 m from the shoulder, 1.12 m up."""
    model = RobotModel.from_spec(puma760())
    rng = np.random.default_rng(0)
    shoulder = np.array([0.0, 0.0, 1.12])
    reach = max(
        np.linalg.norm(model.fk(rng.uniform(model.q_min, model.q_max)).translation - shoulder)
        for _ in range(3000)
    )
    expected = np.hypot(0.65 + 0.60, 0.19) + 0.25  # plus the 0.25 m tool
    assert expected - 0.02 < reach <= expected + 1e-9
    # Craig's zero pose: upper arm forward (a2), shoulder offset d3, forearm and tool hanging down.
    np.testing.assert_allclose(model.fk(np.zeros(6)).translation, [0.65, 0.19, 1.12 - 0.60 - 0.25], atol=1e-9)


def test_ik_finds_a_reachable_pose_and_bad_urdf_is_a_clear_error():
    model = RobotModel.from_spec(puma760())
    target = model.fk(puma760().home_q() + 0.1)
    q, residual = solve_ik(model, target, puma760().home_q())
    assert residual < 1e-9
    np.testing.assert_allclose(model.fk(q).homogeneous, target.homogeneous, atol=1e-8)
    with pytest.raises(RobotModelError, match="cannot read URDF for 'broken'"):
        RobotModel("<robot name='x'><link name='a'/><joint/></robot>", name="broken")
    with pytest.raises(RobotModelError, match="no frame 'gripper'; frames are: universe"):
        RobotModel(model.urdf, tool_frame="gripper", name="puma")
