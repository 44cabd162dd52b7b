"""Reading the kitchen back from physics, and finding free space in it.

`snapshot` uses only what pybullet reports now (base poses, AABBs, joint
positions and the list of constraints) plus the fixed shape model from
`sim.layout`; it never consults what a skill meant to do. That way a skill
that silently failed (an item that rolled away, a door that stuck) shows up
as a mismatch instead of being papered over.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from sim.bodies import body_aabb, link_frame
from sim.geometry import (
    Pose,
    Quat,
    Vec3,
    planar_distance,
    quat_conj,
    quat_mul,
    quat_yaw,
    rotated_half_extents,
    up_alignment,
)
from sim.layout import ItemGeometry, Level, find_spot, holding_box
from world.state import AABB, FixtureState, ItemState, RobotState, WorldState

if TYPE_CHECKING:
    from sim.handles import KitchenHandles

OPEN_FRACTION = 0.03  # a door further open than this is "open" (ajar counts)
AT_RADIUS = 0.3  # the base is "at" a fixture within this distance of its standing spot


def container_frame(k: KitchenHandles, name: str) -> Pose | None:
    """The frame a container's interior and levels are given in.

    A drawer's interior rides on its link, a vessel's on the vessel; other
    fixtures use their base. None for an unknown name or a non-vessel item.
    """
    fb = k.fixtures.get(name)
    if fb is not None:
        door = fb.geom.door
        if door is not None and door.carries_contents and fb.door_joint is not None:
            return link_frame(k.client, fb.body, fb.door_joint)
        return fb.pose
    it = k.items.get(name)
    if it is not None and it.geom.vessel:
        return it.pose(k.client)
    return None


def grasps(k: KitchenHandles) -> dict[str, str]:
    """item -> hand, from the constraints whose parent is a hand body."""
    c = k.client
    hand_of = {(h.body, h.link): n for n, h in k.hands.items()}
    item_of = {it.body: n for n, it in k.items.items()}
    held: dict[str, str] = {}
    for i in range(c.getNumConstraints()):
        info = c.getConstraintInfo(c.getConstraintUniqueId(i))
        parent, child = (info[0], info[1]), info[2]
        if parent in hand_of and child in item_of:
            held[item_of[child]] = hand_of[parent]
    return held


def local_half(geom: ItemGeometry, rel: Quat) -> Vec3:
    """Half extents, in a container's frame, of an item turned by `rel` in it."""
    if geom.shape == "sphere":
        return geom.half
    if geom.shape == "vessel" and abs(up_alignment(rel)) > 0.98:
        return geom.half  # a cylinder standing up: yaw does not matter
    return rotated_half_extents(rel, geom.half)


def _locate(
    k: KitchenHandles,
    name: str,
    poses: dict[str, Pose],
    aabbs: dict[str, AABB],
    frames: dict[str, Pose],
    reach: Containers,
) -> str | None:
    """The innermost container whose interior holds the item's centre."""
    pos = poses[name].pos
    bottom = aabbs[name][0][2]
    best: str | None = None
    best_volume = float("inf")
    vessels, fixtures = reach
    for vname in _around(pos, vessels):
        if vname == name:
            continue
        vpose = poses[vname]
        if up_alignment(vpose.orn) < 0.7:
            continue  # a toppled vessel holds nothing
        interior = k.items[vname].geom.interior
        if not interior.contains(vpose.inverse_apply(pos), margin=0.005):
            continue
        if bottom < aabbs[vname][0][2] - 0.005:
            continue  # it reaches below the vessel: it is around it, not in it
        if interior.volume < best_volume:
            best, best_volume = vname, interior.volume
    if best is not None:
        return best
    for fname in _around(pos, fixtures):
        if k.fixtures[fname].geom.holds(frames[fname].inverse_apply(pos), margin=0.01):
            return fname
    return None


def _around(pos: Vec3, boxes: BoxTable) -> list[str]:
    """The names (in order) whose box holds `pos`: inside_box, for all at once."""
    names, lo, hi = boxes
    if not names:
        return []
    p = np.asarray(pos[:3], dtype=float)
    return [names[i] for i in np.flatnonzero(np.all((lo <= p) & (p <= hi), axis=1))]


def _table(boxes: list[tuple[str, AABB]]) -> BoxTable:
    names = [n for n, _ in boxes]
    lo = np.array([b[0] for _, b in boxes], dtype=float).reshape(-1, 3)
    hi = np.array([b[1] for _, b in boxes], dtype=float).reshape(-1, 3)
    return names, lo, hi


