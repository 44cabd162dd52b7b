"""Where the fixtures stand, and how big the room is: the kitchen's floor plan.

A scene names fixtures, rarely places. Small kitchens keep AbeSim's floor
plan (the first fixture of each family in its default slot, further ones
along the walls), so the paper's scenarios happen where they always did. A
kitchen that outgrows its walls gets islands: pairs of back-to-back rows with
aisles wide enough to stand in, filled row by row, and the room grows (east
and south, whichever keeps it squarer) until every fixture has a place.

Reachable means this: the robot's base has no collision shape and Navigate
drives in a straight line to a fixture's standing pose
(`FixtureGeometry.standing_pose`), so a fixture can be worked at when the
floor in front of it (`FixtureGeometry.footprint`, its standing zone) is
inside the room and under no other fixture. Every fixture this module places
keeps its footprint, zone included, clear of every other footprint; fixtures a
scene places itself (`pose`) are taken as written, unless they overlap another
one or the spot the robot would stand on is inside another fixture: such a
scene cannot be built, and `SceneLayoutError` names the fixture and why.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from sim.geometry import Pose, quat_yaw
from sim.layout import STANDING_ZONE, FixtureGeometry, SceneLayoutError
from world.scene import FixtureSpec

Room = tuple[float, float, float, float]  # x0, x1, y0, y1
Rect = tuple[float, float, float, float]

# The kitchen's floor plan, after AbeSim's default scene (x: north wall at -4.8).
DEFAULT_ROOM: Room = (-4.8, 4.8, -5.6, 5.5)
DEFAULT_POSES: dict[str, tuple[float, float, float]] = {
    "counter": (0.0, -4.5, 0.0),
    "cabinet": (0.0, 4.5, math.pi),
    "fridge": (-3.6, 1.0, -math.pi / 2),
    "oven": (-4.0, -2.2, -math.pi / 2),
    "drawer": (2.0, -4.5, 0.0),
}
# Walls that extra fixtures may stand against: (axis the wall runs along, the
# wall line's coordinate, yaw that turns a fixture's front into the room).
WALLS: tuple[tuple[str, float, float], ...] = (
    ("x", -4.8, 0.0),
    ("x", 4.8, math.pi),
    ("y", -4.4, -math.pi / 2),
    ("y", 4.6, math.pi / 2),
)
MAX_ROOM_SIDE = 200.0  # metres; a kitchen that needs more is not a kitchen
ROOM_MARGIN = 0.3  # floor drawn beyond the outermost footprint
ROBOT_RADIUS = 0.25  # the base's column (sim.bodies.robot_base)
ROBOT_HEIGHT = 1.3  # a fixture higher than this above the floor is no obstacle to it
END_AISLE = 1.2  # m of floor left at each end of an island: the way round it to the next aisle
OVERLAP_TOLERANCE = 0.02  # metres two placed bodies may touch by (AbeSim's models do)


@dataclass(frozen=True)
class FloorPlan:
    """The room (floor drawn, layout bounds) and every fixture's floor pose."""

    room: Room
    poses: dict[str, Pose]


def resolve_fixture_poses(
    fixtures: Iterable[FixtureSpec], geometries: dict[str, FixtureGeometry]
) -> dict[str, Pose]:
    """Every fixture's floor pose (see `plan_floor`)."""
    return plan_floor(fixtures, geometries).poses


def plan_floor(
    fixtures: Iterable[FixtureSpec], geometries: dict[str, FixtureGeometry]
) -> FloorPlan:
    """Every fixture's floor pose: its own `pose`, else its family's default
    slot (first come, first served), else the first free spot along a wall of
    the default room, else a place in an island row of a room grown to fit.
    Raises SceneLayoutError for fixtures placed by the scene that block each
    other."""
    specs = list(fixtures)
    poses: dict[str, Pose] = {}
    for spec in specs:
        if spec.pose is not None:
            x, y, yaw = spec.pose
            poses[spec.name] = Pose.planar(x, y, yaw)
    _check_placed(specs, geometries, poses)
    occupied = [geometries[n].footprint(p) for n, p in poses.items()]
    taken: set[str] = set()
    pending: list[FixtureSpec] = []
    for spec in specs:
        if spec.name in poses:
            continue
        geom = geometries[spec.name]
        fam = geom.family
        slot = DEFAULT_POSES.get(fam)
        if slot is not None and fam not in taken:
            pose = Pose.planar(*slot)
            fp = geom.footprint(pose)
            taken.add(fam)  # a slot an explicit pose sits on stays taken
            if not any(_overlaps(fp, o) for o in occupied):
                poses[spec.name] = pose
                occupied.append(fp)
                continue
        pending.append(spec)
    islands: list[FixtureSpec] = []
    no_wall: set[tuple[float, ...]] = set()  # shapes the walls have no room for
    for spec in pending:
        geom = geometries[spec.name]
        shape = (*geom.extent(), geom.size[1])
        wall = None if shape in no_wall else _wall_spot(geom, occupied)
        if wall is None:  # (walls only fill up: the next of this shape fits no better)
            no_wall.add(shape)
            islands.append(spec)
            continue
        poses[spec.name] = wall
        occupied.append(geom.footprint(wall))
    room = _room_around(DEFAULT_ROOM, occupied)
    if islands:
        room = _lay_islands(islands, geometries, poses, occupied, room)
    return FloorPlan(room, poses)


