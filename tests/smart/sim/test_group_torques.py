"""The torques of a part's holders found together: whatever the drives that fall short do,
the closed chain's own dynamics (solved here from the torques, independently of how they were
found) squeeze the part with nothing, and the servos' torques are changed as little as that
needs (in each arm's inverse mass metric)."""

import numpy as np
import pytest

from smart.cells import sandia
from smart.geometry.frames import skew
from smart.geometry.grasp_matrix import internal_wrench
from smart.geometry.kinematics import RobotModel
from smart.gravity import G_W
from smart.sim.group_torques import HolderDynamics, JointDrive, Packed, PartDynamics, group_torques

DT_S = 1e-3
MASS_KG = 20.0
Q = {"puma_a": [0.02, -0.87, 0.06, 0.01, 0.8, -0.03], "puma_b": [0.3, -0.7, 0.2, -0.4, 0.6, 0.5]}


def _pair(v_c=(0.05, 0.11, 0.13), omega=(0.02, -0.01, 0.14)):
    """Two PUMA 760s of the Sandia cell at ``Q``, holding a 20 kg box between their tools that
    moves at ``v_c`` and turns at ``omega`` (their joint speeds follow from it)."""
    cell = sandia()
    models = {p.name: (RobotModel(p.robot.urdf, p.robot.tool_frame, p.name), p.X_W_B) for p in cell.robots}
    tools = []
    for name, q in Q.items():
        m, X = models[name]
        m.model.gravity.linear = X.rotation.T @ G_W
        tools.append(X.act(m.fk(np.array(q)).translation))
    c_W = np.mean(tools, axis=0)
    size = (np.linalg.norm(tools[1] - tools[0]), 0.1, 0.1)
    I_W = (
        MASS_KG
        / 12
        * np.diag([size[1] ** 2 + size[2] ** 2, size[0] ** 2 + size[2] ** 2, size[0] ** 2 + size[1] ** 2])
    )
    w = np.array(omega)
    part = PartDynamics(MASS_KG, I_W, c_W, w)
    holders = []
    for (name, q), p_W in zip(Q.items(), tools, strict=True):
        m, X = models[name]
        R = X.rotation
        q = np.array(q)
        J_B = m.jacobian(q)
        twist_B = np.concatenate([R.T @ (np.array(v_c) + np.cross(w, p_W - c_W)), R.T @ w])
        qd = np.linalg.solve(J_B, twist_B)
        M, h, J_B, drift_B, _ = m.tool_dynamics(q, qd)
        J_W = np.vstack([R @ J_B[:3], R @ J_B[3:]])
        drift_W = np.concatenate([R @ drift_B[:3], R @ drift_B[3:]])
        tau = h + np.array([3.0, -40.0, 25.0, 1.5, -2.0, 0.7])  # a servo's, squeezing
        drive = np.full(6, JointDrive.SERVO)
        holders.append(HolderDynamics(M, h, J_W, drift_W, p_W, qd, tau, drive, m.effort.copy()))
    return holders, part


def _with(h: HolderDynamics, **changes) -> HolderDynamics:
    return HolderDynamics(**{**vars(h), **changes})


def _forward(holders, part, taus, braked=None):
    """The closed chain's dynamics from the torques: each arm's acceleration, the part's and
    the wrenches at the grasps (k×6, on the part); a braked joint (``braked``: holder → joints)
    gets whatever torque stops it within the step."""
    stops = [(i, j) for i, joints in (braked or {}).items() for j in joints]
    k, ns = len(holders), [len(h.tau_Nm) for h in holders]
    N = sum(ns)
    offs = np.concatenate([[0], np.cumsum(ns)])
    X, W, B = N, N + 6, N + 6 + 6 * k  # where the part's acceleration, the wrenches, the brakes are
    size = B + len(stops)
    A, b = np.zeros((size, size)), np.zeros(size)
    w = part.omega_W
    for i, (h, tau) in enumerate(zip(holders, taus, strict=True)):
        arm, wr = slice(offs[i], offs[i + 1]), slice(W + 6 * i, W + 6 * i + 6)
        A[arm, arm] = h.M  # M q̈ + h + Jᵀ W = τ (+ a brake's torque)
        A[arm, wr] = h.J_W.T
        b[arm] = tau - h.h_Nm
        kin = N + 6 * i  # J q̈ + drift = [a_c + α × r + ω × (ω × r); α]
        r = h.p_W - part.c_W
        A[kin : kin + 6, arm] = h.J_W
        A[kin : kin + 3, X : X + 3] = -np.eye(3)
        A[kin : kin + 3, X + 3 : X + 6] = skew(r)
        A[kin + 3 : kin + 6, X + 3 : X + 6] = -np.eye(3)
        b[kin : kin + 6] = -h.drift_W
        b[kin : kin + 3] += np.cross(w, np.cross(w, r))
    body = N + 6 * k  # m a_c = Σ f + m g; I α + ω × I ω = Σ (m_i + r_i × f_i)
    A[body : body + 3, X : X + 3] = part.mass_kg * np.eye(3)
    A[body + 3 : body + 6, X + 3 : X + 6] = part.I_W
    b[body : body + 3] = part.mass_kg * G_W
    b[body + 3 : body + 6] = -np.cross(w, part.I_W @ w)
    for i, h in enumerate(holders):
        wr = W + 6 * i
        A[body : body + 3, wr : wr + 3] -= np.eye(3)
        A[body + 3 : body + 6, wr + 3 : wr + 6] -= np.eye(3)
        A[body + 3 : body + 6, wr : wr + 3] -= skew(h.p_W - part.c_W)
    for s, (i, j) in enumerate(stops):  # the brake's torque, and the joint at rest after the step
        A[offs[i] + j, B + s] = -1.0
        A[B + s, offs[i] + j] = 1.0
        b[B + s] = -holders[i].qd[j] / DT_S
    z = np.linalg.solve(A, b)
    qdd = [z[offs[i] : offs[i + 1]] for i in range(k)]
    return qdd, z[X : X + 6], z[W:B].reshape(k, 6)


