"""AbeSim's robot (`Abe`, or `Bea`) as our robot's body: one multibody whose
base rides on x/y/yaw joints and whose two hands ride on x/y/z/yaw/pitch/roll
joints, every joint driven by a position motor.

Skills command where the base and hands should be (`Kitchen.set_base`,
`set_hand_world`); `Kitchen.tick` turns that into motor targets swept over the
physics substeps, so the body moves under physics and a blocked hand stops
where it is blocked rather than being set through a shelf.

The URDF is used as AbeSim ships it except for two things, written into a
copy: each hand's mesh is lifted so its underside is `PALM_GAP` above the
hand's joint frame (the grip point, which skills put just above what they
grasp, so an open hand approaching an item does not knock it), and each hand
collides as a palm box (`PALM`) there rather than as its mesh. Abe's hand is
drawn as a 24 x 20 x 12 cm mitten; a box that size cannot reach an item at the
back of a drawer pulled out to its stop, or pass between a cabinet's shelves
above a bowl, where a gripper's palm does.

The head does not collide: it floats above the base as AbeSim draws it, and
what keeps the robot's body out of fixtures is its footprint on the floor,
which base motion keeps clear, and the hands, which collide with fixtures and
items (a fridge door swinging open passes the head as it would pass a
person's shoulder standing back).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import pybullet as p

from sim.boxed_models import boxed_urdf, kept_urdf, mesh_bounds
from sim.floor_plan import MAX_ROOM_SIDE
from sim.geometry import Pose, Vec3, quat_yaw
from sim.models import type_knowledge

PALM_GAP = 0.01  # m between the grip point and the hand's underside
PALM = (0.12, 0.10, 0.06)  # m: the box a hand collides as (see the module docstring)
HELD_MASS = 0.05  # kg an item weighs while a hand holds it (see Kitchen.attach)
WRIST_INERTIA = 2e-3  # kg m^2
HAND_FORCE = 400.0  # N (and N m) a hand joint's motor may exert
BASE_FORCE = 2000.0
HEAD_COLOR = (0.3, 0.45, 0.75, 1.0)
HAND_COLORS = {"left": (0.9, 0.75, 0.2, 1.0), "right": (0.2, 0.75, 0.4, 1.0)}
BASE_JOINTS = ("x", "y", "yaw")
HAND_JOINTS = ("x", "y", "z", "yaw", "pitch", "roll")
HAND_LINK = "roll"  # the hand's last link: the mesh, the grip frame


@dataclass(frozen=True)
class RobotModel:
    """Joint indices of a loaded robot, and where each hand's joints start."""

    body: int
    base_joints: tuple[int, int, int]
    base_link: int  # the link that carries the head, at the base's pose
    hand_joints: dict[str, tuple[int, ...]]
    hand_links: dict[str, int]
    hand_origins: dict[str, Vec3]  # each hand's joint origin in the base frame

    @property
    def joints(self) -> list[int]:
        return [*self.base_joints, *(j for js in self.hand_joints.values() for j in js)]


def _lift_hand(link: ET.Element, lift: float) -> None:
    """Lift the hand's mesh by `lift`, and make its collision the palm box."""
    for part in link.iter("visual"):
        origin = part.find("origin")
        if origin is None:
            origin = ET.SubElement(part, "origin", xyz="0 0 0", rpy="0 0 0")
        x, y, z = (float(v) for v in (origin.get("xyz") or "0 0 0").split())
        origin.set("xyz", f"{x:.6f} {y:.6f} {z + lift:.6f}")
    for part in link.iter("collision"):
        origin = part.find("origin")
        if origin is None:
            origin = ET.SubElement(part, "origin")
        origin.set("xyz", f"0 0 {PALM_GAP + PALM[2] / 2:.6f}")
        origin.set("rpy", "0 0 0")
        box = part.find("geometry/box")
        if box is not None:
            box.set("size", " ".join(f"{v:.6f}" for v in PALM))


@lru_cache(maxsize=4)
def robot_urdf(path: Path) -> Path:
    """The copy of a robot's URDF described in the module docstring, kept in the
    model cache (keyed by this module too): written once, not into a folder of
    each process's own (a process that ends without its exit handlers, a forked
    sweep case, left one behind in the temporary folder)."""
    source = boxed_urdf(path)
    return kept_urdf(f"{path.resolve().parent.name}-{path.stem}-robot", path,
                     f"robot|{PALM_GAP}|{MAX_ROOM_SIDE}|{source.name}",
                     lambda out: _write_robot(path, source, out), keyed_by=[Path(__file__)])