# The vessels and the fixtures, in order, each with the world box around what it
# may hold (`holding_box`): the cheap test that leaves out, before the exact one
# in a body's frame, the containers far away (a 400-item kitchen has 160
# fixtures; the look took half a second). As (names, lows, highs): every item
# is tested against all boxes at once (56,000 tests a look at 400 items).
BoxTable = tuple[list[str], np.ndarray, np.ndarray]
Containers = tuple[BoxTable, BoxTable]


def snapshot(k: KitchenHandles) -> WorldState:
    """The WorldState read back from physics (see the module docstring)."""
    c = k.client
    held = grasps(k)
    poses = {n: it.pose(c) for n, it in k.items.items()}
    aabbs: dict[str, AABB] = {n: body_aabb(c, it.body) for n, it in k.items.items()}
    frames: dict[str, Pose] = {}
    for n in k.fixtures:
        frame = container_frame(k, n)
        assert frame is not None
        frames[n] = frame
    reach: Containers = (
        _table([(n, holding_box((it.geom.interior,), poses[n]))
                for n, it in k.items.items() if it.geom.vessel]),
        _table([(n, holding_box(fb.geom.regions or (fb.geom.interior,), frames[n]))
                for n, fb in k.fixtures.items()]))
    items: dict[str, ItemState] = {}
    for n, it in k.items.items():
        hand = held.get(n)
        at = None if hand is not None else _locate(k, n, poses, aabbs, frames, reach)
        items[n] = ItemState(
            name=n, kind=it.spec.kind, at=at, held_by=hand, position=poses[n].pos,
            aabb=aabbs[n], properties=dict(it.spec.properties),
            temperature=round(k.heat.of(n), 2),
            origin=it.spec.origin,
        )
    fixtures: dict[str, FixtureState] = {}
    for n, fb in k.fixtures.items():
        door = k.joint_value(n, "door")
        knob = k.joint_value(n, "knob")
        fraction = None
        if door is not None and fb.geom.door is not None:
            fraction = door / fb.geom.door.open_value
        on = None
        if knob is not None and fb.geom.knob is not None:
            on = knob > fb.geom.knob.on_value / 2
        fixtures[n] = FixtureState(
            name=n, kind=fb.spec.kind, opens=fb.door_joint is not None,
            switchable=fb.knob_joint is not None,
            open=None if fraction is None else fraction > OPEN_FRACTION,
            on=on, position=fb.pose.pos, door_joint=door, capacity=fb.spec.capacity,
            door_fraction=fraction,
        )
    base = k.base_reading()
    at_fixture: str | None = None
    nearest = AT_RADIUS
    for n, fb in k.fixtures.items():
        d = planar_distance(base.pos, (fb.standing[0], fb.standing[1], 0.0))
        if d <= nearest:
            at_fixture, nearest = n, d
    by_hand = {h: i for i, h in held.items()}
    robot = RobotState(at=at_fixture, left=by_hand.get("left"), right=by_hand.get("right"),
                       position=base.pos, yaw=quat_yaw(base.orn))
    return WorldState(sim_time=k.sim_time, robot=robot, items=items, fixtures=fixtures)


def container_levels(k: KitchenHandles, name: str) -> tuple[Level, ...]:
    fb = k.fixtures.get(name)
    if fb is not None:
        return fb.geom.levels
    it = k.items.get(name)
    if it is not None and it.geom.vessel:
        return (it.geom.level,)
    return ()


def obstacles(k: KitchenHandles, frame: Pose, exclude: set[str]) -> list[tuple[Vec3, Vec3]]:
    """Every free item's bounding box in `frame` (callers filter by region)."""
    c = k.client
    inv = quat_conj(frame.orn)
    boxes: list[tuple[Vec3, Vec3]] = []
    for n, it in k.items.items():
        if n in exclude:
            continue
        pose = it.pose(c)
        center = frame.inverse_apply(pose.pos)
        half = local_half(it.geom, quat_mul(inv, pose.orn))
        boxes.append((
            (center[0] - half[0], center[1] - half[1], center[2] - half[2]),
            (center[0] + half[0], center[1] + half[1], center[2] + half[2]),
        ))
    return boxes


