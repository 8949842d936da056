"""The simulated cell: grasps within tolerance, slips, refused commands, determinism."""

import numpy as np
import pinocchio as pin
import pytest

from smart.errors import GraspError, SimError, UnknownNameError
from smart.events import EventKind
from smart.robot import JointCommand
from smart.sim import BoxSpec, GripSpec, World, sandia
from smart.sim.lift import DOWN, place_tool


def _box_under(world: World, robot: str, mass_kg: float = 5.0) -> BoxSpec:
    """A box whose top grasp point is where ``robot``'s tool is now."""
    X_tool = world.robot(robot).tool_pose_W()
    X_box = pin.SE3(np.eye(3), X_tool.translation - np.array([0.0, 0.0, 0.05]))
    grasp = X_box.actInv(X_tool)
    spec = BoxSpec("box", (0.2, 0.2, 0.1), mass_kg, X_box, {"top": grasp})
    world.add_object(spec)
    return spec


def test_grasp_is_refused_out_of_tolerance_with_the_distance_in_the_message():
    with World(sandia().with_robots(["puma_a"])) as w:
        X_tool = w.robot("puma_a").tool_pose_W()
        X_box = pin.SE3(np.eye(3), X_tool.translation + np.array([0.01, 0.0, -0.05]))
        w.add_object(
            BoxSpec("box", (0.2, 0.2, 0.1), 5.0, X_box, {"top": pin.SE3(DOWN, np.array([0, 0, 0.05]))})
        )
        with pytest.raises(GraspError, match=r"puma_a cannot grasp 'box' at 'top': tool is 10\.0 mm"):
            w.grasp("puma_a", "box", "top")
        with pytest.raises(SimError, match="has no grasp 'side'; valid choices: top"):
            w.grasp("puma_a", "box", "side")
        with pytest.raises(UnknownNameError, match="unknown robot 'puma_z'; valid choices: puma_a"):
            w.robot("puma_z")


def test_a_weak_grip_slips_and_is_reported_while_a_firm_one_holds():
    for max_force, slips in ((10.0, True), (500.0, False)):
        with World(sandia().with_robots(["puma_a"])) as w:
            _box_under(w, "puma_a", 5.0)
            w.grasp("puma_a", "box", "top", GripSpec(max_force_N=max_force))
            for _ in range(500):
                w.step()
            kinds = [e.kind for e in w.drain_events()]
            assert (EventKind.SLIP in kinds) is slips, f"grip {max_force} N: events {kinds}"
            assert ("puma_a" in w.grasps) is not slips
            if not slips:
                f = w.grasps["puma_a"].wrench_on_object_W()
                assert abs(f[2] - 5.0 * 9.81) < 0.5, f"the grip carries the box's weight, got {f[2]:.2f} N"


def test_a_non_finite_command_is_never_applied_the_robot_holds():
    with World(sandia().with_robots(["puma_a"])) as w:
        r = w.robot("puma_a")
        q0 = r.measure().q.copy()
        r.command(JointCommand(np.full(6, np.nan), q0))
        for _ in range(300):
            w.step()
        assert np.all(np.isfinite(r.tau))
        assert np.abs(r.measure().q - q0).max() < 1e-3
        assert [e.kind for e in w.drain_events()] == [EventKind.FAULT]


def test_the_same_commands_give_bit_identical_runs():
    def run():
        with World(sandia().with_robots(["puma_a", "par_a"])) as w:
            for k in range(300):
                for r in w.robots.values():
                    r.command(JointCommand(np.full(r.model.dof, 0.2 * np.sin(k * 1e-2)), r.measure().q))
                w.step()
            return np.concatenate([r.measure().q for r in w.robots.values()])

    assert np.array_equal(run(), run())


def test_software_limits_narrow_the_model_and_bad_ranges_are_refused():
    with World(sandia().with_robots(["puma_a"])) as w:
        w.limit_joint("puma_a", "j1", lower=-0.2)
        assert w.robot("puma_a").model.q_min[0] == -0.2
        with pytest.raises(SimError, match="empty range"):
            w.limit_joint("puma_a", "j1", lower=0.5, upper=0.4)
        with pytest.raises(UnknownNameError, match="valid choices: j1, j2"):
            w.limit_joint("puma_a", "elbow")
        with pytest.raises(SimError, match="cannot reach"):
            place_tool(w, "puma_a", pin.SE3(DOWN, np.array([5.0, 0.0, 1.0])))
