"""Each robot of the cell, alone, moves its tool through the network and holds it under gravity."""

import numpy as np
import pinocchio as pin
import pytest

from smart.chains import Arm, autonomous
from smart.geometry.kinematics import pose_error
from smart.network import Network
from smart.sim import World, sandia, with_model

CASES = {
    "puma_a": sandia(),
    "puma_b": sandia(),
    "par_a": sandia(),
    "par_b": sandia(),
    "puma_560": sandia(),
    "par4": with_model(sandia(), "par_a", "par4", (3.3, 2.0, 1.3, 0.0)),
}
OFFSET_M = {"puma_560": [0.1, -0.1, -0.1]}  # it starts reaching up over the table's edge


@pytest.mark.parametrize("case", sorted(CASES))
def test_tool_reaches_a_pose_within_2mm_and_half_a_degree_and_holds(case):
    robot = "par_a" if case == "par4" else case
    with World(CASES[case].with_robots([robot])) as w:
        r = w.robot(robot)
        X0 = r.tool_pose_W()
        target = pin.SE3(
            pin.exp3(np.array([0.0, 0.0, 0.3])) @ X0.rotation,
            X0.translation + OFFSET_M.get(case, [0.1, 0.2, 0.1]),
        )
        net = Network(dt_s=w.dt_s)
        with net.edit() as e:
            autonomous(Arm(r, r.X_W_B), target_W=target, duration_s=2.0).add_to(e)
        held = []
        for k in range(4000):
            net.step()
            w.step()
            if k >= 3500:
                held.append(np.linalg.norm(pose_error(target, r.tool_pose_W())[:3]))
        err = pose_error(target, r.tool_pose_W())
        assert np.linalg.norm(err[:3]) < 2e-3, f"{case}: {np.linalg.norm(err[:3]) * 1e3:.2f} mm off"
        assert np.degrees(np.linalg.norm(err[3:])) < 0.5
        # Holding: within tolerance the whole time, and settling, not sagging.
        assert max(held) < 2e-3 and held[-1] <= held[0] + 1e-4
        assert not w.drain_events()