def _holders(k: KitchenHandles, name: str) -> set[str]:
    """The vessels an item stands in (a bowl in a bowl): their boxes enclose it, so
    as obstacles they would leave no room in it."""
    it = k.items.get(name)
    if it is None:
        return set()
    c = k.client
    pos = it.pose(c).pos
    return {n for n, v in k.items.items() if n != name and v.geom.vessel
            and v.geom.interior.contains(v.pose(c).inverse_apply(pos), margin=0.005)}


PLACE_CLEARANCE = 0.05  # m a placed item keeps from a level's edges: a load lags its hand, and a
# level's edge can be a wall's inner face (a drawer tray's front is inside its panel)


MIN_CLEARANCE = 0.01  # m: where nothing fits with PLACE_CLEARANCE (a big bowl in a fridge)


def _doors_in_the_way(k: KitchenHandles, fixture: str, frame: Pose
                      ) -> list[tuple[Vec3, Vec3]]:
    """The fixture's doors (every moving link) as obstacles reaching all the way
    back through it: a load goes in from the front, so no spot behind a door's
    span will do. (AbeSim's fridge has a fridge and a freezer side, one door
    each: a bowl set half behind the shut freezer door would hit it going in.)"""
    fb = k.fixtures[fixture]
    c = k.client
    boxes: list[tuple[Vec3, Vec3]] = []
    inner_front = max((lv.y1 for lv in fb.geom.levels), default=fb.geom.front())
    door = fb.geom.door
    tray = fb.door_joint if door is not None and door.carries_contents else None
    for link in range(c.getNumJoints(fb.body)):
        if link == tray:
            continue  # a drawer: the tray is the way in
        lo, hi = c.getAABB(fb.body, link)
        corners = [frame.inverse_apply((x, y, z)) for x in (lo[0], hi[0])
                   for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        llo = tuple(min(p[i] for p in corners) for i in range(3))
        lhi = tuple(max(p[i] for p in corners) for i in range(3))
        if lhi[1] < inner_front:
            continue  # not across the front: inside (a shelf), or a drawer's tray
        boxes.append(((llo[0], -10.0, llo[2]), (lhi[0], lhi[1], lhi[2])))
    return boxes


def _inset(level: Level, by: float) -> Level:
    """A level shrunk by `by` on every side (unchanged where that leaves no room)."""
    if level.x1 - level.x0 <= 2 * by or level.y1 - level.y0 <= 2 * by:
        return level
    return replace(level, x0=level.x0 + by, x1=level.x1 - by, y0=level.y0 + by, y1=level.y1 - by)


def find_placement(
    k: KitchenHandles,
    destination: str,
    geom: ItemGeometry,
    orientations: Sequence[float | Quat],
    exclude: set[str] | None = None,
    start: bool = False,
    prefer: tuple[float, float] | None = None,
) -> Pose | None:
    """A world pose for an item of `geom` resting in/on `destination`.

    `orientations` are the item's candidate orientations in the container's
    frame (a float is a yaw), tried in order on each level. The returned pose
    leaves a small gap under the item (2 mm when building, 8 mm for a place,
    which then drops it) and overlaps no other item's bounding box.
    """
    frame = container_frame(k, destination)
    if frame is None:
        return None
    if destination in k.items and up_alignment(frame.orn) < 0.95:
        return None  # a tipped-over vessel has no inside to put things in
    skip = set(exclude or ())
    skip.add(destination)
    skip |= _holders(k, destination)
    boxes = obstacles(k, frame, skip)
    quats: list[Quat] = []
    for o in orientations:
        if isinstance(o, float | int):
            from sim.geometry import yaw_quat

            quats.append(yaw_quat(float(o)))
        else:
            quats.append(o)
    drop = 0.002 if start else 0.008
    fb = k.fixtures.get(destination)
    insets = (PLACE_CLEARANCE, MIN_CLEARANCE) if not start and fb is not None else (0.0,)
    levels = container_levels(k, destination)
    if not start and fb is not None:
        boxes = boxes + _doors_in_the_way(k, destination, frame)
    for inset, level in ((i, lv) for i in insets for lv in levels):
        level = _inset(level, inset) if inset else level  # wide loads: closer to the walls
        near = prefer
        if near is None and (fb is None or fb.geom.surface):
            # vessels fill from the middle; worktops from the front centre
            near = (0.0, 0.0) if fb is None else ((level.x0 + level.x1) / 2, level.y1)
        for q in quats:
            half = local_half(geom, q)
            spot = find_spot(level, half, boxes, prefer=near)
            if spot is not None:
                local = Pose((spot[0], spot[1], level.z + half[2] + drop), q)
                return frame.compose(local)
    return None
