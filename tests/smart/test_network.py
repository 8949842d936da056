"""Network wiring: errors that name both ends, exact delays, atomic edits, schedule order."""

import numpy as np
import pinocchio as pin
import pytest
from scenes import beam_scene

from smart.chains import Arm, arm_tail, autonomous
from smart.errors import PortConnectionError, TopologyError, UnknownNameError
from smart.links import LinkSpec
from smart.modules import Hold, HoldConstants, Kbi, KbiConstants, Path, PathConstants
from smart.network import Network
from smart.port import Space
from smart.robot import IdealRobot
from smart.waves import task_impedance

B6 = tuple(task_impedance(200, 10))


def test_impedance_mismatch_names_both_modules_ports_and_values():
    net = Network()
    hold = Hold("hold", HoldConstants(B6))
    kbi = Kbi("kbi", KbiConstants(B_t=300.0))
    with pytest.raises(PortConnectionError) as err:
        net.build([hold, kbi], [("hold.out", "kbi.up")])
    msg = str(err.value)
    assert "hold.out (HOLD)" in msg and "kbi.up (KBI)" in msg
    assert "impedances differ ([200, 200, 200, 10, 10, 10] vs [300, 300, 300, 10, 10, 10])" in msg


def test_size_and_space_mismatches_are_refused():
    scene = beam_scene(2)
    _kin, joints = arm_tail(scene.arms[0])
    hold = Hold("hold", HoldConstants(B6))
    with pytest.raises(PortConnectionError, match=r"hold.out \(HOLD\) -> puma_a_joints.joint"):
        Network().build([hold, joints], [("hold.out", "puma_a_joints.joint")])
    jhold = Hold("jh", HoldConstants(tuple(joints.joint.B), Space.JOINT))
    with pytest.raises(PortConnectionError, match=r"jh\.out is joint space, kbi\.up is task space"):
        Network().build([jhold, Kbi("kbi")], [("jh.out", "kbi.up")])
    four = Hold("four", HoldConstants((1.0, 1.0, 1.0, 1.0), Space.JOINT))
    with pytest.raises(PortConnectionError, match=r"sizes differ \(4 vs 6\)"):
        Network().build([four, joints], [("four.out", "puma_a_joints.joint")])


def test_direction_and_double_use_are_refused():
    a, b = Hold("a", HoldConstants(B6)), Kbi("k")
    with pytest.raises(PortConnectionError, match="from a DOWN port to an UP port"):
        Network().build([a, b], [("k.up", "a.out")])
    c = Kbi("k2")
    with pytest.raises(PortConnectionError, match=r"a\.out is already linked to k\.up"):
        Network().build([a, b, c], [("a.out", "k.up"), ("a.out", "k2.up")])


def test_unknown_names_list_the_choices():
    a, b = Hold("a", HoldConstants(B6)), Kbi("k")
    with pytest.raises(UnknownNameError, match=r"unknown port of KBI 'k' 'upp'; valid choices: down, up"):
        Network().build([a, b], [("a.out", "k.upp")])
    with pytest.raises(UnknownNameError, match="unknown module 'kk'; valid choices: a, k"):
        Network().build([a, b], [("a.out", "kk.up")])


def test_unconnected_ports_and_cycles_are_topology_errors():
    with pytest.raises(TopologyError, match=r"unconnected ports: k\.down"):
        Network().build([Hold("a", HoldConstants(B6)), Kbi("k")], [("a.out", "k.up")])
    k1, k2 = Kbi("k1"), Kbi("k2")
    with pytest.raises(TopologyError, match="cycle through: k1, k2"):
        Network().build([k1, k2], [("k1.down", "k2.up"), ("k2.down", "k1.up")])


def test_a_failed_edit_changes_nothing():
    scene = beam_scene(1)
    net = Network()
    e = net.edit()
    autonomous(scene.arms[0], target_W=scene.tool_world(0), duration_s=1.0).add_to(e)
    e.commit()
    before = (net.order, net.links)
    with pytest.raises(PortConnectionError), net.edit() as bad:
        bad.remove("puma_a_kbi")
        bad.add(Kbi("other", KbiConstants(B_t=999.0)))
        bad.connect("puma_a_path.out", "other.up")
        bad.connect("other.down", "puma_a_frame.world")
    assert (net.order, net.links) == before
    net.run(10)  # still runs


