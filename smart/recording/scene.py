"""The cell in a Rerun recording: robots from their URDFs, objects, grasp points, planned paths.

Every 3D thing hangs off one explicit frame, ``world``: each robot's root link
through its base pose, each object through its frame ``object/<name>``, whose
pose is animated per frame.  Geometry sits on entities that name their frame.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
import rerun as rr

WORLD = "world"
HELD_RGB, FREE_RGB = (40, 200, 80), (230, 230, 230)


def object_frame(name: str) -> str:
    return f"object/{name}"


def log_robot(rec: rr.RecordingStream, name: str, urdf: str, X_W_B: pin.SE3, joint_names: list[str]) -> list:
    """Log a robot's URDF on its base; return its URDF joints in ``joint_names`` order."""
    import rerun.urdf as ru

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.urdf"
        path.write_text(urdf)
        tree = ru.UrdfTree.from_file_path(
            path,
            entity_path_prefix=f"cell_{name}",  # one path part: the URDF loader escapes "/"
            frame_prefix=f"{name}/",
            static_transform_entity_path=f"/tf_static/{name}",
        )
        log = getattr(tree, "log_to_recording", None) or tree.log_urdf_to_recording  # renamed in Rerun 0.45
        log(rec)
    base = rr.Transform3D(
        translation=X_W_B.translation,
        mat3x3=X_W_B.rotation,
        parent_frame=WORLD,
        child_frame=f"{name}/{tree.root_link().name}",
    )
    rec.log(f"/tf_static/{name}_base", base, static=True)
    joints = {j.name: j for j in tree.joints()}
    return [joints[n] for n in joint_names]


def log_box(
    rec: rr.RecordingStream,
    name: str,
    size_m: tuple[float, float, float],
    rgba: tuple[float, float, float, float],
    X_W: pin.SE3,
    grips: dict[str, pin.SE3],
    fixed: bool,
) -> None:
    """An object of the cell and its grasp points; a ``fixed`` one (an obstacle) stays at ``X_W``,
    a part is placed by the poses sent for it (static data would hide them in the viewer)."""
    frame = object_frame(name)
    color = [round(255 * c) for c in rgba]
    rec.log(
        f"objects/{name}",
        rr.Boxes3D(half_sizes=[[s / 2 for s in size_m]], colors=[color], fill_mode="solid"),
        rr.CoordinateFrame(frame),
        static=True,
    )
    if fixed:
        rec.log(f"/tf/objects/{name}", pose_transform(name, X_W), static=True)
    if grips:
        rec.log(f"objects/{name}/grips", rr.CoordinateFrame(frame), static=True)
        log_grips(rec, name, grips, {})


def pose_transform(name: str, X_W: pin.SE3) -> rr.Transform3D:
    return rr.Transform3D(
        translation=X_W.translation,
        mat3x3=X_W.rotation,
        parent_frame=WORLD,
        child_frame=object_frame(name),
    )


def pose_columns(name: str, poses: np.ndarray):
    """Transform columns for rows of ``[x, y, z, qx, qy, qz, qw]`` (object in the world)."""
    n = len(poses)
    return rr.Transform3D.columns(
        translation=poses[:, :3],
        quaternion=poses[:, 3:],
        parent_frame=[WORLD] * n,
        child_frame=[object_frame(name)] * n,
    )


def log_grips(rec: rr.RecordingStream, name: str, grips: dict[str, pin.SE3], held_by: dict[str, str]) -> None:
    """The object's grasp points, labelled with their holder (green when held)."""
    points = [X.translation for X in grips.values()]
    labels = [f"{g}: {held_by[g]}" if g in held_by else g for g in grips]
    colors = [HELD_RGB if g in held_by else FREE_RGB for g in grips]
    rec.log(
        f"objects/{name}/grips",
        rr.Points3D(points, labels=labels, colors=colors, radii=0.02, show_labels=True),
    )


def log_plan(rec: rr.RecordingStream, key: str, points_W: np.ndarray | None) -> None:
    """The path a robot's tool (or a coordinated object's centre) follows in this state."""
    # No path is an empty strip, not a Clear: a Clear would also drop the entity's frame.
    strips = [] if points_W is None else [points_W]
    rec.log(
        f"plans/{key}",
        rr.LineStrips3D(strips, radii=0.006, colors=[(255, 140, 0)], labels=[key] if strips else []),
        rr.CoordinateFrame(WORLD),
    )
