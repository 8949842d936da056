"""Scattering operators: the reference vectors, norms, orthogonality, centroid form, series."""

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
from scenes import puma_model

from smart.geometry.kinematics import RobotModel
from smart.modules import FrameChange, FrameChangeConstants
from smart.robots import par_gantry
from smart.scattering import (
    normalized_jacobian,
    rigid_junction,
    rigid_junction_general,
    robot_kin_scattering,
)
from smart.waves import task_impedance

SHARED = Path(__file__).resolve().parents[3] / "shared" / "vectors" / "scattering.json"
VECTORS = Path(__file__).resolve().parent / "vectors" / "scattering.json"  # a copy of SHARED


def _vectors() -> dict:
    """The reference vectors, from the copy kept with the tests (so the check always runs,
    never skips); where the shared folder is beside the checkout, the copy must equal it."""
    vectors = json.loads(VECTORS.read_text())
    if SHARED.exists():
        assert json.loads(SHARED.read_text()) == vectors, f"{VECTORS} differs from {SHARED}: copy it again"
    return vectors


def test_dual_kin_matches_reference_vectors():
    cases = _vectors()["dual_kin"]["cases"]
    assert len(cases) >= 3
    for c in cases:
        S = rigid_junction(np.array(c["points_world_m"]), c["B_t"], c["B_r"])
        np.testing.assert_allclose(S @ np.concatenate(c["a"]), np.concatenate(c["b"]), atol=1e-9)


def test_robot_kin_matches_reference_vectors():
    cases = _vectors()["robot_kin"]["cases"]
    shapes = set()
    for c in cases:
        J = np.array(c["J"])
        shapes.add(J.shape)
        Jn = normalized_jacobian(J, task_impedance(c["B_t"], c["B_r"]), np.array(c["B_joint"]))
        S = robot_kin_scattering(Jn)
        b = S @ np.concatenate([c["a_task"], c["a_joint"]])
        np.testing.assert_allclose(b, np.concatenate([c["b_task"], c["b_joint"]]), atol=1e-9)
    assert len(shapes) >= 2  # square and non-square Jacobians are both covered


def _assert_orthogonal(S: np.ndarray) -> None:
    np.testing.assert_allclose(S.T @ S, np.eye(len(S)), atol=1e-9)
    assert np.linalg.norm(S, 2) <= 1 + 1e-9


def test_dual_kin_is_orthogonal_and_centroid_form_equals_general():
    rng = np.random.default_rng(1)
    for _ in range(20):
        pts = rng.uniform(-1.5, 1.5, (3, 3))
        S = rigid_junction(pts, 200.0, 10.0)
        _assert_orthogonal(S)
        np.testing.assert_allclose(S, rigid_junction_general(pts, 200.0, 10.0), atol=1e-9)
        np.testing.assert_allclose(S, S.T, atol=1e-9)  # symmetric: a reflection


def test_an_absorbing_junction_passes_rigid_motions_as_before_and_damps_the_squeeze():
    """With ``internal_absorption`` α, a wave that is a rigid motion comes back as from the
    lossless junction; the internal part (a squeeze) comes back scaled by α − 1 instead of −1:
    passive (norm 1), and no longer lossless."""
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1.5, 1.5, (3, 3))
    S0 = rigid_junction(pts, 200.0, 10.0)
    P = 0.5 * (S0 + np.eye(18))  # the rigid motions
    for alpha in (0.3, 1.0):
        S = rigid_junction(pts, 200.0, 10.0, internal_absorption=alpha)
        rigid, internal = P @ rng.normal(size=18), (np.eye(18) - P) @ rng.normal(size=18)
        np.testing.assert_allclose(S @ rigid, S0 @ rigid, atol=1e-12)
        np.testing.assert_allclose(S @ internal, (alpha - 1.0) * internal, atol=1e-12)
        assert np.linalg.norm(S, 2) <= 1.0 + 1e-12
        a = rigid + internal
        assert np.linalg.norm(S @ a) < np.linalg.norm(a), "the squeeze's energy is taken"


