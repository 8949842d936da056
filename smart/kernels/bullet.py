"""The robot side's calls into pybullet, compiled: the C calls its Python module makes for
``getJointStates``, ``setJointMotorControlArray(TORQUE_CONTROL)``, ``getConstraintState`` and
``stepSimulation``, made on the connection's C handle (`smart.sim.bullet_capi` finds it and
lays out ``api``)."""

from __future__ import annotations

import numpy as np

from smart.kernels.ccall import f64_at, int_call, ptr_call
from smart.kernels.ft_guard import check
from smart.kernels.gather import gather
from smart.kernels.grasp import shares_into
from smart.kernels.jit import kernel
from smart.kernels.kmath import gap, mat3, rotate, tool_kinematics
from smart.kernels.servo import NOT_FINITE, NOT_MEASURED, encoders, torque
from smart.kernels.views import mat

# ``api``: the addresses of `smart.sim.bullet_capi.FUNCTIONS`, then two status codes.
SUBMIT, STATUS_TYPE, REQUEST_STATE, JOINT_STATE, CONTROL_INIT, SET_FORCE, WELD_INIT, WELD_STATE = range(8)
ACTUAL_STATE, LINK_STATE, STEP_INIT, STATE_OK, WELD_OK = 8, 9, 10, 11, 12
TORQUE_MODE = 1  # pybullet.TORQUE_CONTROL
JOINT_STATE_DOUBLES = 9  # b3JointSensorState: q, q̇, reaction wrench (6), motor torque
WELD_STATE_DOUBLES = 7  # b3UserConstraintState: the weld's wrench (6), its rows (an int)
LINK_STATE_DOUBLES = 33  # b3LinkState: the link frame's position from 14, its x, y, z, w from 17
WELD_GAP_SCRATCH = 12  # `weld_gap`'s room: where the weld holds the tool


@kernel
def state_of(api, handle: int, body: int) -> int:
    """A body's state as pybullet answers it (a status, 0 if it does not); its links' poses in
    it are where the last physics step left them."""
    status = ptr_call(api[SUBMIT], handle, ptr_call(api[REQUEST_STATE], handle, np.int32(body)))
    return status if int_call(api[STATUS_TYPE], status) == api[STATE_OK] else 0


@kernel
def read_joints(api, handle: int, body: int, joints, buf, q, qd) -> bool:
    """Each of ``joints``' angle and speed, into ``q`` and ``qd``; False (nothing read) when
    pybullet does not answer with the body's state.  ``buf``: `JOINT_STATE_DOUBLES` floats."""
    status = state_of(api, handle, body)
    if status == 0:
        return False
    joint_states(api, handle, status, joints, buf, q, qd)
    return True


@kernel
def joint_states(api, handle: int, status: int, joints, buf, q, qd) -> None:
    """Each of ``joints``' angle and speed in a body's state ``status``, into ``q`` and ``qd``."""
    at = np.int64(buf.ctypes.data)
    for j in range(q.shape[0]):
        int_call(api[JOINT_STATE], handle, status, np.int32(joints[j]), at)
        q[j] = buf[0]
        qd[j] = buf[1]


@kernel
def link_pose(api, handle: int, status: int, link: int, buf, p, R) -> bool:
    """A link frame's pose in the world in a body's state ``status`` (where the last physics
    step left it: ``getLinkState``'s ``worldLinkFramePosition`` and its orientation), into ``p``
    and ``R``.  ``buf``: `LINK_STATE_DOUBLES` floats."""
    if int_call(api[LINK_STATE], handle, status, np.int32(link), np.int64(buf.ctypes.data)) == 0:
        return False
    for i in range(3):
        p[i] = buf[14 + i]
    quaternion_matrix(buf[17], buf[18], buf[19], buf[20], R)
    return True


@kernel
def step(api, handle: int) -> None:
    """One physics step, as ``stepSimulation`` makes it (which reads no status either: a
    connection that cannot step cannot answer the readings after it)."""
    ptr_call(api[SUBMIT], handle, ptr_call(api[STEP_INIT], handle))


