"""`smart.sim.group_torques` compiled: the holders of a part and the part as one closed chain,
the torques that squeeze nothing found by Gauss's least constraint, joints past their
limits held there one at a time.

The holders come packed, joint by joint over all of them (``N`` joints, ``k`` holders):
``ns`` (each holder's joint count), ``M`` (N×N, each holder's mass matrix on the diagonal),
``h`` (bias torques), ``J`` (6k×N, each holder's world tool Jacobian in its block), ``drift``
(6k), ``p_W`` (k×3), ``qd``, ``tau``, ``drive`` (`JointDrive` codes as floats), ``cap``.
"""

from __future__ import annotations

import numpy as np

from smart.gravity import G_W
from smart.kernels.grasp import load_into
from smart.kernels.jit import kernel
from smart.kernels.kmath import solve

SERVO, AT_LIMIT, BRAKED = 0.0, 1.0, 2.0  # `smart.sim.group_torques.JointDrive`'s values
DEPENDENT = 1e-10  # a constraint row this close (relative) to the span of those before repeats them


@kernel
def group_torques_into(
    ns, M, h, J, drift, p_W, qd, tau, drive, cap, mass_kg, I_W, c_W, omega_W, dt_s, rounds, out
) -> bool:
    """Each holder's torques into ``out`` (N); False when the chain has no finite answer or
    none within ``rounds`` solves.  `smart.sim.group_torques.group_torques` says what they are."""
    if not (_finite(M) and _finite(h) and _finite(J) and _finite(drift) and _finite(p_W)):
        return False
    if not (_finite(qd) and _finite(tau) and _finite(cap) and _finite(I_W) and _finite(c_W)):
        return False
    if not (np.isfinite(mass_kg) and _finite(omega_W)):
        return False
    N = tau.shape[0]
    T = np.zeros((N, 6 + N))
    t = np.zeros(N)
    kin = np.zeros((6 * ns.shape[0], 6 + N))
    kin_rhs = np.zeros(6 * ns.shape[0])
    metric = np.zeros((N, N))
    chain_into(ns, M, h, J, drift, p_W, mass_kg, I_W, c_W, omega_W, T, t, kin, kin_rhs, metric)
    d, taus = drive.copy(), tau.copy()  # an AT_LIMIT joint's whole torque, a slipping brake's too
    for _ in range(rounds):
        if not solve_into(T, t, kin, kin_rhs, metric, d, taus, qd, dt_s, out):
            return False
        j, base = worst(tau, cap, d, out)
        if j < 0:
            for i in range(N):
                if d[i] == AT_LIMIT:
                    out[i] = taus[i]  # exactly: what the drives give
                if drive[i] == BRAKED:
                    out[i] = tau[i]  # a brake's torque is not sent
            return True
        d[j] = AT_LIMIT
        taus[j] = base + np.sign(out[j] - base) * cap[j]
    return False


@kernel
def put_holder(packed, i, start, dynamics, R, p_WB, qd_r, tau_r, caps, off, locked, effort) -> None:
    """Holder ``i`` (its joints from ``start``) into the ``packed`` arrays (M, J, drift, p_W, h,
    qd, tau, drive, cap), from its ``dynamics`` in its base axes (M_B, upper triangle as
    Pinocchio fills it; h_B, J_B, drift_B, p_B), its base at ``R``, ``p_WB``: in world axes;
    each joint's drive from what it can give (``caps``; ``locked``: left by a stalled drive;
    ``off``: its drive off, braked, held by up to its ``effort``)."""
    M, J, drift, p_W, h, qd, tau, drive, cap = packed
    M_B, h_B, J_B, drift_B, p_B = dynamics
    n = qd_r.shape[0]
    for a in range(n):
        for b in range(a, n):
            M[start + a, start + b] = M_B[a, b]
            M[start + b, start + a] = M_B[a, b]
        h[start + a], qd[start + a], tau[start + a] = h_B[a], qd_r[a], tau_r[a]
        for half in (0, 3):
            for x in range(3):
                acc = 0.0
                for y in range(3):
                    acc += R[x, y] * J_B[half + y, a]
                J[6 * i + half + x, start + a] = acc
        if off[a]:
            drive[start + a], cap[start + a] = BRAKED, effort[a]
        else:
            servo = caps[a] > 0.0 and abs(tau_r[a]) < caps[a] and not locked[a]
            drive[start + a], cap[start + a] = SERVO if servo else AT_LIMIT, caps[a]
    for half in (0, 3):
        for x in range(3):
            acc = 0.0
            for y in range(3):
                acc += R[x, y] * drift_B[half + y]
            drift[6 * i + half + x] = acc
    for x in range(3):
        acc = p_WB[x]
        for y in range(3):
            acc += R[x, y] * p_B[y]
        p_W[i, x] = acc