def _squeeze_N(holders, part, taus, braked=None) -> float:
    _, _, W = _forward(holders, part, taus, braked)
    return float(np.abs(internal_wrench(np.array([h.p_W for h in holders]), W)[:, :3]).max())


def _cost(holders, taus) -> float:
    return sum(
        float((t - h.tau_Nm) @ np.linalg.solve(h.M, t - h.tau_Nm)) for h, t in zip(holders, taus, strict=True)
    )


def test_the_servos_alone_squeeze_the_part():
    holders, part = _pair()
    assert _squeeze_N(holders, part, [h.tau_Nm for h in holders]) > 20.0


def test_a_drive_at_its_limit_keeps_its_torque_and_the_group_squeezes_nothing():
    holders, part = _pair()
    a = holders[0]
    tau = a.tau_Nm.copy()
    tau[1] = a.h_Nm[1] + 272.0  # the shoulder gives 272 N·m less than it needs to hold
    drive = a.drive.copy()
    drive[1] = JointDrive.AT_LIMIT
    holders[0] = _with(a, tau_Nm=tau, drive=drive)
    taus = group_torques(holders, part, DT_S)
    assert taus[0][1] == tau[1]
    assert _squeeze_N(holders, part, taus) < 1e-6
    qdd, _, _ = _forward(holders, part, taus)
    assert abs(qdd[0][1]) > 1.0, "the shoulder's missing torque goes into the group's motion"


def test_torques_that_squeeze_nothing_are_left_as_they_are():
    holders, part = _pair()
    once = group_torques(holders, part, DT_S)
    assert _squeeze_N(holders, part, once) < 1e-6
    again = group_torques([_with(h, tau_Nm=t) for h, t in zip(holders, once, strict=True)], part, DT_S)
    for t1, t2 in zip(once, again, strict=True):
        np.testing.assert_allclose(t2, t1, atol=1e-8)


def test_the_servos_torques_change_least_in_each_arms_inverse_mass_metric():
    holders, part = _pair()
    best = group_torques(holders, part, DT_S)
    rng = np.random.default_rng(7)
    for _ in range(5):  # other torques that squeeze nothing: the same found for other servos
        others = [_with(h, tau_Nm=h.tau_Nm + rng.normal(0.0, 5.0, 6)) for h in holders]
        other = group_torques(others, part, DT_S)
        assert _squeeze_N(holders, part, other) < 1e-6
        assert _cost(holders, best) < _cost(holders, other)


def _braked(holders, j=1):
    a = holders[0]
    drive = a.drive.copy()
    drive[j] = JointDrive.BRAKED
    return [_with(a, drive=drive), *holders[1:]]


def test_a_braked_joint_stops_within_the_step_and_the_group_squeezes_nothing():
    holders, part = _pair(v_c=(0.0005, 0.0011, 0.0013), omega=(0.0002, -0.0001, 0.0014))  # slow
    holders = _braked(holders)
    a = holders[0]
    taus = group_torques(holders, part, DT_S)
    assert taus[0][1] == a.tau_Nm[1], "a braked joint's torque is its brake's, not its drive's"
    assert _squeeze_N(holders, part, taus, braked={0: [1]}) < 1e-6
    qdd, _, _ = _forward(holders, part, taus, braked={0: [1]})
    assert abs(a.qd[1]) > 1e-4 and qdd[0][1] == pytest.approx(-a.qd[1] / DT_S)


