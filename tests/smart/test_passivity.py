"""Energy out never exceeds energy in plus the initial store: each module, and random networks."""

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st
from scenes import puma_model

from smart.modules import (
    DualKin,
    DualKinConstants,
    FrameChange,
    FrameChangeConstants,
    Hold,
    HoldConstants,
    Kbi,
    KbiConstants,
    RobotJoints,
    RobotJointsConstants,
    RobotKin,
    RobotKinConstants,
    Wall,
    WallConstants,
)
from smart.port import PortState
from smart.robot import IdealRobot
from smart.waves import task_impedance

DT = 1e-3
seeds = st.integers(min_value=0, max_value=2**32 - 1)
scales = st.floats(min_value=1e-3, max_value=1e3)


def _drive(module, rng, scale, ticks=200, after_update=None):
    """Feed random incoming waves; return the energy absorbed (J) and the throughput."""
    absorbed, through = 0.0, 0.0
    for k in range(ticks):
        for p in module.ports.values():
            p.a[:] = scale * rng.standard_normal(p.dim) * rng.uniform(0, 1)
        module.update(k * DT, DT)
        for p in module.ports.values():
            absorbed += 0.5 * (p.a @ p.a - p.b @ p.b) * DT
            through += 0.5 * (p.a @ p.a) * DT
        if after_update:
            after_update()
    return absorbed, through


def _random_pose(rng):
    return pin.SE3(pin.exp3(rng.uniform(-2, 2, 3)), rng.uniform(-2, 2, 3))


@settings(max_examples=40, deadline=None)
@given(seeds, scales)
def test_dual_kin_is_lossless(seed, scale):
    rng = np.random.default_rng(seed)
    c = DualKinConstants(
        g_n=_random_pose(rng),
        g_t=_random_pose(rng),
        g_p=_random_pose(rng),
        X_W_n=_random_pose(rng),
        X_W_t=_random_pose(rng),
    )
    dk = DualKin("d", c)
    dk.R_W_obj = _random_pose(rng).rotation
    absorbed, through = _drive(dk, rng, scale)
    assert abs(absorbed) <= 1e-9 * max(through, 1.0)


@settings(max_examples=25, deadline=None)
@given(seeds, scales)
def test_robot_kin_is_lossless_anywhere_in_the_workspace(seed, scale):
    rng = np.random.default_rng(seed)
    model = puma_model()
    robot = IdealRobot("r", model, rng.uniform(model.q_min, model.q_max))
    kin = RobotKin("k", robot, RobotKinConstants(tuple(rng.uniform(1, 200, 6))))

    def wander():
        robot.q = np.clip(robot.q + rng.normal(0, 0.05, 6), model.q_min, model.q_max)

    absorbed, through = _drive(kin, rng, scale, after_update=wander)
    assert abs(absorbed) <= 1e-9 * max(through, 1.0)


@settings(max_examples=25, deadline=None)
@given(seeds, scales)
def test_robot_joints_is_passive_whatever_the_robot_does(seed, scale):
    rng = np.random.default_rng(seed)
    model = puma_model()
    robot = IdealRobot("r", model, rng.uniform(model.q_min, model.q_max))
    joints = RobotJoints("j", robot, RobotJointsConstants(tuple(rng.uniform(1, 200, 6))))
    joints.init({"joint": PortState(robot.q.copy(), np.zeros(6), np.zeros(6))})

    def misbehave():  # the servo may do anything: follow, stall, overshoot, reverse
        robot.step(DT)
        choice = rng.integers(4)
        qd = [robot.qd, np.zeros(6), 3 * robot.qd, -robot.qd][choice]
        robot.io.qd[:] = qd

    absorbed, _ = _drive(joints, rng, scale, after_update=misbehave)
    assert absorbed >= -1e-12  # initial store is zero (started at rest)


@settings(max_examples=25, deadline=None)
@given(seeds, scales)
def test_kbi_stores_no_more_than_it_received(seed, scale):
    rng = np.random.default_rng(seed)
    kbi = Kbi("k", KbiConstants(force_max_N=rng.uniform(10, 500), torque_max_Nm=rng.uniform(5, 100)))
    absorbed, through = _drive(kbi, rng, scale, ticks=300)
    # Passive: absorbed ≥ stored (≥ 0).  The midpoint rule is exact between saturation changes.
    assert absorbed - kbi.stored_energy() >= -1e-6 * max(through, 1e-9)