@kernel
def worst(tau, cap, d, out) -> tuple[int, float]:
    """The next joint to hold at its limit: a brake that slips (the one furthest beyond its
    holding torque), else the servo torque furthest beyond its drive's; with the torque its
    limit adds to (a brake's: its drive's).  (-1, 0) when all are within."""
    for mode in (BRAKED, SERVO):
        best, j = 1.0, -1
        for i in range(tau.shape[0]):
            if d[i] == mode:
                base = tau[i] if mode == BRAKED else 0.0
                over = abs(out[i] - base) / max(cap[i], 1e-12)
                if over > best:
                    best, j = over, i
        if j >= 0:
            return j, tau[j] if mode == BRAKED else 0.0
    return -1, 0.0


@kernel
def chain_into(ns, M, h, J, drift, p_W, mass_kg, I_W, c_W, omega_W, T, t, kin, kin_rhs, metric) -> None:
    """The closed chain as linear maps of ``z = [part acceleration (a_c, α); each arm's q̈]``:
    the torques ``T z + t`` that squeeze nothing, the grasps' kinematics ``kin z = kin_rhs``,
    and the ``metric`` torques are changed in (each arm's inverse mass matrix)."""
    k = ns.shape[0]
    # The part's wrench from its holders, ``D x + dw``: m (a_c − g); I α + ω × I ω.
    D = np.zeros((6, 6))
    for i in range(3):
        D[i, i] = mass_kg
        for j in range(3):
            D[3 + i, 3 + j] = I_W[i, j]
    Iw = _mv(I_W, omega_W)
    dw = np.zeros(6)
    for i in range(3):
        dw[i] = -mass_kg * G_W[i]
    dw[3:] = np.cross(omega_W, Iw)
    S, share, e = np.zeros((6 * k, 6)), np.zeros((k, 6)), np.zeros(6)
    for col in range(6):  # each holder's share of a part wrench, minimum norm: no squeeze
        e[:] = 0.0
        e[col] = 1.0
        load_into(p_W, c_W, e, share)
        for i in range(k):
            for x in range(6):
                S[6 * i + x, col] = share[i, x]
    SD, Sd = _mm(S, D), _mv(S, dw)
    row = 0
    for i in range(k):
        n = ns[i]
        Ji = J[6 * i : 6 * i + 6, row : row + n]
        T[row : row + n, :6] = _mm(Ji.T, SD[6 * i : 6 * i + 6])
        T[row : row + n, 6 + row : 6 + row + n] = M[row : row + n, row : row + n]
        t[row : row + n] = h[row : row + n] + _mv(Ji.T, Sd[6 * i : 6 * i + 6])
        r = p_W[i] - c_W
        # The tool's acceleration is the part's at its grasp: J q̈ + drift = [a_c + α × r + ω × (ω × r); α].
        kin[6 * i : 6 * i + 6, 6 + row : 6 + row + n] = Ji
        for x in range(3):
            kin[6 * i + x, x] = -1.0
            kin[6 * i + 3 + x, 3 + x] = -1.0
        kin[6 * i, 4], kin[6 * i, 5] = -r[2], r[1]  # −(α × r) = r × α
        kin[6 * i + 1, 3], kin[6 * i + 1, 5] = r[2], -r[0]
        kin[6 * i + 2, 3], kin[6 * i + 2, 4] = -r[1], r[0]
        kin_rhs[6 * i : 6 * i + 3] = np.cross(omega_W, np.cross(omega_W, r))
        for x in range(6):
            kin_rhs[6 * i + x] -= drift[6 * i + x]
        Mi = M[row : row + n, row : row + n].copy()
        inv = np.eye(n)
        solve(Mi, inv)
        metric[row : row + n, row : row + n] = inv
        row += n