def _series(pts_a: np.ndarray, pts_b: np.ndarray) -> np.ndarray:
    """Two 3-port junctions, A's t joined to B's p with no delay, as one 4-port operator."""
    Sa = rigid_junction(pts_a, 200.0, 10.0)
    Sb = rigid_junction(pts_b, 200.0, 10.0)
    # Waves: A ports (p, n, t), B ports (p, n, t); internal a_At = b_Bp, a_Bp = b_At.
    ext_a, ext_b, tA, pB = [0, 1], [1, 2], slice(12, 18), slice(0, 6)

    def blk(i):
        return slice(6 * i, 6 * i + 6)

    # Solve b_At = Sa[t,·] a_A, b_Bp = Sb[p,·] a_B with a_At = b_Bp, a_Bp = b_At.
    n_ext = 4 * 6
    S = np.zeros((n_ext, n_ext))
    M = np.block([[np.eye(6), -Sa[tA, tA]], [-Sb[pB, pB], np.eye(6)]])
    for col in range(n_ext):
        a = np.zeros(n_ext)
        a[col] = 1.0
        aA = {0: a[0:6], 1: a[6:12]}
        aB = {1: a[12:18], 2: a[18:24]}
        rhs = np.concatenate(
            [
                sum(Sa[tA, blk(i)] @ aA[i] for i in ext_a),
                sum(Sb[pB, blk(i)] @ aB[i] for i in ext_b),
            ]
        )
        x = np.linalg.solve(M, rhs)  # x = [b_At (= a_Bp), b_Bp (= a_At)]
        full_a = np.concatenate([aA[0], aA[1], x[6:]])
        full_b = np.concatenate([x[:6], aB[1], aB[2]])
        bA, bB = Sa @ full_a, Sb @ full_b
        S[:, col] = np.concatenate([bA[0:6], bA[6:12], bB[6:12], bB[12:18]])
    return S


def test_three_robots_in_series_are_lossless_and_one_rigid_body():
    rng = np.random.default_rng(2)
    for _ in range(10):
        p, n1, n2, n3, s = rng.uniform(-1, 1, (5, 3))
        S = _series(np.array([p, n1, s]), np.array([s, n2, n3]))
        _assert_orthogonal(S)
        # The same as one rigid 4-port body through p, n1, n2, n3.
        np.testing.assert_allclose(S, rigid_junction(np.array([p, n1, n2, n3]), 200.0, 10.0), atol=1e-9)


def _kin_S(model: RobotModel, q: np.ndarray) -> np.ndarray:
    J = model.jacobian(q)
    Bj = np.maximum(np.einsum("ij,i,ij->j", J, task_impedance(200, 10), J), 1.0)
    return robot_kin_scattering(normalized_jacobian(J, task_impedance(200, 10), Bj))


def test_robot_kin_orthogonal_for_regular_singular_and_four_axis_arms():
    puma = puma_model()
    q = puma.model.lowerPositionLimit * 0 + np.array([0.1, -0.7, 0.1, 0.3, 0.8, 0.2])
    _assert_orthogonal(_kin_S(puma, q))
    q_sing = q.copy()
    q_sing[4] = 0.0  # wrist singularity: j4 and j6 aligned
    assert np.linalg.matrix_rank(puma.jacobian(q_sing), tol=1e-9) == 5
    _assert_orthogonal(_kin_S(puma, q_sing))
    par4 = RobotModel.from_spec(par_gantry(with_wrist=False))
    S4 = _kin_S(par4, np.array([2.0, 1.0, 1.0, 0.3]))
    assert S4.shape == (10, 10)
    _assert_orthogonal(S4)


def test_singular_direction_is_reflected_not_amplified():
    puma = puma_model()
    q = np.array([0.1, -0.7, 0.1, 0.3, 0.0, 0.2])
    J = puma.jacobian(q)
    Bt = task_impedance(200, 10)
    Bj = np.maximum(np.einsum("ij,i,ij->j", J, Bt, J), 1.0)
    Jn = normalized_jacobian(J, Bt, Bj)
    S = robot_kin_scattering(Jn)
    u = np.linalg.svd(Jn)[0][:, -1]  # the task direction the wrist cannot move
    b = S @ np.concatenate([u, np.zeros(6)])
    np.testing.assert_allclose(b[:6], -u, atol=1e-9)  # fully reflected back to the task side
    np.testing.assert_allclose(b[6:], 0.0, atol=1e-9)  # nothing asked of the joints


def test_frame_change_is_orthogonal():
    X = pin.SE3(pin.exp3(np.array([0.3, -1.0, 2.0])), np.array([1.0, 2.0, 0.0]))
    fc = FrameChange("f", FrameChangeConstants(X))
    _assert_orthogonal(np.block([[np.zeros((6, 6)), fc.Q.T], [fc.Q, np.zeros((6, 6))]]))