# ---------------------------------------------------------------- scene poses


def _check_placed(specs: Sequence[FixtureSpec], geometries: dict[str, FixtureGeometry],
                  poses: dict[str, Pose]) -> None:
    """Fixtures the scene places itself must neither overlap each other nor stand
    where the robot has to stand to reach another one."""
    z = {s.name: s.z for s in specs}
    boxes = {n: (geometries[n].body_rect(p), *geometries[n].z_range(z[n]))
             for n, p in poses.items()}
    names = list(poses)
    for i, a in enumerate(names):
        ra, za0, za1 = boxes[a]
        for b in names[i + 1:]:
            rb, zb0, zb1 = boxes[b]
            depth = min(ra[1], rb[1]) - max(ra[0], rb[0]), min(ra[3], rb[3]) - max(ra[2], rb[2])
            if min(*depth, min(za1, zb1) - max(za0, zb0)) > OVERLAP_TOLERANCE:
                raise SceneLayoutError(b, (
                    f"fixture {b!r} overlaps fixture {a!r} where the scene places them "
                    f"({_pose_text(poses[b])} and {_pose_text(poses[a])}): move one of them"))
    for a in names:
        sx, sy, _ = geometries[a].standing_pose(poses[a])
        for b in names:
            rb, zb0, _ = boxes[b]
            if b == a or zb0 > ROBOT_HEIGHT:
                continue
            r = ROBOT_RADIUS - OVERLAP_TOLERANCE
            if rb[0] < sx + r and sx - r < rb[1] and rb[2] < sy + r and sy - r < rb[3]:
                raise SceneLayoutError(a, (
                    f"fixture {a!r} cannot be reached: the robot stands at "
                    f"({sx:.2f}, {sy:.2f}) to work at it, and fixture {b!r} stands there "
                    f"({_pose_text(poses[b])}): move one of them or leave a `pose` out"))


def _pose_text(pose: Pose) -> str:
    return f"[{pose.pos[0]:g}, {pose.pos[1]:g}, {quat_yaw(pose.orn):.2f}]"


# ---------------------------------------------------------------- walls


def _overlaps(a: Rect, b: Rect) -> bool:
    return a[0] < b[1] and b[0] < a[1] and a[2] < b[3] and b[2] < a[3]


def _wall_spot(geom: FixtureGeometry, occupied: Sequence[Rect]) -> Pose | None:
    """The free place along a wall of the default room nearest to the wall's
    middle, or None."""
    x0, x1, y0, y1 = DEFAULT_ROOM
    d = geom.size[1]
    for along, line, yaw in WALLS:
        inward = 1.0 if line < 0 else -1.0
        if along == "x":
            lo, hi, fixed = x0, x1, line + inward * d / 2
        else:
            lo, hi, fixed = y0, y1, line + inward * d / 2
        mid = (lo + hi) / 2
        # the footprint at the wall's middle, slid along it (4 corners once, not per spot)
        probe = geom.footprint(Pose.planar(mid, fixed, yaw) if along == "x"
                               else Pose.planar(fixed, mid, yaw))
        for off in _WALL_OFFSETS:
            s = mid + off
            fp = ((probe[0] + off, probe[1] + off, probe[2], probe[3]) if along == "x"
                  else (probe[0], probe[1], probe[2] + off, probe[3] + off))
            if fp[0] < x0 or fp[1] > x1 or fp[2] < y0 or fp[3] > y1:
                continue
            if not any(_overlaps(fp, o) for o in occupied):
                return Pose.planar(s, fixed, yaw) if along == "x" else Pose.planar(fixed, s, yaw)
    return None


_WALL_OFFSETS = sorted((k * 0.1 for k in range(-60, 61)), key=abs)  # nearest the middle first


def _room_around(room: Room, rects: Iterable[Rect]) -> Room:
    """The room grown to hold every footprint (a scene's own poses may lie outside)."""
    x0, x1, y0, y1 = room
    for r in rects:
        x0, x1 = min(x0, r[0] - ROOM_MARGIN), max(x1, r[1] + ROOM_MARGIN)
        y0, y1 = min(y0, r[2] - ROOM_MARGIN), max(y1, r[3] + ROOM_MARGIN)
    return x0, x1, y0, y1


# ---------------------------------------------------------------- islands