@kernel
def solve_into(T, t, kin, kin_rhs, metric, d, taus, qd, dt_s, out) -> bool:
    """The least-constraint torques into ``out``, with the joints ``d`` says at ``taus``
    (AT_LIMIT) or braked (at rest after the step); False when nothing finite keeps to them."""
    nz = T.shape[1]
    free = np.flatnonzero(d == SERVO)
    limit = np.flatnonzero(d == AT_LIMIT)
    still = np.flatnonzero(d == BRAKED)
    Tf = T[free]
    WT = _mm(metric[free][:, free], Tf)
    H = _mm(Tf.T, WT)
    g = _mv(WT.T, taus[free] - t[free])
    m = kin.shape[0] + limit.shape[0] + still.shape[0]
    C, e = np.zeros((m, nz)), np.zeros(m)
    C[: kin.shape[0]] = kin
    e[: kin.shape[0]] = kin_rhs
    r = kin.shape[0]
    for j in limit:
        C[r] = T[j]
        e[r] = taus[j] - t[j]
        r += 1
    for j in still:  # a braked joint: at rest after the step
        C[r, 6 + j] = 1.0
        e[r] = -qd[j] / dt_s
        r += 1
    z = _kkt(H, g, C, e, np.arange(m))
    if not _kept_to(C, e, z):  # constraints that repeat one another: each kept once
        z = _kkt(H, g, C, e, independent_rows(C))
        if not _kept_to(C, e, z):
            return False
    out[:] = _mv(T, z) + t
    return _finite(out)


@kernel
def _kkt(H, g, C, e, rows) -> np.ndarray:
    """The ``z`` minimising ``½ zᵀHz − gᵀz`` with ``C z = e`` on ``rows`` (its KKT system, by
    elimination with partial pivoting; inf or NaN where it is singular)."""
    nz, mk = H.shape[0], rows.shape[0]
    K, rhs = np.zeros((nz + mk, nz + mk)), np.zeros((nz + mk, 1))
    K[:nz, :nz] = H
    rhs[:nz, 0] = g
    for a in range(mk):
        K[nz + a, :nz] = C[rows[a]]
        K[:nz, nz + a] = C[rows[a]]
        rhs[nz + a, 0] = e[rows[a]]
    solve(K, rhs)
    return rhs[:nz, 0]


@kernel
def _kept_to(C, e, z) -> bool:
    """Whether ``z`` is finite and keeps every constraint ``C z = e`` (to 1e-6, relative)."""
    if not _finite(z):
        return False
    missed, scale = 0.0, 1.0
    for a in range(C.shape[0]):
        missed = max(missed, abs(_dot(C[a], z) - e[a]))
        scale = max(scale, 1.0 + abs(e[a]))
    return missed <= 1e-6 * scale


@kernel
def independent_rows(C) -> np.ndarray:
    """The rows of ``C`` that do not repeat those before them (Gram–Schmidt, twice for
    accuracy): constraints that repeat one another are kept once."""
    m, n = C.shape
    basis = np.zeros((m, n))
    keep = np.zeros(m, dtype=np.int64)
    count = 0
    for a in range(m):
        v = C[a].copy()
        size = np.sqrt(_dot(v, v))
        for _ in range(2):
            for b in range(count):
                v -= _dot(basis[b], v) * basis[b]
        left = np.sqrt(_dot(v, v))
        if left > DEPENDENT * size and left > 0.0:
            basis[count] = v / left
            keep[count] = a
            count += 1
    return keep[:count]


@kernel
def _finite(x) -> bool:
    for v in x.ravel():  # noqa: SIM110 - a loop numba compiles
        if not np.isfinite(v):
            return False
    return True


@kernel
def _dot(a, b) -> float:  # written out: numba's ``@`` would need SciPy's BLAS
    acc = 0.0
    for i in range(a.shape[0]):
        acc += a[i] * b[i]
    return acc


@kernel
def _mv(A, x) -> np.ndarray:
    out = np.zeros(A.shape[0])
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * x[j]
        out[i] = acc
    return out


@kernel
def _mm(A, B) -> np.ndarray:
    out = np.zeros((A.shape[0], B.shape[1]))
    for i in range(A.shape[0]):
        for k in range(A.shape[1]):
            a = A[i, k]
            if a != 0.0:
                for j in range(B.shape[1]):
                    out[i, j] += a * B[k, j]
    return out