@settings(max_examples=25, deadline=None)
@given(seeds, scales)
def test_wall_only_dissipates_and_stores(seed, scale):
    rng = np.random.default_rng(seed)
    wall = Wall(
        "w",
        WallConstants(
            point_m=(0, 0, 0),
            normal=tuple(rng.normal(size=3) + 0.1),
            stiffness_N_per_m=rng.uniform(1e3, 1e6),
        ),
    )
    absorbed, _ = _drive(wall, rng, scale)
    stored = 0.5 * wall.constants.stiffness_N_per_m * max(0.0, wall.penetration_m()) ** 2
    assert absorbed >= stored - 1e-12


@settings(max_examples=20, deadline=None)
@given(seeds, scales)
def test_frame_change_and_hold(seed, scale):
    rng = np.random.default_rng(seed)
    fc = FrameChange("f", FrameChangeConstants(_random_pose(rng)))
    absorbed, through = _drive(fc, rng, scale)
    assert abs(absorbed) <= 1e-9 * max(through, 1.0)
    hold = Hold("h", HoldConstants(tuple(task_impedance(200, 10))))
    hold.init({"out": PortState(_random_pose(rng), np.zeros(6), np.zeros(6))})
    absorbed, through = _drive(hold, rng, scale)
    assert abs(absorbed) <= 1e-9 * max(through, 1.0)  # a rigid stop returns what it gets


class Probe(Hold):
    """A test source: sends random waves into the network and keeps count of the energy."""

    KIND = "PROBE"
    PASSIVE = False

    def __init__(self, name, rng, scale):
        super().__init__(name, HoldConstants(tuple(task_impedance(200, 10))))
        self.rng, self.scale = rng, scale

    def init(self, states):
        self.pose = states["out"].x
        self.out.fwd.value = None

    def update(self, t_s, dt_s):
        self.out.b[:] = self.scale * self.rng.standard_normal(6) * self.rng.uniform(0, 1)


@settings(max_examples=25, deadline=None)
@given(
    seeds,
    scales,
    st.lists(st.sampled_from(["frame", "kbi"]), max_size=3),
    st.booleans(),
    st.integers(0, 5),
    st.integers(1, 3),
)
def test_random_networks_of_passive_modules_are_passive(seed, scale, middle, dual, delay, divisor):
    from smart.chains import Arm, arm_tail
    from smart.network import Network

    rng = np.random.default_rng(seed)
    model = puma_model()

    def arm(name):
        q = np.clip(
            np.array([0.1, -0.7, 0.1, 0.3, 0.8, 0.2]) + rng.normal(0, 0.2, 6),
            model.q_min,
            model.q_max,
        )
        return Arm(IdealRobot(name, model, q), _random_pose(rng))

    probe = Probe("probe", rng, scale)
    modules, links, up = [probe], [], "probe.out"
    for i, kind in enumerate(middle):
        m = FrameChange(f"f{i}", FrameChangeConstants(_random_pose(rng))) if kind == "frame" else Kbi(f"k{i}")
        modules.append(m)
        links.append((up, f"{m.name}.{'world' if kind == 'frame' else 'up'}", delay, delay))
        up = f"{m.name}.{'base' if kind == 'frame' else 'down'}"
    arms = [arm("r0"), arm("r1")] if dual else [arm("r0")]
    tails = [arm_tail(a) for a in arms]
    if dual:
        dk = DualKin(
            "dual",
            DualKinConstants(
                g_n=_random_pose(rng),
                g_t=_random_pose(rng),
                X_W_n=arms[0].X_W_B,
                X_W_t=arms[1].X_W_B,
            ),
        )
        modules.append(dk)
        links += [(up, "dual.p", delay, 0), ("dual.n", "r0_kin.task"), ("dual.t", "r1_kin.task")]
    else:
        links.append((up, "r0_kin.task", 0, delay))
    for kin, joints in tails:
        kin.rate_divisor = divisor
        modules += [kin, joints]
        links.append((kin.name + ".joint", joints.name + ".joint"))
    from smart.links import LinkSpec

    net = Network().build(modules, [LinkSpec(*link) for link in links])
    for _ in range(300):
        net.step()
        for a in arms:
            a.robot.step(DT)
    energy = net.module_energy()
    into_network = -energy["probe"]
    assert into_network >= -1e-9  # what came back never exceeds what went in (E0 = 0 at rest)
    for name, e in energy.items():
        m = net.module(name)
        # A KBI fed a reference anchors its spring to that pose (drift correction), so it is
        # passive only without one, as its docstring says; the network as a whole still is.
        follows_reference = isinstance(m, Kbi) and m.up.fwd.value is not None
        if m.PASSIVE and not follows_reference:
            assert e >= -1e-9, f"{name} returned {-e} J more than it received"
    for name, e in net.link_energy().items():
        assert e >= -1e-9, f"link {name} holds negative energy {e}"
