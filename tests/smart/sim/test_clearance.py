"""CLEARANCE keeps robots apart and off the table: they slow and stop short, nothing touches."""

import numpy as np
import pinocchio as pin
import pytest

from smart.chains import Arm, arm_tail, autonomous
from smart.errors import ConstantsError
from smart.events import EventKind
from smart.modules import Clearance, ClearanceConstants, Obstacle
from smart.network import Network
from smart.sim import World, sandia
from smart.sim.quiet_pybullet import pb


def _drive(targets: dict[str, np.ndarray], clearance: bool, seconds: float = 4.0):
    """Each robot's tool to a world point in 3 s; the smallest gaps seen and any contact."""
    with World(sandia().with_robots(list(targets))) as w:
        robots = [w.robot(n) for n in targets]
        tails = {r.name: arm_tail(Arm(r, r.X_W_B)) for r in robots}
        net = Network(dt_s=w.dt_s)
        with net.edit() as e:
            for r in robots:
                goal = pin.SE3(r.tool_pose_W().rotation, targets[r.name])
                autonomous(Arm(r, r.X_W_B), target_W=goal, duration_s=3.0, tail=tails[r.name]).add_to(e)
            obstacles = [Obstacle.of_box(w.objects["table"].spec)]
            constants = ClearanceConstants(enforce=clearance)  # off: it only measures the gaps
            keeper = Clearance(
                "clearance", [(tails[r.name][1], r.X_W_B) for r in robots], obstacles, constants
            )
            e.add(keeper)
        gaps: dict[str, float] = {}
        events, touching = [], 0
        for _ in range(round(seconds / w.dt_s)):
            events += net.step()
            w.step()
            for pair, g in keeper.gaps_m.items():
                gaps[pair] = min(gaps.get(pair, np.inf), g)
            a, b = robots[0].body, robots[-1].body
            touching += len(pb.getContactPoints(a, b, physicsClientId=w.client)) if len(robots) > 1 else 0
            touching += sum(
                len(pb.getContactPoints(r.body, w.objects["table"].body, physicsClientId=w.client))
                for r in robots
            )
        return gaps, touching, events, {r.name: r.tool_pose_W().translation for r in robots}


# The gantry's tool is driven to just beside the PUMA's, which holds still.
AT_THE_PUMA = {"puma_a": np.array([0.85, 0.19, 1.25]), "par_a": np.array([0.9, 0.19, 1.25])}


def test_a_gantry_driven_at_an_arm_stops_short_of_the_clearance_and_never_touches():
    gaps, touching, events, tools = _drive(AT_THE_PUMA, clearance=True)
    assert gaps["puma_a/par_a"] > 0.10, "never inside the 0.10 m clearance"
    assert touching == 0
    assert np.linalg.norm(tools["puma_a"] - AT_THE_PUMA["puma_a"]) < 5e-3, "the arm was not pushed"
    held = [e for e in events if e.kind is EventKind.CLEARANCE]
    assert held and "puma_a and par_a held" in held[0].message


def test_without_it_the_same_motion_collides():
    gaps, touching, _, _ = _drive(AT_THE_PUMA, clearance=False)
    assert gaps["puma_a/par_a"] < 0.0 and touching > 0


# Both move: the arm's tool and the gantry's swap sides, on paths 25 cm apart in y.
CROSSING = {"puma_a": np.array([1.15, 0.30, 1.25]), "par_a": np.array([0.85, 0.05, 1.25])}


def test_two_robots_on_crossing_paths_stop_short_of_each_other_and_never_touch():
    gaps, touching, _, _ = _drive(CROSSING, clearance=True, seconds=5.0)
    assert gaps["puma_a/par_a"] > 0.10 and touching == 0
    gaps, touching, _, _ = _drive(CROSSING, clearance=False, seconds=5.0)
    assert gaps["puma_a/par_a"] < 0.0 and touching > 0, "without it they collide"


def test_an_arm_driven_into_the_table_stops_above_it():
    down = {"puma_a": np.array([1.1, 0.19, 0.6])}  # 20 cm into the table top (z = 0.8)
    gaps, touching, _, tools = _drive(down, clearance=True)
    assert gaps["puma_a/table"] > 0.03 and touching == 0
    assert tools["puma_a"][2] > 0.8, "the tool stays above the table top"


def test_constants_are_checked():
    with pytest.raises(ConstantsError, match="at least 2 samples"):
        ClearanceConstants(samples_per_link=1)
