"""What rests on or in what in a scene whose items are placed by pose.

An AbeSim scene file gives every object a pose and nothing else; which
fixture or vessel holds an item is a matter of geometry. `survey` builds the
kitchen, lowers each item (lowest first) onto whatever a ray finds under it,
lets physics settle them, and reads their containers and resting poses back
with the same perception the robot uses, so the scene's `at` is what the
robot would see, not the file's order. Lowering first matters: a thin item
dropped 0.4 m (AbeSim's bacon) tunnels into a counter's mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import pybullet as p

from sim.bodies import ITEM_GROUP, ITEM_MASK, body_aabb
from sim.kitchen import Kitchen
from world.scene import Quat, Scene, Vec3

SETTLE_S = 1.0  # long enough for lowered items to come to rest
GAP = 0.003  # an item is lowered to this far above its support


@dataclass(frozen=True)
class Survey:
    at: dict[str, str | None]  # item -> the fixture or vessel it rests in or on
    poses: dict[str, tuple[Vec3, Quat]]  # item -> its body's resting pose


def _lower(kitchen: Kitchen) -> None:
    """Set every item (lowest first) on what a ray from its centre meets below.

    AbeSim's poses leave items a few centimetres above their shelf or sunk a
    little into it; either way the item's box is moved so its bottom rests
    GAP above that support.
    """
    c = kitchen.client
    bodies = sorted((body_aabb(c, it.body)[0][2], it.body) for it in kitchen.items.values())
    for _, body in bodies:
        lo = body_aabb(c, body)[0]
        pos, orn = c.getBasePositionAndOrientation(body)
        c.setCollisionFilterGroupMask(body, -1, 0, 0)
        hit = c.rayTest([pos[0], pos[1], pos[2]], [pos[0], pos[1], -1.0])[0]
        c.setCollisionFilterGroupMask(body, -1, ITEM_GROUP, ITEM_MASK)
        if hit[0] < 0:
            continue
        shift = hit[3][2] + GAP - lo[2]
        c.resetBasePositionAndOrientation(body, [pos[0], pos[1], pos[2] + shift], orn)


def survey(scene: Scene) -> Survey:
    with Kitchen(scene, settle_s=0.0) as kitchen:
        c = kitchen.client
        _lower(kitchen)
        for it in kitchen.items.values():
            c.changeDynamics(it.body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP)
        for _ in range(round(SETTLE_S / kitchen.tick_seconds)):
            kitchen.tick()
        state = kitchen.snapshot()
        poses: dict[str, tuple[Vec3, Quat]] = {}
        for name, it in kitchen.items.items():
            pose = it.model_pose(c)
            poses[name] = (pose.pos, pose.orn)
    return Survey({n: s.at for n, s in state.items.items()}, poses)