def test_a_brake_that_cannot_stop_its_joint_within_the_step_slips_at_its_holding_torque():
    holders, part = _pair()  # the shoulder at 0.1 rad/s: stopping it in a step takes far more
    holders = _braked(holders)
    a = holders[0]
    taus = group_torques(holders, part, DT_S)
    assert taus[0][1] == a.tau_Nm[1]
    slipping = a.tau_Nm[1] - np.sign(a.qd[1]) * a.cap_Nm[1]  # the brake's torque against the motion
    with_brake = [taus[0].copy(), taus[1]]
    with_brake[0][1] = slipping
    assert _squeeze_N(holders, part, with_brake) < 1e-6
    qdd, _, _ = _forward(holders, part, with_brake)
    assert qdd[0][1] * a.qd[1] < 0.0, "the brake slows its joint"


def _short_shoulder_and_weak_elbow():
    """puma_a's shoulder at its limit, 272 N·m short of holding, and puma_b's elbow able to
    give only half what the group would then ask of it: one joint to hold at its limit."""
    holders, part = _pair()
    a, b = holders
    tau = a.tau_Nm.copy()
    tau[1] = a.h_Nm[1] + 272.0
    drive = a.drive.copy()
    drive[1] = JointDrive.AT_LIMIT
    free = group_torques([_with(a, tau_Nm=tau, drive=drive), b], part, DT_S)
    cap = b.cap_Nm.copy()
    cap[2] = 0.5 * abs(free[1][2])
    return [_with(a, tau_Nm=tau, drive=drive), _with(b, cap_Nm=cap)], part, cap


def test_a_servo_torque_beyond_its_drive_is_held_at_its_limit():
    holders, part, cap = _short_shoulder_and_weak_elbow()
    taus = group_torques(holders, part, DT_S)
    assert abs(taus[1][2]) == pytest.approx(cap[2])
    assert all((np.abs(t) <= h.cap_Nm + 1e-9).all() for h, t in zip(holders, taus, strict=True))
    assert _squeeze_N(holders, part, taus) < 1e-6


def test_no_finite_answer_is_none():
    holders, part = _pair()
    holders[1] = _with(holders[1], M=np.full((6, 6), np.nan))
    assert group_torques(holders, part, DT_S) is None


def test_constraints_no_motion_of_the_chain_meets_give_none():
    """Every joint at its limit with the servos' squeezing torques: no motion of the closed
    chain gives those torques and squeezes nothing, so there is no answer (not a least-squares
    one that squeezes)."""
    holders, part = _pair()
    holders = [_with(h, drive=np.full(6, JointDrive.AT_LIMIT)) for h in holders]
    assert group_torques(holders, part, DT_S) is None


def test_a_limit_search_that_runs_out_of_rounds_gives_none_not_its_last_try():
    holders, part, cap = _short_shoulder_and_weak_elbow()  # two solves needed
    assert group_torques(holders, part, DT_S, rounds=1) is None
    taus = group_torques(holders, part, DT_S, rounds=2)
    assert abs(taus[1][2]) == pytest.approx(cap[2])


def test_a_brake_its_group_cannot_follow_slips_at_the_largest_share_the_group_can():
    """puma_b's drives at a twentieth of their torque cannot follow puma_a's shoulder brake
    stopping it at its full holding torque: the brake slips at the largest share they can
    follow, to within the bisection's step, and the group's torques keep every drive within
    its limit."""
    from smart.sim.group_drive import BRAKE_SEARCH_STEPS, braking_caps, gentlest_share

    holders, part = _pair()
    holders = _braked(holders)
    holders[1] = _with(holders[1], cap_Nm=0.05 * holders[1].cap_Nm)
    assert group_torques(holders, part, DT_S) is None, "the full brake outruns puma_b"
    packed = Packed.of(holders)
    share, found = gentlest_share(packed, part, DT_S)
    taus = packed.split(found)
    step = 2.0**-BRAKE_SEARCH_STEPS
    assert 0.1 < share < 0.9
    assert packed.torques(part, DT_S, cap=braking_caps(packed, share)) is not None
    assert packed.torques(part, DT_S, cap=braking_caps(packed, share + step)) is None
    assert (np.abs(taus[1]) <= holders[1].cap_Nm * (1 + 1e-9)).all()
    with_brake = [taus[0].copy(), taus[1]]
    a = holders[0]
    with_brake[0][1] = a.tau_Nm[1] - np.sign(a.qd[1]) * share * a.cap_Nm[1]
    assert _squeeze_N(holders, part, with_brake) < 1e-6


def test_constraint_rows_that_repeat_those_before_them_are_kept_once():
    """Two braked joints whose stops say the same thing as a third row: the repeated row is
    dropped."""
    from smart.kernels.group_torques import independent_rows

    C = np.array([[1.0, 2.0, 0.0], [0.0, 1.0, 1.0], [1.0, 3.0, 1.0], [2.0, 4.0, 0.0 + 1e-15]])
    assert independent_rows(C).tolist() == [0, 1]
    assert independent_rows(np.eye(3)).tolist() == [0, 1, 2]