@kernel
def send_torques(api, handle: int, body: int, dofs, tau) -> None:
    """Torque control of ``tau`` on the body's velocity coordinates ``dofs``, for the next step."""
    command = ptr_call(api[CONTROL_INIT], handle, np.int32(body), np.int32(TORQUE_MODE))
    for j in range(tau.shape[0]):
        int_call(api[SET_FORCE], command, np.int32(dofs[j]), tau[j])
    ptr_call(api[SUBMIT], handle, command)


@kernel
def weld_wrench(api, handle: int, weld: int, buf, out) -> bool:
    """The wrench (force, moment) weld ``weld`` applied in the last step, negated into ``out``:
    the gripper's on the object; False (``out`` unchanged) when pybullet does not answer.
    ``buf``: `WELD_STATE_DOUBLES` floats."""
    status = ptr_call(api[SUBMIT], handle, ptr_call(api[WELD_INIT], handle, np.int32(weld)))
    if int_call(api[STATUS_TYPE], status) != api[WELD_OK]:
        return False
    if int_call(api[WELD_STATE], status, np.int64(buf.ctypes.data)) == 0:
        return False
    for i in range(6):
        out[i] = -buf[i]
    return True


READ_FAILED = -4  # what `sense_joints` returns when pybullet did not answer
STALE_KINEMATICS = -5  # what `drive` returns when the tick's kinematics are not at the joints


@kernel
def sense_joints(
    api, handle: int, body: int, r, moving_rad_s: float, frozen_ticks: int, watching: bool
) -> int:
    """`read_joints` of robot ``r`` (a `smart.kernels.robot_io.RobotIO`), with its tool's
    pose while it holds a part (``ids[3]``: the tool link, -1 for none), then, when
    ``watching``, the encoders' watch (`smart.kernels.servo.encoders`): the joint whose encoder
    froze (-1: none), or `READ_FAILED`."""
    status = state_of(api, handle, body)
    if status == 0:
        return READ_FAILED
    joint_states(api, handle, status, r.joints, r.buf, r.q, r.qd)
    if r.ids[3] >= 0 and not link_pose(api, handle, status, r.ids[3], r.link_buf, r.tool_W, r.tool_R):
        return READ_FAILED
    if not watching:
        return -1
    return encoders(r.q, r.prev, r.still, r.watched, r.qd_cmd, moving_rad_s, frozen_ticks)


@kernel
def drive(api, handle: int, body: int, r, dt_s: float, stall_ticks: int) -> int:
    """The servo's torque for robot ``r`` (a `smart.kernels.robot_io.RobotIO`; with a payload
    share, its Jacobian from the tick's kinematics; `smart.kernels.servo.torque`, which says what
    it returns, or `STALE_KINEMATICS`: nothing done, the tick's kinematics are not at its joints),
    sent to the body unless the torque law refused the readings or the command."""
    if r.wrench_B.shape[0]:
        for j in range(r.q.shape[0]):
            if r.kin_q[j] != r.q[j] and np.isfinite(r.q[j]):  # (not finite: the torque law refuses)
                return STALE_KINEMATICS
        tool_kinematics(r.Jw, r.R_i, r.p_i, r.tool, r.H, r.J)
    j = torque(
        r.q,
        r.qd,
        r.qd_cmd,
        r.q_ref,
        r.tau_ff,
        r.g,
        r.J,
        r.wrench_B,
        r.q_min,
        r.q_max,
        r.servo,
        dt_s,
        r.tau,
        stall_ticks,
    )
    if j != NOT_FINITE and j != NOT_MEASURED:
        send_torques(api, handle, body, r.dofs, r.tau)
    return j


@kernel
def sense_weld(api, handle: int, weld: int, buf, raw, good, state, jump_N: float, persist_ticks: int) -> int:
    """`weld_wrench` into ``raw``, then the wrist sensor's plausibility check
    (`smart.kernels.ft_guard.check`, which says what it returns), or `READ_FAILED`."""
    if not weld_wrench(api, handle, weld, buf, raw):
        return READ_FAILED
    return check(raw, good, state, jump_N, persist_ticks)