def test_schedule_runs_heads_first_and_delays_are_exact():
    hold = Hold("hold", HoldConstants(B6))
    model_scene = beam_scene(1)
    kin, joints = arm_tail(model_scene.arms[0])
    net = Network().build(
        [hold, kin, joints],
        [
            LinkSpec("hold.out", "puma_a_kin.task", delay_fwd=7, delay_back=3),
            ("puma_a_kin.joint", "puma_a_joints.joint"),
        ],
    )
    assert net.order == ["hold", "puma_a_kin", "puma_a_joints"]
    sent = []
    for k in range(20):
        net.step()
        sent.append(hold.out.b.copy())
        if k >= 7:
            np.testing.assert_array_equal(kin.task.a, sent[k - 7])


def test_link_energy_is_the_energy_in_flight():
    scene = beam_scene(1)
    arm = scene.arms[0]
    target = pin.SE3(scene.tool_world(0).rotation, scene.tool_world(0).translation + [0, 0.1, 0])
    chain = autonomous(arm, target_W=target, duration_s=0.5)
    chain.links[1] = LinkSpec(chain.links[1].down, chain.links[1].up, 40, 40)
    net = Network()
    e = net.edit()
    chain.add_to(e)
    e.commit()
    worst = 0.0
    for _ in range(800):
        net.step()
        arm.robot.step(net.dt_s)
        worst = min(worst, min(net.link_energy().values()))
    assert worst >= -1e-9
    assert max(net.link_energy().values()) > 0  # the delayed link holds waves in flight


def test_a_link_made_at_a_switch_counts_its_energy_from_the_switch():
    scene = beam_scene(1)
    arm = scene.arms[0]
    tail = arm_tail(arm)

    def head(k: int, dy_m: float):
        X = scene.tool_world(0)
        target = pin.SE3(X.rotation, X.translation + [0, dy_m, 0])
        return autonomous(arm, target_W=target, duration_s=0.3, tail=tail, name=f"h{k}")

    net = Network()
    with net.edit() as e:
        head(1, 0.1).add_to(e)
    for _ in range(300):  # the tail's task port takes in energy from the first head
        net.step()
        arm.robot.step(net.dt_s)
    assert abs(net.port_energy()[tail[0].name + ".task"]) > 1e-3
    with net.edit() as e:
        e.remove("h1_path", "h1_kbi", "h1_frame")
        second = head(2, -0.1)
        e.add(*second.modules[:3])
        e.links.extend(second.links[:3])
    new_link = f"h2_frame.base->{tail[0].name}.task"
    assert abs(net.link_energy()[new_link]) < 1e-12, "a new link holds nothing"
    primed = 0.5 * net.dt_s * float(tail[0].task.b @ tail[0].task.b)  # the wave in flight at the switch
    worst = 0.0
    for _ in range(300):
        net.step()
        arm.robot.step(net.dt_s)
        worst = min(worst, net.link_energy()[new_link])
    assert worst >= -primed - 1e-12  # it gives back at most what it was primed with
    assert worst < -0.1 * primed  # (and that store is really spent: the bound is tight)


def test_rate_divisor_updates_every_kth_tick():
    calls = []

    class Counting(Path):
        def update(self, t_s, dt_s):
            calls.append((round(t_s, 6), dt_s))
            super().update(t_s, dt_s)

    scene = beam_scene(1)
    kin, joints = arm_tail(scene.arms[0])
    path = Counting("p", PathConstants(B6), target=pin.SE3(scene.tool_world(0)), duration_s=1.0)
    path.rate_divisor = 4
    net = Network().build(
        [path, kin, joints],
        [("p.out", "puma_a_kin.task"), ("puma_a_kin.joint", "puma_a_joints.joint")],
    )
    net.run(12)
    assert [c[0] for c in calls] == [0.0, 0.004, 0.008]
    assert all(abs(c[1] - 0.004) < 1e-12 for c in calls)


def test_ideal_robot_refuses_nan():
    scene = beam_scene(1)
    r = scene.robots[0]
    from smart.robot import JointCommand

    with pytest.raises(ValueError, match="non-finite"):
        r.command(JointCommand(np.full(6, np.nan), r.q))
    assert isinstance(IdealRobot("x", r.model), IdealRobot)
    assert isinstance(Arm(r).name, str)
