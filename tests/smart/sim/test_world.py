"""The simulated cell: grasps within tolerance, slips, refused commands, determinism."""

import numpy as np
import pinocchio as pin
import pytest

from smart.errors import GraspError, SimError, UnknownNameError
from smart.events import EventKind
from smart.robot import JointCommand
from smart.sim import BoxSpec, GripSpec, World, sandia
from smart.sim.lift import DOWN, place_tool
from smart.sim.quiet_pybullet import pb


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


def _box_at(world: World, robot: str, offset_m: np.ndarray, turn_deg: float = 0.0) -> None:
    """A box whose grasp point 'top' is ``offset_m`` from the robot's tool and turned
    ``turn_deg`` about the tool's x axis."""
    X_tool = world.robot(robot).tool_pose_W()
    X_grasp = pin.SE3(X_tool.rotation @ pin.exp3(np.radians([turn_deg, 0, 0])), X_tool.translation + offset_m)
    X_box = pin.SE3(np.eye(3), X_grasp.translation - np.array([0.0, 0.0, 0.05]))
    world.add_object(BoxSpec("box", (0.2, 0.2, 0.1), 2.0, X_box, {"top": X_box.actInv(X_grasp)}))


@pytest.mark.parametrize(
    ("offset_mm", "turn_deg", "accepted"),
    [(4.9, 0.0, True), (5.1, 0.0, False), (0.0, 2.9, True), (0.0, 3.1, False)],
)
def test_a_grasp_closes_within_5_mm_and_3_degrees_and_not_beyond(offset_mm, turn_deg, accepted):
    with World(sandia().with_robots(["puma_a"])) as w:
        _box_at(w, "puma_a", np.array([offset_mm * 1e-3, 0.0, 0.0]), turn_deg)
        if accepted:
            assert w.grasp("puma_a", "box", "top").grasp == "top"
        else:
            with pytest.raises(GraspError, match=r"\(tolerance 5\.0 mm, 3\.0°\)"):
                w.grasp("puma_a", "box", "top")


@pytest.mark.parametrize(
    ("moved_mm", "turned_deg", "why"),
    [
        (2.9, 0.0, ""),
        (3.1, 0.0, "the weld stretched 3.1 mm (a slip is 3 mm)"),
        (0.0, 1.9, ""),
        (0.0, 2.1, "the weld turned 2.1° (a slip is 2°)"),
    ],
)
def test_a_weld_stretched_past_3_mm_or_2_degrees_is_a_slip(moved_mm, turned_deg, why):
    with World(sandia().with_robots(["puma_a"])) as w:
        spec = _box_under(w, "puma_a", 2.0)
        g = w.grasp("puma_a", "box", "top")
        X = spec.X_W * pin.SE3(pin.exp3(np.radians([0, turned_deg, 0])), np.array([moved_mm * 1e-3, 0, 0]))
        pb.resetBasePositionAndOrientation(
            w.objects["box"].body,
            X.translation,
            pin.Quaternion(X.rotation).coeffs(),
            physicsClientId=w.client,
        )
        stretched = X.actInv(spec.X_W * g.X_obj_tool)  # where the tool is, seen from the moved box
        assert g.slipped() == why, stretched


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


def test_joint_readings_that_are_not_finite_brake_the_robot_and_no_nan_torque_is_sent():
    with World(sandia().with_robots(["puma_a"])) as w:
        r = w.robot("puma_a")
        r.frozen[2] = float("nan")  # an encoder reading NaN
        for _ in range(50):
            w.step()
        assert np.all(np.isfinite(r.tau))
        assert r.braked == "puma_a: joint readings not finite"
        faults = [e.message for e in w.drain_events() if e.kind is EventKind.FAULT]
        assert faults == ["puma_a: joint readings not finite; brakes on"]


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


def test_a_weld_closed_this_tick_counts_in_the_squeeze_only_once_its_wrist_has_been_read():
    """A robot joining two that carry a beam: before a physics step its weld has no reading,
    and reading it as zero would make its whole share of the weight look like a squeeze."""
    from smart.sim.lift import beam

    with World(sandia().with_robots(["puma_a", "puma_b", "par_a"])) as w:
        spec = beam(15.0)
        w.add_object(spec)
        for robot, g in (("puma_a", "left"), ("puma_b", "right"), ("par_a", "middle")):
            place_tool(w, robot, spec.X_W * spec.grasps[g])
        w.grasp("puma_a", "beam", "left")
        w.grasp("puma_b", "beam", "right")
        for _ in range(200):  # the pair takes the weight (their payload shares) off the table
            w.step()
        carried = sum(g.wrench_on_object_W()[2] for g in w.grasps.values())
        assert carried == pytest.approx(15.0 * 9.81, rel=0.1)
        before = w.internal_force_N("beam")
        w.grasp("par_a", "beam", "middle")
        assert w.internal_force_N("beam") == pytest.approx(before), "par_a's weld: not read yet"
        w.step()
        parts = w.internal_wrenches_W("beam")
        assert set(parts) == {"puma_a", "puma_b", "par_a"} and np.linalg.norm(parts["par_a"]) > 0.0
