"""The closed-form grasp-matrix split equals the pseudo-inverse, and the internal part moves nothing."""

import numpy as np
import pytest

from smart.geometry.grasp_matrix import (
    grasp_matrix,
    internal_force_N,
    internal_wrench,
    load_shares,
    payload_shares,
)


@pytest.mark.parametrize("k", [2, 3, 4])
def test_closed_form_equals_the_pseudo_inverse(k):
    rng = np.random.default_rng(k)
    for _ in range(20):
        points, ref = rng.normal(size=(k, 3)), rng.normal(size=3)
        w, wrenches = rng.normal(size=6), rng.normal(size=(k, 6))
        G = grasp_matrix(points, ref)
        np.testing.assert_allclose(load_shares(points, ref, w).reshape(-1), np.linalg.pinv(G) @ w, atol=1e-12)
        internal = internal_wrench(points, wrenches)
        np.testing.assert_allclose(G @ internal.reshape(-1), 0.0, atol=1e-12)  # it moves nothing
        np.testing.assert_allclose(internal + load_shares(points, ref, G @ wrenches.reshape(-1)), wrenches)


def test_two_robots_squeezing_a_beam_is_all_internal_and_its_weight_is_shared_evenly():
    points = np.array([[-0.45, 0.0, 0.0], [0.45, 0.0, 0.0]])
    squeeze = np.array([[30.0, 0, 0, 0, 0, 0], [-30.0, 0, 0, 0, 0, 0]])
    assert internal_force_N(points, squeeze) == pytest.approx(30.0)
    shares = payload_shares(points, np.zeros(3), 20.0)
    np.testing.assert_allclose(shares[:, 2], [98.1, 98.1])
    assert internal_force_N(points, shares) < 1e-12
