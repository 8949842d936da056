"""Closed loops with ideal robots: reaching, coordinated carrying, limits, delay, switching."""

import numpy as np
import pinocchio as pin
import pytest
from scenes import beam_scene, rotz

from smart.chains import arm_tail, autonomous, coordinated
from smart.events import EventKind
from smart.geometry.kinematics import RobotModel, pose_error
from smart.links import LinkSpec
from smart.modules import (
    DualKin,
    DualKinConstants,
    Kbi,
    KbiConstants,
    Path,
    PathConstants,
    RawDelay,
    RawDelayConstants,
    Wall,
    WallConstants,
)
from smart.network import Network
from smart.robots import puma760
from smart.trajectory import OffsetTrajectory, PoseTrajectory
from smart.waves import task_impedance

B6 = tuple(task_impedance(200, 10))


def _run(net, scene, ticks, each=None):
    events = []
    for k in range(ticks):
        events += net.step()
        scene.step_robots(net.dt_s)
        if each:
            each(k)
    return events


def test_single_arm_reaches_a_pose_within_1mm_and_a_tenth_of_a_degree():
    scene = beam_scene(1)
    X0 = scene.tool_world(0)
    target = pin.SE3(rotz(0.4) @ X0.rotation, X0.translation + np.array([0.15, 0.25, -0.2]))
    kin, joints = arm_tail(scene.arms[0])
    path = Path("path", PathConstants(B6), target=target, duration_s=2.0)
    kbi = Kbi("kbi")
    net = Network().build(
        [path, kbi, kin, joints],
        [
            ("path.out", "kbi.up"),
            ("kbi.down", "puma_a_kin.task"),
            ("puma_a_kin.joint", "puma_a_joints.joint"),
        ],
    )
    events = _run(net, scene, 3000)
    err = pose_error(target, scene.tool_world(0))
    assert np.linalg.norm(err[:3]) < 1e-3
    assert np.degrees(np.linalg.norm(err[3:])) < 0.1
    assert [e.kind for e in events] == [EventKind.MOTION_DONE]


def _carry(n_arms):
    scene = beam_scene(n_arms)
    target = pin.SE3(rotz(np.radians(30)), scene.X_W_obj.translation + np.array([0.0, 0.3, 0.4]))
    net = Network()
    e = net.edit()
    coordinated("beam", scene.arms, scene.grasps, target_W=target, duration_s=3.0).add_to(e)
    e.commit()
    rel0 = [scene.grasps[0].inverse() * g for g in scene.grasps]
    worst = [0.0]

    def check(k):
        X0 = scene.tool_world(0)
        for j in range(1, n_arms):
            rel = rel0[j].inverse() * (X0.inverse() * scene.tool_world(j))
            worst[0] = max(worst[0], np.linalg.norm(rel.translation))

    _run(net, scene, 4000, check)
    X_obj = scene.tool_world(0) * scene.grasps[0].inverse()
    return worst[0], pose_error(target, X_obj), net


@pytest.mark.parametrize("n_arms", [2, 3])
def test_coordinated_carry_keeps_grasps_rigid_within_1mm(n_arms):
    worst, err, net = _carry(n_arms)
    assert worst < 1e-3, f"grasp points moved {worst * 1e3:.3f} mm relative to each other"
    assert np.linalg.norm(err[:3]) < 1e-3 and np.degrees(np.linalg.norm(err[3:])) < 0.1
    assert sum(1 for m in net.modules.values() if m.KIND == "DUAL-KIN") == n_arms - 1


