"""Robots from URDF files no one here wrote: the chain to the tool as one text that pybullet and
Pinocchio read alike, joints off the chain locked, meshes found, and clear refusals."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pybullet_data
import pytest

from smart.geometry.kinematics import RobotModel
from smart.robots.urdf_import import TOOL_FRAME, UrdfError, import_urdf
from smart.sim.quiet_pybullet import pb

DATA = Path(pybullet_data.getDataPath())
MODELS = {
    "iiwa": ("kuka_iiwa/model.urdf", "lbr_iiwa_link_7"),
    "panda": ("franka_panda/panda.urdf", "panda_hand"),
}


def _load_in_pybullet(text: str, tmp_path: Path):
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    c = pb.connect(pb.DIRECT)
    pb.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
    body = pb.loadURDF(str(path), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
    info = [
        pb.getJointInfo(body, j, physicsClientId=c) for j in range(pb.getNumJoints(body, physicsClientId=c))
    ]
    movable = [i[0] for i in info if i[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC)]
    tool = next(i[0] for i in info if i[12].decode() == TOOL_FRAME)
    return c, body, movable, tool


@pytest.mark.parametrize("name", sorted(MODELS))
def test_pybullet_and_pinocchio_agree_on_the_tool_pose_and_gravity(name, tmp_path):
    file, link = MODELS[name]
    chain = import_urdf(DATA / file, link, (0.0, 0.0, 0.1), (0.0, 0.0, 0.4))
    model = RobotModel(chain.urdf, TOOL_FRAME, name)
    assert model.dof == 7 and model.joint_names == list(chain.joints)
    c, body, movable, tool = _load_in_pybullet(chain.urdf, tmp_path)
    try:
        assert len(movable) == 7, "joints off the chain (the Panda's fingers) are fixed in pybullet too"
        rng = np.random.default_rng(7)
        worst_m = worst_rad = worst_Nm = 0.0
        for _ in range(25):
            q = rng.uniform(model.q_min, model.q_max)
            for j, v in zip(movable, q, strict=True):
                pb.resetJointState(body, j, float(v), 0.0, physicsClientId=c)
            st = pb.getLinkState(body, tool, computeForwardKinematics=True, physicsClientId=c)
            X = model.fk(q)
            R_pb = np.array(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3)
            worst_m = max(worst_m, float(np.linalg.norm(np.array(st[4]) - X.translation)))
            worst_rad = max(worst_rad, float(np.linalg.norm(pin.log3(R_pb.T @ X.rotation))))
            zeros = [0.0] * 7
            tau_pb = pb.calculateInverseDynamics(body, list(map(float, q)), zeros, zeros, physicsClientId=c)
            tau_pin = pin.computeGeneralizedGravity(model.model, model.data, q)
            worst_Nm = max(worst_Nm, float(np.abs(np.array(tau_pb) - tau_pin).max()))
        assert worst_m < 1e-6 and worst_rad < 1e-6, (worst_m, worst_rad)
        assert worst_Nm < 1e-6, "the same inertias, the locked fingers' included"
    finally:
        pb.disconnect(c)


def test_the_pandas_fingers_are_locked_and_its_package_meshes_found():
    chain = import_urdf(DATA / "franka_panda/panda.urdf", "panda_grasptarget")
    assert chain.locked == ("panda_finger_joint1", "panda_finger_joint2")
    assert "package://" not in chain.urdf
    meshes = [m.split('"')[0] for m in chain.urdf.split('filename="')[1:]]
    assert meshes and all(Path(m).is_absolute() and Path(m).is_file() for m in meshes)


def test_a_joint_locked_on_the_chain_leaves_a_shorter_chain_where_it_was_locked():
    free = import_urdf(DATA / "kuka_iiwa/model.urdf", "lbr_iiwa_link_7")
    six = import_urdf(DATA / "kuka_iiwa/model.urdf", "lbr_iiwa_link_7", lock={"lbr_iiwa_joint_3": 0.5})
    m7, m6 = RobotModel(free.urdf, TOOL_FRAME), RobotModel(six.urdf, TOOL_FRAME)
    assert m6.dof == 6 and "lbr_iiwa_joint_3" not in m6.joint_names
    q6 = np.array([0.1, 0.4, -0.8, 0.2, 0.6, -0.3])
    q7 = np.insert(q6, 2, 0.5)
    assert np.linalg.norm(m6.fk(q6).translation - m7.fk(q7).translation) < 1e-9


def _urdf(joint_type: str, mesh: str = "") -> str:
    visual = f'<visual><geometry><mesh filename="{mesh}"/></geometry></visual>' if mesh else ""
    return f"""<robot name="r">
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>
  </inertial>{visual}</link>
  <joint name="j1" type="{joint_type}"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
  <limit lower="-1" upper="1" velocity="1" effort="10"/></joint>
</robot>"""


@pytest.mark.parametrize(
    ("text", "tool", "message"),
    [
        (
            _urdf("continuous"),
            "arm",
            "joint 'j1' of r.urdf is continuous: a robot's chain moves through revolute",
        ),
        (_urdf("revolute", "meshes/arm.stl"), "arm", "r.urdf: mesh 'meshes/arm.stl' not found"),
        (_urdf("revolute"), "hand", "no link 'hand' in r.urdf; links are: base, arm"),
        (_urdf("fixed"), "arm", "no joint moves between the root of r.urdf and 'arm'"),
        ("<robot><link", "arm", "r.urdf is not valid XML (line 1, column 8)"),
        ("<sdf/>", "arm", "r.urdf is not a URDF: its root element is <sdf>, not <robot>"),
    ],
)
def test_a_urdf_that_cannot_be_a_robot_is_refused_with_the_reason(tmp_path, text, tool, message):
    path = tmp_path / "r.urdf"
    path.write_text(text)
    with pytest.raises(UrdfError) as err:
        import_urdf(path, tool)
    assert str(err.value).startswith(message), str(err.value)
