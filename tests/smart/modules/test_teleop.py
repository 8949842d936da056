"""TELEOP: operator input becomes motion; the operator feels what the network resists."""

import numpy as np
import pytest
from scenes import beam_scene

from smart.chains import arm_tail
from smart.errors import ConstantsError
from smart.events import EventKind
from smart.modules import FrameChange, FrameChangeConstants, Kbi, KbiConstants, Teleop, TeleopConstants
from smart.network import Network

FULL_X = np.array([1.0, 0, 0, 0, 0, 0])


DEFAULT = TeleopConstants()


def _arm_network(constants: TeleopConstants = DEFAULT):
    """TELEOP → KBI → FRAME → ROBOT-KIN → ROBOT-JOINTS on an ideal PUMA 760."""
    scene = beam_scene(1)
    arm = scene.arms[0]
    kin, joints = arm_tail(arm)
    teleop = Teleop("op", constants)
    kbi = Kbi("kbi", KbiConstants(B_t=200.0, B_r=10.0, damping_t=200.0, damping_r=10.0))
    frame = FrameChange("frame", FrameChangeConstants(arm.X_W_B))
    net = Network().build(
        [teleop, kbi, frame, kin, joints],
        [
            ("op.out", "kbi.up"),
            ("kbi.down", "frame.world"),
            ("frame.base", f"{kin.name}.task"),
            (f"{kin.name}.joint", f"{joints.name}.joint"),
        ],
    )
    return net, teleop, scene


def _run(net, teleop, scene, seconds, axes):
    events = []
    for _ in range(round(seconds / net.dt_s)):
        if axes is not None:
            teleop.set_input(axes, net.t_s)
        events += net.step()
        scene.arms[0].robot.step(net.dt_s)
    return events


def test_full_input_moves_the_tool_at_the_configured_speed_after_the_rate_limit():
    net, teleop, scene = _arm_network()
    start, x0 = scene.tool_world(0).translation.copy(), teleop.X.translation.copy()
    _run(net, teleop, scene, 1.0, FULL_X)
    moved = scene.tool_world(0).translation - start
    # 0.1 m/s after a 0.2 s ramp at 0.5 m/s²: 0.09 m in the first second; the tool follows
    # behind the KBI's spring (tracking lag Z·v/K).
    assert teleop.X.translation[0] - x0[0] == pytest.approx(0.09, abs=1e-3)
    assert moved[0] == pytest.approx(0.09, abs=0.015)
    assert np.linalg.norm(moved[1:]) < 2e-3
    assert teleop.v_cmd[0] == pytest.approx(0.1)
    assert np.linalg.norm(teleop.feedback_W[:3]) < 100.0, "free motion: below the push that slows the hand"


def test_the_defaults_are_the_readme_s_speeds_rate_limits_dead_band_and_dead_man():
    """0.1 m/s and 0.3 rad/s at full input, reached at 0.5 m/s² and 1.5 rad/s², a 5 % dead-band,
    and no input for 0.5 s is a dead-man stop."""
    net, teleop, scene = _arm_network()
    turn = np.array([0, 0, 0, 0, 0, 1.0])
    _run(net, teleop, scene, 0.1, FULL_X + turn)
    np.testing.assert_allclose(teleop.v_cmd, [0.05, 0, 0, 0, 0, 0.15], atol=1e-9)  # 0.1 s into the ramps
    _run(net, teleop, scene, 0.1, FULL_X + turn)
    np.testing.assert_allclose(teleop.v_cmd, [0.1, 0, 0, 0, 0, 0.3], atol=1e-9)  # full speed at 0.2 s
    _run(net, teleop, scene, 0.3, FULL_X + turn)
    np.testing.assert_allclose(teleop.v_cmd, [0.1, 0, 0, 0, 0, 0.3], atol=1e-9)
    # the dead-band: 5 % of an axis is nothing, 6 % is 1/95 of full speed
    net, teleop, scene = _arm_network()
    _run(net, teleop, scene, 0.3, 0.05 * FULL_X)
    assert not teleop.v_cmd.any()
    _run(net, teleop, scene, 0.3, 0.06 * FULL_X)
    assert teleop.v_cmd[0] == pytest.approx(0.1 * 0.01 / 0.95)
    # the dead-man: the last input at t, the stop begins once 0.5 s have passed without one
    last = net.t_s
    events = _run(net, teleop, scene, 1.0, None)
    (deadman,) = [e for e in events if e.kind is EventKind.DEADMAN]
    assert deadman.t_s - last == pytest.approx(0.5, abs=1.5e-3)


