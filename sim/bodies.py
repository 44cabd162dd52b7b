"""pybullet bodies for the geometry in `sim.layout`.

Fixtures are static multibodies: the carcass is the fixed base (one compound
collision shape), a door or drawer is link 0 on a revolute or prismatic
joint, a knob is the next link on a revolute joint. Doors and knobs are held
by position motors so that they stay where a skill leaves them. Items are
free rigid bodies built from primitives; shapes are cached per geometry so
many items of one kind cost one shape. The robot is AbeSim's model, loaded
by `sim/robot.py`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import pybullet as p

from sim.geometry import IDENTITY_QUAT, Pose, Quat, Vec3
from sim.layout import RGBA, Box, FixtureGeometry, ItemGeometry

ITEM_GROUP = 1  # collision filter of free items while not held
ITEM_MASK = 0x7FFF
DOOR_FORCE = 80.0  # N*m (hinge) or N (slide) the door motor may use
KNOB_FORCE = 2.0


@dataclass(frozen=True)
class BuiltFixture:
    body: int
    door_joint: int | None  # link/joint index of the door or drawer
    knob_joint: int | None


_Z_TO_Y: Quat = (-math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4))


class BodyBuilder:
    """Creates bodies in one physics client; caches item shapes by geometry."""

    def __init__(self, client: Any) -> None:
        self._p = client
        self._item_shapes: dict[tuple[Any, ...], tuple[int, int]] = {}

    # ------------------------------------------------------------ helpers

    def _boxes(self, boxes: tuple[Box, ...], color: RGBA) -> tuple[int, int]:
        n = len(boxes)
        halves = [list(b.half) for b in boxes]
        centers = [list(b.center) for b in boxes]
        col = self._p.createCollisionShapeArray(
            [p.GEOM_BOX] * n, halfExtents=halves, collisionFramePositions=centers
        )
        vis = self._p.createVisualShapeArray(
            [p.GEOM_BOX] * n, halfExtents=halves, visualFramePositions=centers
        )
        return col, vis

    def _color(self, body: int, link: int, color: RGBA) -> None:
        self._p.changeVisualShape(body, link, rgbaColor=list(color))

    # ------------------------------------------------------------ floor

    def floor(self, room: tuple[float, float, float, float]) -> int:
        """An infinite collision plane under a visible room-sized slab."""
        x0, x1, y0, y1 = room
        col = self._p.createCollisionShape(p.GEOM_PLANE)
        vis = self._p.createVisualShape(
            p.GEOM_BOX, halfExtents=[(x1 - x0) / 2, (y1 - y0) / 2, 0.005],
            visualFramePosition=[(x0 + x1) / 2, (y0 + y1) / 2, -0.005],
            rgbaColor=[0.86, 0.84, 0.8, 1.0],
        )
        return int(self._p.createMultiBody(0, col, vis, basePosition=[0, 0, 0]))

    # ------------------------------------------------------------ fixtures

    def fixture(self, geom: FixtureGeometry, pose: Pose) -> BuiltFixture:
        """The carcass as a fixed base; door and knob as motor-held links."""
        col, vis = self._boxes(geom.carcass, geom.color)
        masses: list[float] = []
        cols: list[int] = []
        viss: list[int] = []
        positions: list[list[float]] = []
        inertial: list[list[float]] = []
        types: list[int] = []
        axes: list[list[float]] = []
        door_joint = knob_joint = None
        if geom.door is not None:
            d = geom.door
            dcol, dvis = self._boxes(d.boxes, geom.color)
            masses.append(d.mass)
            cols.append(dcol)
            viss.append(dvis)
            positions.append(list(d.origin))
            inertial.append(list(d.boxes[0].center))
            types.append(p.JOINT_REVOLUTE if d.joint == "hinge" else p.JOINT_PRISMATIC)
            axes.append(list(d.axis))
            door_joint = len(masses) - 1
        if geom.knob is not None:
            k = geom.knob
            kvis = self._p.createVisualShapeArray(
                [p.GEOM_CYLINDER, p.GEOM_BOX],
                radii=[k.radius, 0.0],
                lengths=[0.025, 0.0],
                halfExtents=[[0, 0, 0], [0.006, 0.01, k.radius * 0.9]],
                visualFramePositions=[[0, 0.0125, 0], [0, 0.03, k.radius * 0.45]],
                visualFrameOrientations=[list(_Z_TO_Y), list(IDENTITY_QUAT)],
            )
            masses.append(0.05)
            cols.append(-1)
            viss.append(kvis)
            positions.append(list(k.origin))
            inertial.append([0.0, 0.0, 0.0])
            types.append(p.JOINT_REVOLUTE)
            axes.append(list(k.axis))
            knob_joint = len(masses) - 1
        n = len(masses)
        body = int(self._p.createMultiBody(
            baseMass=0,
            baseCollisionShapeIndex=col,
            baseVisualShapeIndex=vis,
            basePosition=list(pose.pos),
            baseOrientation=list(pose.orn),
            linkMasses=masses,
            linkCollisionShapeIndices=cols,
            linkVisualShapeIndices=viss,
            linkPositions=positions,
            linkOrientations=[[0, 0, 0, 1]] * n,
            linkInertialFramePositions=inertial,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
            linkParentIndices=[0] * n,
            linkJointTypes=types,
            linkJointAxis=axes,
        ))
        self._color(body, -1, geom.color)
        if door_joint is not None:
            shade = (*(c * 0.9 for c in geom.color[:3]), 1.0)
            self._color(body, door_joint, shade)  # type: ignore[arg-type]
            self._p.changeDynamics(body, door_joint, linearDamping=0.0, angularDamping=0.0,
                                   jointDamping=0.5)
            self.hold_joint(body, door_joint, 0.0, DOOR_FORCE)
        if knob_joint is not None:
            self._color(body, knob_joint, (0.85, 0.85, 0.85, 1.0))
            # no collision shape, so no inertia either: give it one or it never turns
            self._p.changeDynamics(body, knob_joint, localInertiaDiagonal=[2e-5, 2e-5, 2e-5])
            self.hold_joint(body, knob_joint, 0.0, KNOB_FORCE)
        return BuiltFixture(body, door_joint, knob_joint)

    def hold_joint(self, body: int, joint: int, target: float, force: float) -> None:
        """Drive a joint towards `target` with a force-limited position motor."""
        self._p.setJointMotorControl2(
            body, joint, p.POSITION_CONTROL, targetPosition=target, force=force,
            positionGain=0.3, velocityGain=1.0,
        )

    # ------------------------------------------------------------ items

    def _item_shape(self, geom: ItemGeometry) -> tuple[int, int]:
        key = (geom.shape, geom.half, geom.wall, geom.bottom, geom.color)
        cached = self._item_shapes.get(key)
        if cached is not None:
            return cached
        if geom.shape == "sphere":
            col = self._p.createCollisionShape(p.GEOM_SPHERE, radius=geom.radius)
            vis = self._p.createVisualShape(p.GEOM_SPHERE, radius=geom.radius,
                                            rgbaColor=list(geom.color))
        elif geom.shape == "box":
            col = self._p.createCollisionShape(p.GEOM_BOX, halfExtents=list(geom.half))
            vis = self._p.createVisualShape(p.GEOM_BOX, halfExtents=list(geom.half),
                                            rgbaColor=list(geom.color))
        else:
            col, vis = self._vessel_shapes(geom)
        self._item_shapes[key] = (col, vis)
        return col, vis

    def _vessel_shapes(self, geom: ItemGeometry) -> tuple[int, int]:
        """A disc bottom and a ring of wall boxes: hollow, so items sit inside."""
        r, hz, wall, bottom = geom.half[0], geom.half[2], geom.wall, geom.bottom
        n = 12
        types = [p.GEOM_CYLINDER]
        radii = [r]
        lengths = [bottom]
        halves: list[list[float]] = [[0.0, 0.0, 0.0]]
        positions: list[list[float]] = [[0.0, 0.0, -hz + bottom / 2]]
        orns: list[list[float]] = [list(IDENTITY_QUAT)]
        half_chord = r * math.tan(math.pi / n) + 0.002
        # The walls stand on the bottom, not beside it down to the shelf: a vessel
        # then touches what it rests on with one shape instead of thirteen (each
        # wall's four contact points made a shelf of bowls the costliest thing
        # to simulate in a kitchen).
        wall_half = max(hz - bottom / 2, 0.001)
        wall_z = bottom / 2
        for k in range(n):
            a = 2 * math.pi * k / n
            types.append(p.GEOM_BOX)
            radii.append(0.0)
            lengths.append(0.0)
            halves.append([wall / 2, half_chord, wall_half])
            positions.append([(r - wall / 2) * math.cos(a), (r - wall / 2) * math.sin(a),
                              wall_z])
            orns.append([0.0, 0.0, math.sin(a / 2), math.cos(a / 2)])
        col = self._p.createCollisionShapeArray(
            types, radii=radii, halfExtents=halves, lengths=lengths,
            collisionFramePositions=positions, collisionFrameOrientations=orns,
        )
        vis = self._p.createVisualShapeArray(
            types, radii=radii, halfExtents=halves, lengths=lengths,
            visualFramePositions=positions, visualFrameOrientations=orns,
        )
        return col, vis

    def _model_look(self, geom: ItemGeometry, visuals: Sequence[Any]) -> int:
        """One visual shape of a model's meshes (cached per model)."""
        key = ("model", geom.model)
        cached = self._item_shapes.get(key)
        if cached is not None:
            return cached[1]
        n = len(visuals)
        vis = int(self._p.createVisualShapeArray(
            [p.GEOM_MESH] * n, fileNames=[v.mesh for v in visuals],
            meshScales=[list(v.scale) for v in visuals],
            visualFramePositions=[list(v.pos) for v in visuals],
            visualFrameOrientations=[list(v.orn) for v in visuals]))
        self._item_shapes[key] = (-1, vis)
        return vis

    def item(self, geom: ItemGeometry, pose: Pose, visuals: Sequence[Any] = ()) -> int:
        """A free rigid body whose origin is the centre of its bounding box.

        With `visuals` (an AbeSim model's meshes) it looks like the model and
        collides as the primitive of its box.
        """
        col, vis = self._item_shape(geom)
        if visuals:
            vis = self._model_look(geom, visuals)
        body = int(self._p.createMultiBody(
            baseMass=geom.mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
            basePosition=list(pose.pos), baseOrientation=list(pose.orn),
        ))
        if geom.shape == "vessel" or visuals:
            self._color(body, -1, geom.color)
        rolling = 0.003 if geom.shape == "sphere" else 0.0
        # Sleeping items cost almost nothing per step (6x faster ticks); they
        # wake when something active touches them or a grasp wakes them.
        self._p.changeDynamics(body, -1, lateralFriction=0.9, rollingFriction=rolling,
                               spinningFriction=rolling, restitution=0.0,
                               activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING)
        self._p.setCollisionFilterGroupMask(body, -1, ITEM_GROUP, ITEM_MASK)
        return body

    def place_model(self, body: int, pose: Pose) -> None:
        """Move a loaded model's origin to `pose` (a fixture or a prop)."""
        self._p.resetBasePositionAndOrientation(body, list(pose.pos), list(pose.orn))

    def hold_model_joints(self, body: int, keep: dict[int, float] | None = None) -> None:
        """Every movable joint of a model held by a motor where it is (or at `keep`)."""
        for j in range(self._p.getNumJoints(body)):
            info = self._p.getJointInfo(body, j)
            if info[2] not in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC):
                continue
            value = (keep or {}).get(j, 0.0)
            self._p.resetJointState(body, j, value, 0.0)
            if self._p.getDynamicsInfo(body, j)[0] <= 0.0:
                # a massless link never moves under a motor: give it a little
                self._p.changeDynamics(body, j, mass=0.05,
                                       localInertiaDiagonal=[2e-4, 2e-4, 2e-4])
            self._p.changeDynamics(body, j, jointDamping=0.5)
            self.hold_joint(body, j, value, DOOR_FORCE)


