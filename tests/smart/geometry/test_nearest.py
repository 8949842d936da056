"""The nearest a tool gets to a pose out of its reach: the true nearest, whatever the rounding.

For each catalog robot and a few poses it cannot take, `smart.geometry.nearest` is held to a dense
sampling of the robot's joint space (every sample's distance computed, the best few refined):
the search's answer is never farther than the sampling's best, and within 1e-6 m of it; and
the answer stays put when the pose and the start joints are moved by 1e-9."""

import numpy as np
import pinocchio as pin
import pytest

from smart.geometry.frames import DOWN
from smart.geometry.kinematics import RobotModel, pose_error
from smart.geometry.nearest import LENGTH_PER_RAD_M, descend, nearest
from smart.robots import CATALOG

SAMPLES = 40_000
REFINED = 24  # of the samples, the best this many are refined by a local descent
TOLERANCE_M = 1e-6


def _model(name: str) -> RobotModel:
    return RobotModel.from_spec(CATALOG[name]())


def _poses(m: RobotModel) -> list[pin.SE3]:
    """Poses the robot cannot take: a reached point turned a way its joints do not allow, the
    same point moved beyond its reach, and a point a little outside it turned too."""
    rng = np.random.default_rng(7)
    q = m.q_min + rng.uniform(0.2, 0.8, m.dof) * (m.q_max - m.q_min)
    X = m.fk(q)
    reach = max(1.0, float(np.linalg.norm(X.translation)))
    turned = pin.SE3(X.rotation @ pin.exp3(np.array([2.2, -0.9, 0.4])), X.translation)
    far = pin.SE3(X.rotation, X.translation * (1.0 + 3.0 * reach / np.linalg.norm(X.translation)))
    out = pin.SE3(pin.exp3(np.array([0.0, 2.5, 0.0])), X.translation + np.array([0.3, -0.2, 0.25]))
    return [turned, far, out, *SEEN.get(m.name, [])]


# Poses a user met: a PUMA 760 at the Sandia cell's origin sent to (1.45, 0, 0.7) facing down,
# whose nearest the search of many starts but too few once found 1107 mm away, turned 98°.
SEEN = {"puma760": [pin.SE3(DOWN, np.array([1.45, 0.0, 0.7]))]}


def _sampled(m: RobotModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dense samples of the joint box and their tool poses."""
    rng = np.random.default_rng(11)
    qs = m.q_min + rng.uniform(0.0, 1.0, (SAMPLES, m.dof)) * (m.q_max - m.q_min)
    ps, Rs = np.empty((SAMPLES, 3)), np.empty((SAMPLES, 3, 3))
    for i, q in enumerate(qs):
        X = m.fk(q)
        ps[i], Rs[i] = X.translation, X.rotation
    return qs, ps, Rs


def _distances(X: pin.SE3, ps: np.ndarray, Rs: np.ndarray, position_only: bool) -> np.ndarray:
    d_p = np.linalg.norm(ps - X.translation, axis=1)
    if position_only:
        return d_p
    cos = (np.einsum("ij,nij->n", X.rotation, Rs) - 1.0) / 2.0  # trace(Rᵀ R_i) = 1 + 2 cos θ
    return np.hypot(d_p, LENGTH_PER_RAD_M * np.arccos(np.clip(cos, -1.0, 1.0)))


def _distance(m: RobotModel, X: pin.SE3, q: np.ndarray, position_only: bool) -> float:
    e = pose_error(X, m.fk(q))
    return float(
        np.linalg.norm(e[:3]) if position_only else np.hypot(np.linalg.norm(e[:3]), np.linalg.norm(e[3:]))
    )


@pytest.fixture(scope="module", params=sorted(CATALOG))
def robot(request):
    m = _model(request.param)
    return request.param, m, _sampled(m)


@pytest.mark.parametrize("position_only", [False, True], ids=["pose", "point"])
def test_the_nearest_found_is_the_nearest_a_dense_sampling_finds(robot, position_only):
    name, m, (qs, ps, Rs) = robot
    start = CATALOG[name]().home_q()
    unreached = 0
    for k, X in enumerate(_poses(m)):
        found = nearest(m, X, start, position_only=position_only)
        d = _distances(X, ps, Rs, position_only)
        best = np.argsort(d)[:REFINED]
        refined = min(
            _distance(m, X, descend(m, X, qs[i], position_only=position_only), position_only) for i in best
        )
        reference = min(float(d[best[0]]), refined)
        assert np.all(found.q >= m.q_min) and np.all(found.q <= m.q_max)
        assert found.distance_m == pytest.approx(_distance(m, X, found.q, position_only), abs=1e-12)
        assert found.distance_m <= reference + TOLERANCE_M, (
            f"{name} pose {k}: the search stops {found.distance_m * 1e3:.3f} mm away, "
            f"the sampling gets {reference * 1e3:.3f} mm"
        )
        unreached += found.distance_m > TOLERANCE_M
    assert unreached >= 1, "no pose out of reach: not a test of the nearest"


def test_the_nearest_stays_put_when_the_pose_and_the_start_move_by_1e_9(robot):
    name, m, _ = robot
    start = CATALOG[name]().home_q()
    rng = np.random.default_rng(3)
    for X in _poses(m):
        plain = nearest(m, X, start)
        for _ in range(3):
            nudge = pin.exp6(pin.Motion(rng.choice((-1e-9, 1e-9), 6)))
            moved = nearest(m, nudge * X, start + rng.choice((-1e-9, 1e-9), m.dof))
            assert abs(moved.position_m - plain.position_m) < 1e-6
            assert abs(moved.angle_rad - plain.angle_rad) < 1e-6
            assert np.abs(moved.q - plain.q).max() < 1e-4, "the same minimum, not another as near"