def test_joint_limit_stops_the_object_along_that_joint_and_raises_events():
    scene = beam_scene(2)
    blocked = scene.robots[0]
    model = RobotModel.from_spec(puma760())
    model.q_max[0] = blocked.q[0] + 0.05  # j1 can turn only 0.05 rad further
    blocked.model = model
    F_max = 100.0
    target = pin.SE3(np.eye(3), scene.X_W_obj.translation + np.array([0.0, 0.3, 0.0]))
    net = Network()
    e = net.edit()
    coordinated(
        "beam",
        scene.arms,
        scene.grasps,
        target_W=target,
        duration_s=3.0,
        kbi=KbiConstants(force_max_N=F_max, torque_max_Nm=40.0),
    ).add_to(e)
    e.commit()
    kbi = net.module("beam_kbi")
    rel0 = scene.grasps[0].inverse() * scene.grasps[1]
    log = {"rel": 0.0, "F": 0.0, "y_at_limit": None, "y_end": None}

    def check(k):
        rel = rel0.inverse() * (scene.tool_world(0).inverse() * scene.tool_world(1))
        log["rel"] = max(log["rel"], np.linalg.norm(rel.translation))
        log["F"] = max(log["F"], np.abs(kbi.spring_force[:3]).max())
        assert blocked.q[0] <= model.q_max[0] + 1e-12

    events = []
    for k in range(5000):
        new = net.step()
        events += new
        scene.step_robots(net.dt_s)
        check(k)
        if any(ev.kind is EventKind.JOINT_LIMIT for ev in new):
            log["y_at_limit"] = scene.tool_world(0).translation[1]
    log["y_end"] = scene.tool_world(0).translation[1]
    kinds = [ev.kind for ev in events]
    assert EventKind.JOINT_LIMIT in kinds and EventKind.FORCE_SATURATED in kinds
    limit_event = next(ev for ev in events if ev.kind is EventKind.JOINT_LIMIT)
    assert limit_event.source == "puma_a_joints" and "j1" in limit_event.message
    # The blocked arm's grasp no longer moves along what j1 provides (sideways): a few mm of
    # give behind the network's round trip (F_max·T/2Z), against the 300 mm commanded ...
    assert abs(log["y_end"] - log["y_at_limit"]) < 5e-3
    # ... the grasps stay rigid, and the spring saturates at its limit, no more.
    assert log["rel"] < 2e-3, f"grasps moved {log['rel'] * 1e3:.2f} mm apart"
    assert abs(log["F"] - F_max) < 1e-9


def _pressed_on_wall(raw: bool, seconds: float = 10.0):
    """Two arms press a beam onto a 10 kN/m table behind a 100 ms command link."""
    scene = beam_scene(2)
    shared = pin.SE3(np.eye(3), np.array([0.225, 0.0, -0.03]))
    bottom = pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.06]))
    target = pin.SE3(np.eye(3), scene.X_W_obj.translation + np.array([0.0, 0.0, -0.1]))
    mods = [
        Path("path", PathConstants(B6), target=target, duration_s=1.0),
        Kbi("kbi", KbiConstants(force_max_N=150.0, torque_max_Nm=50.0)),
        DualKin("dual1", DualKinConstants(g_n=scene.grasps[0], g_t=shared, X_W_n=scene.arms[0].X_W_B)),
        DualKin(
            "dual2",
            DualKinConstants(g_p=shared, g_n=scene.grasps[1], g_t=bottom, X_W_n=scene.arms[1].X_W_B),
        ),
        Wall(
            "table",
            WallConstants(
                point_m=(0, 0, 0.75),
                normal=(0, 0, 1),
                stiffness_N_per_m=1e4,
                damping_Ns_per_m=100.0,
                drift_gain_per_s=1.0,
            ),
        ),
    ]
    for tail in (arm_tail(scene.arms[0]), arm_tail(scene.arms[1])):
        mods += list(tail)
    links = [LinkSpec("path.out", "kbi.up")]
    if raw:
        mods.append(RawDelay("raw", RawDelayConstants(100)))
        links += [LinkSpec("kbi.down", "raw.up"), LinkSpec("raw.down", "dual1.p")]
    else:
        links.append(LinkSpec("kbi.down", "dual1.p", 100, 100))
    links += [
        LinkSpec(*pair)
        for pair in [
            ("dual1.n", "puma_a_kin.task"),
            ("dual1.t", "dual2.p"),
            ("dual2.n", "puma_b_kin.task"),
            ("dual2.t", "table.contact"),
            ("puma_a_kin.joint", "puma_a_joints.joint"),
            ("puma_b_kin.joint", "puma_b_joints.joint"),
        ]
    ]
    net = Network().build(mods, links)
    z = []
    _run(
        net,
        scene,
        int(seconds * 1000),
        lambda k: z.append((scene.tool_world(0) * scene.grasps[0].inverse()).translation[2] - 0.06),
    )
    return np.array(z), scene


