"""pybullet and Pinocchio read the same URDF: tool poses and Jacobians agree."""

import numpy as np
import pybullet as pb
import pytest

from smart.sim import World, sandia, with_model

ROBOTS = ["puma_a", "puma_b", "par_a", "par_b", "puma_560"]


@pytest.fixture(scope="module")
def world():
    cell = sandia().with_robots(ROBOTS)
    with World(cell) as w:
        yield w


@pytest.fixture(scope="module")
def par4_world():
    with World(with_model(sandia(), "par_a", "par4", (3.3, 2.0, 1.3, 0.0)).with_robots(["par_a"])) as w:
        yield w


def _agreement(w: World, name: str, samples: int = 30) -> tuple[float, float]:
    r = w.robot(name)
    m = r.model
    rng = np.random.default_rng(7)
    worst_pose = worst_jac = 0.0
    for _ in range(samples):
        q = rng.uniform(np.maximum(m.q_min, -3.0), np.minimum(m.q_max, 3.0))
        for j, qj in zip(r.joint_ids, q, strict=True):
            pb.resetJointState(r.body, j, float(qj), 0.0, physicsClientId=w.client)
        X, J = m.fk_jacobian(q)
        worst_pose = max(worst_pose, np.abs((r.X_W_B * X).homogeneous - r.tool_pose_W().homogeneous).max())
        zeros = [0.0] * m.dof
        lin, ang = pb.calculateJacobian(
            r.body, r.tool_link, [0, 0, 0], q.tolist(), zeros, zeros, physicsClientId=w.client
        )
        worst_jac = max(worst_jac, np.abs(np.vstack([lin, ang]) - J).max())  # both in base axes
    return worst_pose, worst_jac


@pytest.mark.parametrize("name", ROBOTS)
def test_tool_pose_and_jacobian_agree_to_a_micrometre(world, name):
    pose, jac = _agreement(world, name)
    assert pose < 1e-6, f"{name}: tool poses differ by {pose:.2e}"
    assert jac < 1e-6, f"{name}: Jacobians differ by {jac:.2e}"


def test_four_axis_gantry_agrees_too(par4_world):
    pose, jac = _agreement(par4_world, "par_a")
    assert pose < 1e-6 and jac < 1e-6
    assert par4_world.robot("par_a").model.dof == 4
