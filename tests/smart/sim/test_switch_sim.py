"""Joining two robots' own chains into a coordinated group while they carry a beam, and back."""

import numpy as np
import pytest

from smart.chains import arm_tail, autonomous, join, measured_grasps, split
from smart.sim.lift import Lift, LiftPlan
from smart.trajectory import OffsetTrajectory

JOIN, SPLIT = 1000, 2000


def _carry(switch: bool):
    with Lift(LiftPlan(("puma_a", "puma_b"), ("left", "right"))) as lift:
        arms, path = lift.arms(), lift.path()
        grasps = measured_grasps(arms, [lift.spec.grasps[g] for g in lift.plan.grasps])
        own_paths = [OffsetTrajectory(path, g) for g in grasps]
        tails = [arm_tail(a, admittance_rate_per_s=lift.plan.yield_rate_per_s) for a in arms]
        with lift.network.edit() as e:
            for arm, traj, tail in zip(arms, own_paths, tails, strict=True):
                autonomous(arm, trajectory=traj, tail=tail).add_to(e)
        qd_cmd, internal = [], []
        for k in range(3500):
            if switch and k == JOIN:
                with lift.network.edit() as e:
                    join(e, "beam", arms, grasps, tails, trajectory=path)
            if switch and k == SPLIT:
                with lift.network.edit() as e:
                    split(e, "beam", arms, tails, own_paths)
            lift.network.step()
            lift.world.step()
            qd_cmd.append(np.concatenate([joints.qd_cmd for _, joints in tails]))
            internal.append(lift.world.internal_force_N("beam"))
        modules = set(lift.network.modules)
        return np.array(qd_cmd), np.array(internal), modules, lift.spec.weight_N


@pytest.mark.slow
def test_switching_between_own_chains_and_a_group_while_carrying_is_bumpless():
    qd, internal, modules, W = _carry(switch=True)
    assert "beam_dual1" not in modules and "puma_a_kbi" in modules, "split back into own chains"
    for k in (JOIN, SPLIT):
        jump = np.abs(qd[k] - qd[k - 1]).max()
        assert jump < 0.01, f"switch at tick {k}: joint velocity command jumps {jump:.4f} rad/s"
        after = internal[k : k + 500].max()
        assert after <= 0.15 * W, f"internal force {after:.1f} N after the switch at tick {k}"
    assert np.sqrt(np.mean(internal**2)) <= 0.05 * W