@pytest.mark.slow
def test_delayed_wave_loop_settles_where_the_raw_loop_keeps_oscillating():
    z_wave, scene_w = _pressed_on_wall(raw=False)
    z_raw, scene_r = _pressed_on_wall(raw=True)
    last_w = z_wave[-1000:]
    # Waves: bounded, settled against the table (15 mm in at the 150 N spring limit).
    assert np.all(np.abs(z_wave - 0.75) < 0.06)
    assert np.ptp(last_w) < 0.5e-3, f"wave loop still moves {np.ptp(last_w) * 1e3:.2f} mm"
    assert abs(last_w.mean() - (0.75 - 150.0 / 1e4)) < 3e-3
    assert max(np.abs(r.qd).max() for r in scene_w.robots) < 1e-3

    # Raw velocity forward, force back, same delay: it never settles.  Its bursts are chaotic
    # (their sizes change with the last bits of the start), so what is asserted is what they
    # share: the motion's mean square over the last 5 s is no less than a quarter of the first
    # 5 s's (it does not decay; the wave loop's falls a thousandfold), and no second of the
    # last five is still (each moves over 20 times the wave loop's settled 0.5 mm).
    def halves(z):
        seconds = (z - z.mean()).reshape(-1, 1000)
        ms = (seconds - seconds.mean(axis=1, keepdims=True)) ** 2
        return ms[:5].mean(), ms[5:].mean(), np.ptp(seconds[5:], axis=1)

    first_r, later_r, each_r = halves(z_raw)
    first_w, later_w, _ = halves(z_wave)
    assert later_w < 1e-3 * first_w
    assert later_r >= 0.25 * first_r, f"raw loop decays: {np.sqrt(first_r / later_r):.1f}× in amplitude"
    assert each_r.min() > 10e-3, f"raw loop nearly still for a second: {each_r.min() * 1e3:.1f} mm"
    assert all(np.all(np.isfinite(r.q)) for r in scene_r.robots)


def _switching(switch: bool):
    scene = beam_scene(2)
    traj = PoseTrajectory(
        scene.X_W_obj,
        pin.SE3(rotz(np.radians(30)), scene.X_W_obj.translation + [0.0, 0.3, 0.4]),
        3.0,
    )
    tails = [arm_tail(a) for a in scene.arms]
    net = Network()
    e = net.edit()
    for arm, g, tail in zip(scene.arms, scene.grasps, tails, strict=True):
        autonomous(arm, trajectory=OffsetTrajectory(traj, g), tail=tail).add_to(e)
    e.commit()
    qd = []
    for k in range(3000):
        if switch and k == 1000:  # join the two chains through DUAL-KIN while moving
            with net.edit() as e:
                for arm in scene.arms:
                    e.remove(f"{arm.name}_path", f"{arm.name}_kbi", f"{arm.name}_frame")
                group = coordinated("beam", scene.arms, scene.grasps, trajectory=traj, tails=tails)
                e.add(*group.modules[:3])
                e.links.extend(link for link in group.links if not link.down.endswith("kin.joint"))
        if switch and k == 2000:  # and split them again
            with net.edit() as e:
                e.remove("beam_path", "beam_kbi", "beam_dual1")
                for arm, g, tail in zip(scene.arms, scene.grasps, tails, strict=True):
                    chain = autonomous(arm, trajectory=OffsetTrajectory(traj, g), tail=tail)
                    e.add(*chain.modules[:3])
                    e.links.extend(chain.links[:3])
        net.step()
        scene.step_robots(net.dt_s)
        qd.append(np.concatenate([joints.qd_cmd for _, joints in tails]))
    return np.array(qd), net


@pytest.mark.slow
def test_joining_and_splitting_while_moving_is_bumpless():
    base, _ = _switching(False)
    sw, net = _switching(True)
    assert "beam_dual1" not in net.modules and "puma_a_kbi" in net.modules
    for k in (1000, 2000):
        jump = np.abs(sw[k] - sw[k - 1]).max()
        neighbour = np.abs(np.diff(base[k - 50 : k + 50], axis=0)).max()
        assert jump <= neighbour + 1e-6, f"switch at tick {k}: {jump:.2e} rad/s vs {neighbour:.2e}"
