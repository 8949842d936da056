"""A simulated robot's arrays for its compiled calls each tick (`smart.kernels.bullet`'s
``sense_joints`` and ``drive``), bundled into one argument (`smart.kernels.bundle`)."""

from __future__ import annotations

from smart.kernels.bundle import Bundle, BundleType, declare
from smart.kernels.jit import kernel


class RobotIOType(BundleType):
    pass


class RobotIO(Bundle):
    """pybullet's joint and velocity indices, the joint-state buffer; the joint signals
    (`smart.robot.JointIO`); the encoders' watch (`smart.sim.joint_watch`); Pinocchio's
    gravity (a view it updates in place), the payload share (base axes; empty for none), the
    joint limits, the servo's constants and state (`smart.kernels.servo.torque`), the torque;
    the tick's kinematics where Pinocchio keeps them (`RobotModel.kinematics_sources`) and the
    tool frame on its joint, and room for the tool pose and Jacobian (for the payload share);
    its body, stall ticks, frozen ticks and tool link (-1: its position not read) and its
    moving speed (`smart.kernels.cell`); the joints the tick's kinematics are at
    (`RobotModel.kinematics_q`); room for a link state, and its tool's position and rotation
    (world)."""

    FIELDS = (
        "joints",
        "dofs",
        "buf",
        "q",
        "qd",
        "qd_cmd",
        "q_ref",
        "tau_ff",
        "prev",
        "still",
        "watched",
        "g",
        "wrench_B",
        "q_min",
        "q_max",
        "servo",
        "tau",
        "Jw",
        "R_i",
        "p_i",
        "tool",
        "H",
        "J",
        "ids",
        "limits",
        "kin_q",
        "link_buf",
        "tool_W",
        "tool_R",
    )


@kernel
def _make(*arrays):
    return RobotIO(*arrays)


declare(RobotIO, RobotIOType, _make)