def body_aabb(client: Any, body: int) -> tuple[Vec3, Vec3]:
    """The AABB around every link of a body (pybullet's getAABB covers one link)."""
    lo, hi = client.getAABB(body)
    links = client.getNumJoints(body)
    if links == 0:
        return vec(lo), vec(hi)
    los, his = [lo], [hi]
    for link in range(links):
        a, b = client.getAABB(body, link)
        los.append(a)
        his.append(b)
    return ((min(v[0] for v in los), min(v[1] for v in los), min(v[2] for v in los)),
            (max(v[0] for v in his), max(v[1] for v in his), max(v[2] for v in his)))


def set_collisions(client: Any, body: int, group: int, mask: int) -> None:
    """One collision filter for every link of a body."""
    for link in range(-1, client.getNumJoints(body)):
        client.setCollisionFilterGroupMask(body, link, group, mask)


def centre_pose(client: Any, body: int, offset: Vec3) -> Pose:
    """The world pose of a frame `offset` from a body's origin (an item's box centre)."""
    pose = body_pose(client, body)
    return pose if offset == (0.0, 0.0, 0.0) else pose.compose(Pose(offset))


def link_frame(client: Any, body: int, link: int) -> Pose:
    """The world pose of a link's joint frame (not its centre of mass)."""
    st = client.getLinkState(body, link, computeForwardKinematics=1)
    return Pose(tuple(st[4]), tuple(st[5]))  # type: ignore[arg-type]


def body_pose(client: Any, body: int) -> Pose:
    pos, orn = client.getBasePositionAndOrientation(body)
    return Pose(tuple(pos), tuple(orn))  # type: ignore[arg-type]


def vec(v: Any) -> Vec3:
    return (float(v[0]), float(v[1]), float(v[2]))