def test_a_push_beyond_100_N_slows_the_operator_and_200_N_stops_them():
    teleop = Teleop("op")
    v = np.array([0.1, 0.0, 0.0])
    for push_N, speed in ((50.0, 0.1), (100.0, 0.1), (150.0, 0.05), (200.0, 0.0), (300.0, 0.0)):
        teleop.feedback_W = np.array([-push_N, 0, 0, 0, 0, 0])  # against the motion along +x
        np.testing.assert_allclose(teleop._yield(v, 0), [speed, 0, 0], atol=1e-12)
    for twist_Nm, rate in ((10.0, 0.3), (25.0, 0.15), (40.0, 0.0)):
        teleop.feedback_W = np.array([0, 0, 0, 0, 0, -twist_Nm])
        np.testing.assert_allclose(teleop._yield(np.array([0, 0, 0.3]), 1), [0, 0, rate], atol=1e-12)
    teleop.feedback_W = np.array([0, 500.0, 0, 0, 0, 0])  # across the motion: not felt as resistance
    np.testing.assert_allclose(teleop._yield(v, 0), v)


def test_input_inside_the_deadband_does_not_move_and_half_input_goes_at_a_fraction():
    net, teleop, scene = _arm_network(TeleopConstants(deadband=0.1))
    start = scene.tool_world(0).translation.copy()
    _run(net, teleop, scene, 0.5, 0.09 * FULL_X)
    assert np.linalg.norm(scene.tool_world(0).translation - start) < 1e-4
    _run(net, teleop, scene, 0.5, 0.55 * FULL_X)
    assert teleop.v_cmd[0] == pytest.approx(0.1 * (0.55 - 0.1) / 0.9)


def test_the_dead_man_rule_holds_when_input_stops():
    net, teleop, scene = _arm_network(TeleopConstants(deadman_s=0.3))
    _run(net, teleop, scene, 0.5, FULL_X)
    events = _run(net, teleop, scene, 0.8, None)  # no input at all from here
    assert [e.kind for e in events].count(EventKind.DEADMAN) == 1
    assert teleop.v_cmd[0] == 0.0
    before = scene.tool_world(0).translation.copy()
    _run(net, teleop, scene, 0.5, None)
    assert np.linalg.norm(scene.tool_world(0).translation - before) < 1e-4, "holding still"


def test_pushing_against_a_robot_that_cannot_move_stalls_and_the_operator_feels_it():
    net, teleop, scene = _arm_network()
    joints = next(m for m in net.modules.values() if m.KIND == "ROBOT-JOINTS")
    q = scene.arms[0].robot.measure().q
    for j, qj in enumerate(q):  # every joint stopped where it is
        joints.restrict(j, qj - 1e-4, qj + 1e-4)
    start = scene.tool_world(0).translation.copy()
    _run(net, teleop, scene, 2.0, FULL_X)
    assert np.linalg.norm(scene.tool_world(0).translation - start) < 3e-3, "the tool stays"
    x = teleop.X.translation.copy()
    _run(net, teleop, scene, 0.5, FULL_X)
    assert np.linalg.norm(teleop.X.translation - x) < 1e-3, "the operated point has stalled"
    # The operator feels the push that stalls the hand: 200 N by default (measured 205 N: what the
    # chain's spring holds beyond it while the hand comes to a stop).
    assert -212.0 < teleop.feedback_W[0] < -200.0
    assert np.all(np.isfinite(teleop.feedback_W))


def test_bad_input_is_a_fault_not_a_motion():
    net, teleop, _ = _arm_network()
    teleop.set_input(np.array([np.nan, 0, 0, 0, 0, 0]), 0.0)
    events = net.step()
    assert any(e.kind is EventKind.FAULT and "not 6 finite numbers" in e.message for e in events)
    with pytest.raises(ConstantsError, match="deadband must be in"):
        TeleopConstants(deadband=1.5)