def _write_robot(path: Path, source: Path, out: Path) -> None:
    tree = ET.parse(source)
    folder = path.resolve().parent
    for link in tree.iter("link"):
        name = str(link.get("name"))
        if not name.endswith("_" + HAND_LINK) or not name.startswith("hand_"):
            continue
        mesh = link.find("visual/geometry/mesh")
        if mesh is None:
            continue
        lo, _ = mesh_bounds(folder / Path(str(mesh.get("filename"))).name)
        _lift_hand(link, PALM_GAP - lo[2])
    for joint in tree.iter("joint"):  # AbeSim's floor joints stop at 15 m: a big room is larger
        child, limit = joint.find("child"), joint.find("limit")
        if child is not None and limit is not None and joint.get("type") == "prismatic" \
                and child.get("link") in (f"base_{n}" for n in BASE_JOINTS[:2]):
            limit.set("lower", f"{-MAX_ROOM_SIDE:g}")
            limit.set("upper", f"{MAX_ROOM_SIDE:g}")
    tree.write(out, encoding="unicode")


def robot_model_path(kind: str) -> Path:
    """The vendored URDF of a robot kind (AbeSim's `Abe` when `kind` has none)."""
    known = type_knowledge(kind) or type_knowledge("Abe")
    if known is None or known.urdf is None:
        raise RuntimeError("AbeSim's robot model is not vendored (vendor/abesim/3DObjects/Abe)")
    return known.urdf


def load_robot(client: Any, kind: str) -> RobotModel:
    """Load the robot at the world origin with every joint at 0, motors holding."""
    body = int(client.loadURDF(str(robot_urdf(robot_model_path(kind))), useFixedBase=True,
                               flags=p.URDF_USE_INERTIA_FROM_FILE))
    by_child: dict[str, int] = {}
    origins: dict[str, Vec3] = {}
    for j in range(client.getNumJoints(body)):
        info = client.getJointInfo(body, j)
        child = info[12].decode()
        by_child[child] = j
        if child.startswith("hand_") and child.endswith("_base"):
            origins[child.split("_")[1]] = tuple(float(v) for v in info[14])  # type: ignore[assignment]
    base = tuple(by_child[f"base_{n}"] for n in BASE_JOINTS)
    hands = {side: tuple(by_child[f"hand_{side}_{n}"] for n in HAND_JOINTS)
             for side in ("left", "right")}
    model = RobotModel(body, base, base[2], hands,  # type: ignore[arg-type]
                       {side: by_child[f"hand_{side}_{HAND_LINK}"] for side in hands}, origins)
    for link in range(-1, client.getNumJoints(body)):
        client.changeDynamics(body, link, linearDamping=0.0, angularDamping=0.0)
    for side in hands:
        for name in ("yaw", "pitch", "roll"):
            # AbeSim's wrist links have 4e-6 kg m^2 of inertia, less than a held
            # whisk's by a hundredfold: the grasp constraint then cannot keep the
            # item square in the hand when it brushes anything. A hand's order of
            # inertia keeps the wrist, not the load, in charge.
            client.changeDynamics(body, by_child[f"hand_{side}_{name}"],
                                  localInertiaDiagonal=[WRIST_INERTIA] * 3)
    client.setCollisionFilterGroupMask(body, by_child["head"], 0, 0)
    # AbeSim draws Abe near-white, which a camera over the whole kitchen loses
    # against the floor: our robot is painted as the pictures have always shown it
    client.changeVisualShape(body, by_child["head"], rgbaColor=list(HEAD_COLOR))
    for side, color in HAND_COLORS.items():
        client.changeVisualShape(body, model.hand_links[side], rgbaColor=list(color))
    return model


def link_pose(client: Any, body: int, link: int) -> Pose:
    """A link's joint-frame world pose (where the grip point is, for a hand)."""
    st = client.getLinkState(body, link, computeForwardKinematics=1)
    return Pose(tuple(st[4]), tuple(st[5]))  # type: ignore[arg-type]


def base_reading(client: Any, model: RobotModel) -> tuple[float, float, float]:
    """The base's (x, y, yaw) as physics has it now."""
    pose = link_pose(client, model.body, model.base_link)
    return pose.pos[0], pose.pos[1], quat_yaw(pose.orn)