@kernel
def read_pose(api, handle: int, body: int, where, p, R) -> bool:
    """A body's base position into ``p`` and its rotation into ``R`` (3×3), as
    ``getBasePositionAndOrientation`` and ``getMatrixFromQuaternion`` give them (Bullet's
    ``btMatrix3x3(q)``, operation for operation); False when pybullet does not answer.
    ``where``: one int64, for the address of the body's state."""
    status = state_of(api, handle, body)
    if status == 0:
        return False
    null = np.int64(0)
    if (
        int_call(api[ACTUAL_STATE], status, null, null, null, null, np.int64(where.ctypes.data), null, null)
        == 0
    ):
        return False
    at = where[0]
    for i in range(3):
        p[i] = f64_at(at, np.int64(i))
    x, y, z = f64_at(at, np.int64(3)), f64_at(at, np.int64(4)), f64_at(at, np.int64(5))
    quaternion_matrix(x, y, z, f64_at(at, np.int64(6)), R)
    return True


@kernel
def quaternion_matrix(x: float, y: float, z: float, w: float, R) -> None:
    """The rotation of quaternion ``(x, y, z, w)`` into ``R``, as Bullet's ``btMatrix3x3(q)``
    makes it, operation for operation (so as pybullet's ``getMatrixFromQuaternion`` does)."""
    s = 2.0 / (x * x + y * y + z * z + w * w)
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    R[0, 0], R[0, 1], R[0, 2] = 1.0 - (yy + zz), xy - wz, xz + wy
    R[1, 0], R[1, 1], R[1, 2] = xy + wz, 1.0 - (xx + zz), yz - wx
    R[2, 0], R[2, 1], R[2, 2] = xz - wy, yz + wx, 1.0 - (xx + yy)


@kernel
def weld_gap(p_t, R_t, p_o, R_o, p_ot, R_ot, T, out) -> None:
    """How far a weld has been pulled apart: the tool at ``p_t``, ``R_t`` from where the weld
    holds it on the object at ``p_o``, ``R_o`` (``p_ot``, ``R_ot``: the tool in the object's
    frame), into ``out``: the distance (m) and the angle (rad).  ``T``: `WELD_GAP_SCRATCH`."""
    p_g, R_g = T[0:3], mat(T, 3, 3, 3)
    rotate(R_o, p_ot, p_g)
    for i in range(3):
        p_g[i] += p_o[i]
    mat3(R_o, R_ot, R_g)
    out[0], out[1] = gap(p_t, R_t, p_g, R_g)


@kernel
def held_gaps(api, handle: int, body: int, where, p, R, G, buf, p_ot, R_ot, T, out) -> bool:
    """The held part's pose (`read_pose`), its holders' tool poses and raw wrist readings
    gathered (``G`` into ``buf``: per holder its tool's position 3 and rotation 9, its reading
    6), then per holder its weld's stretch (`weld_gap`: m, rad; ``p_ot``, ``R_ot``: each tool in
    the part's frame) and its pull (the largest of its reading's six values in magnitude)
    into the rows of ``out`` (k×3); False when pybullet does not answer."""
    if not read_pose(api, handle, body, where, p, R):
        return False
    gather(G, buf)
    for i in range(out.shape[0]):
        o = 18 * i
        weld_gap(buf[o : o + 3], mat(buf, o + 3, 3, 3), p, R, p_ot[i], R_ot[i], T, out[i])
        pull = 0.0
        for j in range(6):
            pull = max(pull, abs(buf[o + 12 + j]))
        out[i, 2] = pull
    return True


@kernel
def held_shares(
    api, handle: int, body: int, where, p, R, offsets, weight, points, shares, R_BW, shares_B
) -> bool:
    """The held object's pose (`read_pose`), then each holder's share of its weight
    (`smart.kernels.grasp.shares_into`); False when pybullet does not answer."""
    if not read_pose(api, handle, body, where, p, R):
        return False
    shares_into(p, R, offsets, weight, points, shares, R_BW, shares_B)
    return True