def _lay_islands(specs: list[FixtureSpec], geometries: dict[str, FixtureGeometry],
                 poses: dict[str, Pose], occupied: list[Rect], room: Room) -> Room:
    """Place `specs` in island rows, growing the room until all have a place.

    An island is a band of the room `pitch` deep: a row facing south (-y) and a
    row facing north (+y), back to back on the band's middle line, each with
    its standing zone inside the band; bands stack from the room's south
    edge, so an aisle is two standing zones wide, and an island ends
    END_AISLE short of the room's sides, so the robot can go round it (its
    fixtures stand a hand's width apart: no way through). Each row is filled
    west to east, skipping what already stands there (the walls' fixtures and their
    zones); the room grows east, or south by one band, whichever keeps it
    squarer, while fixtures are left over.
    """
    depth = max(_depth(geometries[s.name]) for s in specs)
    pitch = 2 * (STANDING_ZONE + depth)
    queue = list(specs)
    room = _presize(room, occupied, sum(_width(geometries[s.name]) + 0.2 for s in specs)
                    * pitch / 2, pitch)
    while True:
        queue = _fill(queue, geometries, poses, occupied, room, depth, pitch)
        if not queue:
            return room
        x0, x1, y0, y1 = room
        width, height = x1 - x0, y1 - y0
        rows = 2 * max(1, int(height / pitch))
        needed = sum(_width(geometries[s.name]) + 0.2 for s in queue)
        if width <= height:  # a band's depth at a time, or what the rest needs
            room = (x0, x1 + max(1.0, min(pitch, needed / rows + 0.5)), y0, y1)
        else:
            room = (x0, x1, y0 - pitch, y1)
        if max(room[1] - room[0], room[3] - room[2]) > MAX_ROOM_SIDE:
            first = queue[0].name
            raise SceneLayoutError(first, (
                f"fixture {first!r} has no place: {len(specs)} fixtures beyond the walls "
                f"would need a room more than {MAX_ROOM_SIDE:g} m across"))


def _presize(room: Room, occupied: Sequence[Rect], area: float, pitch: float) -> Room:
    """The room grown at once to about the floor the islands need (`area`) beside
    what stands already, a square as near as whole bands allow: growing a step
    at a time refills every row each step."""
    x0, x1, y0, y1 = room
    used = sum((r[1] - r[0]) * (r[3] - r[2]) for r in occupied)
    want = 1.25 * (used + area)  # aisles' ends, rows' ends, the walls' corners
    if (x1 - x0) * (y1 - y0) >= want:
        return room
    side = math.sqrt(want)
    bands = max(0, math.ceil((side - (y1 - y0)) / pitch))
    y0 -= bands * pitch
    x1 = max(x1, x0 + want / (y1 - y0))
    return x0, x1, y0, y1


def _depth(geom: FixtureGeometry) -> float:
    _, _, back, front = geom.extent()
    return front - back


def _width(geom: FixtureGeometry) -> float:
    x0, x1, _, _ = geom.extent()
    return x1 - x0


def _fill(queue: list[FixtureSpec], geometries: dict[str, FixtureGeometry],
          poses: dict[str, Pose], occupied: list[Rect], room: Room, depth: float,
          pitch: float) -> list[FixtureSpec]:
    """Fill every island row of `room` from `queue` in order (a fixture too wide
    for what is left of a row lets narrower ones after it try); the rest."""
    x0, x1, y0, y1 = room
    yb = y0
    while queue and yb + pitch <= y1 + 1e-9:
        spine = yb + STANDING_ZONE + depth
        band = [o for o in occupied if o[2] < yb + pitch and o[3] > yb]
        for yaw in (math.pi, 0.0):  # the south-facing row, then the north-facing one
            cursor = x0 + END_AISLE
            left: list[FixtureSpec] = []
            for spec in queue:
                geom = geometries[spec.name]
                _, _, back, _ = geom.extent()
                y = spine + back if yaw else spine - back
                placed = _sweep(geom, y, yaw, cursor, x1 - END_AISLE, band)
                if placed is None:
                    left.append(spec)
                    continue
                pose, fp = placed
                poses[spec.name] = pose
                occupied.append(fp)
                band.append(fp)
                cursor = fp[1]
            queue = left
        yb += pitch
    return queue


def _sweep(geom: FixtureGeometry, y: float, yaw: float, cursor: float, x_end: float,
           obstacles: Sequence[Rect]) -> tuple[Pose, Rect] | None:
    """The westmost free place at or east of `cursor` for a fixture centred at
    `y` facing `yaw`, jumping over obstacles; None past `x_end`."""
    probe = geom.footprint(Pose.planar(0.0, y, yaw))
    while True:
        x = cursor - probe[0]
        fp = (probe[0] + x, probe[1] + x, probe[2], probe[3])
        if fp[1] > x_end + 1e-9:
            return None
        hits = [o for o in obstacles if _overlaps(fp, o)]
        if not hits:
            return Pose.planar(x, y, yaw), fp
        cursor = max(o[1] for o in hits) + 1e-6
