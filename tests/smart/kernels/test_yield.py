"""ROBOT-JOINTS' yield to a squeeze, for a redundant arm: its offset's self-motion part fades
over the bumpless time and its tool part is left alone; compiled and as Python, the same bits."""

import numpy as np

from smart.kernels.robot_joints import _yield

N = 7
DT_S, BUMPLESS_S = 1e-3, 0.5
# Where the synthetic layout keeps each value (the kernel takes them as offsets).
P_Y, P_BUMPLESS, P_RATE, P_LEAK, P_MAX = 0, N, N + 1, N + 2, N + 3
S_W, S_HAS_W, S_J, S_Q_OFF, S_QD_OFF = 0, 6, 7, 7 + 6 * N, 7 + 7 * N


def _arrays(squeeze_N: float, seed: int = 4):
    rng = np.random.default_rng(seed)
    P = np.zeros(N + 4)
    P[P_Y : P_Y + N] = rng.uniform(1e-4, 0.5, N)  # a wrist yields far more than a shoulder
    P[P_BUMPLESS], P[P_RATE], P[P_LEAK], P[P_MAX] = BUMPLESS_S, 2.0, 0.0, 0.05
    S = np.zeros(7 + 8 * N)
    S[S_W : S_W + 6] = squeeze_N * rng.normal(size=6)
    S[S_HAS_W] = 1.0
    J = rng.normal(size=(6, N))
    S[S_J : S_J + 6 * N] = J.ravel()
    S[S_Q_OFF : S_Q_OFF + N] = rng.uniform(-0.02, 0.02, N)
    return P, S, J


def _call(fn, P, S):
    S = S.copy()
    fn(P, 0, S, 0, N, DT_S, P_Y, P_BUMPLESS, P_RATE, P_LEAK, P_MAX, S_W, S_HAS_W, S_J, S_Q_OFF, S_QD_OFF,
       np.zeros(3 * N + 54))  # fmt: skip
    return S[S_Q_OFF : S_Q_OFF + N]


def test_a_redundant_arms_offset_fades_along_its_self_motion_and_keeps_its_tool_part():
    P, S, J = _arrays(squeeze_N=0.0)  # nothing squeezes: only the fade acts
    before = S[S_Q_OFF : S_Q_OFF + N].copy()
    after = _call(_yield, P, S)
    along_tool = np.linalg.pinv(J) @ J  # J⁺J
    self_motion = np.eye(N) - along_tool
    np.testing.assert_allclose(J @ after, J @ before, atol=1e-12)  # the tool part stays
    np.testing.assert_allclose(
        self_motion @ after, (1 - DT_S / BUMPLESS_S) * (self_motion @ before), rtol=1e-9, atol=1e-15
    )
    assert np.linalg.norm(self_motion @ before) > 1e-3, "an offset along the self-motion to fade"


def test_the_yield_runs_the_same_compiled_and_as_python():
    P, S, _ = _arrays(squeeze_N=30.0)
    compiled = _call(_yield, P, S)
    python = _call(getattr(_yield, "py_func", _yield), P, S)  # itself when nothing is compiled
    np.testing.assert_array_equal(compiled, python)
    assert np.abs(compiled - S[S_Q_OFF : S_Q_OFF + N]).max() > 0, "it yields"


def test_an_arm_of_six_joints_yields_as_the_plain_law_says():
    """Six joints or fewer: ``q_off += dt · rate · Y · Jᵀw``, nothing else."""
    n = 6
    rng = np.random.default_rng(1)
    P = np.zeros(n + 4)
    P[:n] = rng.uniform(1e-4, 0.5, n)
    P[n], P[n + 1], P[n + 2], P[n + 3] = BUMPLESS_S, 2.0, 0.0, 0.05
    S = np.zeros(7 + 8 * n)
    w = rng.normal(size=6)
    J = rng.normal(size=(6, n))
    S[0:6], S[6], S[7 : 7 + 6 * n] = w, 1.0, J.ravel()
    q0 = rng.uniform(-0.01, 0.01, n)
    S[7 + 6 * n : 7 + 7 * n] = q0
    _yield(
        P, 0, S, 0, n, DT_S, 0, n, n + 1, n + 2, n + 3, 0, 6, 7, 7 + 6 * n, 7 + 7 * n, np.zeros(3 * n + 54)
    )
    expected = np.clip(q0 + DT_S * 2.0 * (J.T @ w) * P[:n], -0.05, 0.05)
    np.testing.assert_allclose(S[7 + 6 * n : 7 + 7 * n], expected, rtol=1e-12, atol=1e-18)
