"""The shape model of an AbeSim URDF, measured from the loaded body.

Skills, perception and placement work on `sim.layout`'s geometry records
(levels to set things on, regions that count as inside, a door's hinge and
handle, a knob); for a primitive kind those come from its name, for an
AbeSim model they are measured here: once the URDF is loaded far from the
room with no rotation, the links AbeSim's knowledge names (`containment`
links and heights, `clopening` doors and handles, `turning` knobs) are read
with AABBs and rays, so the numbers are the model's own and never a second
hand-written copy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pybullet as p

from sim.bodies import body_aabb
from sim.geometry import Pose, Quat, Vec3, rotate
from sim.layout import (
    KNOB_ON,
    RGBA,
    Box,
    DoorGeometry,
    FixtureGeometry,
    ItemGeometry,
    KnobGeometry,
    Level,
    fixture_family,
)
from sim.models import TypeKnowledge
from sim.quiet import quiet_native_output

# Where a model is loaded to be measured: out of the room and of every other body.
MEASURE_AT: Vec3 = (60.0, 60.0, 30.0)
MARGIN = 0.03  # footprints keep this far from a shelf's edges
GRIP_OUT = 0.03  # a hand takes a handle this far in front of its link frame


def load_model(client: Any, path: str, fixed: bool, merge: bool = True) -> int:
    """Load a URDF at the measuring spot, unrotated; the caller moves it into place.

    With `merge`, links welded by fixed joints become one body: a multibody
    of welded links sags through shelves and costs solver rows per weld (a
    kitchen of AbeSim's fixtures without items ticked 2.8x faster merged).
    Measuring needs the links by name, so it loads unmerged.
    """
    flags = p.URDF_USE_MATERIAL_COLORS_FROM_MTL | p.URDF_ENABLE_CACHED_GRAPHICS_SHAPES
    if merge:
        flags |= p.URDF_MERGE_FIXED_LINKS
    with quiet_native_output():  # the merge prints a line per link
        return int(client.loadURDF(path, list(MEASURE_AT), [0, 0, 0, 1], useFixedBase=fixed,
                                   flags=flags))


def link_names(client: Any, body: int) -> dict[str, int]:
    names = {client.getBodyInfo(body)[0].decode(): -1}
    for j in range(client.getNumJoints(body)):
        names[client.getJointInfo(body, j)[12].decode()] = j
    return names


def _local(v: Any) -> Vec3:
    return (float(v[0]) - MEASURE_AT[0], float(v[1]) - MEASURE_AT[1], float(v[2]) - MEASURE_AT[2])


def _box(lo: Vec3, hi: Vec3) -> Box:
    return Box(tuple((hi[i] - lo[i]) / 2 for i in range(3)),  # type: ignore[arg-type]
               tuple((hi[i] + lo[i]) / 2 for i in range(3)))  # type: ignore[arg-type]


def _ray_z(client: Any, body: int, x: float, y: float, z_from: float, z_to: float
           ) -> float | None:
    """Local z where a vertical ray at local (x, y) first meets `body`, or None."""
    ox, oy, oz = MEASURE_AT
    hit = client.rayTest([x + ox, y + oy, z_from + oz], [x + ox, y + oy, z_to + oz])[0]
    if hit[0] != body:
        return None
    return float(hit[3][2]) - oz


def _level(client: Any, body: int, link: int, height: float) -> tuple[Level, Box] | None:
    """The level on top of a containment link and the region above it."""
    a, b = client.getAABB(body, link)
    lo, hi = _local(a), _local(b)
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    top = _ray_z(client, body, cx, cy, hi[2] + 0.05, lo[2] - 0.05)
    if top is None:
        return None
    ceiling = _ray_z(client, body, cx, cy, top + 0.01, top + height)
    room = (ceiling - top - 0.01) if ceiling is not None else height
    level = Level(lo[0] + MARGIN, hi[0] - MARGIN, lo[1] + MARGIN, hi[1] - MARGIN, top, room)
    region = _box((lo[0], lo[1], top - 0.02), (hi[0], hi[1], top + room))
    return level, region


def _door(client: Any, body: int, names: dict[str, int], clopening: dict[str, Any],
          door: str) -> tuple[int, DoorGeometry] | None:
    joint = names.get(door)
    if joint is None or joint < 0:
        return None
    info = client.getJointInfo(body, joint)
    if info[2] not in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC):
        return None
    lower, upper = float(info[8]), float(info[9])
    wanted = float((clopening.get("openingAngle") or {}).get(door, upper or lower))
    open_value = min(max(wanted, lower), upper) if upper > lower else wanted
    state = client.getLinkState(body, joint, computeForwardKinematics=1)
    frame = Pose(_local(state[4]), tuple(state[5]))  # type: ignore[arg-type]
    handle_link = names.get(str((clopening.get("handle") or {}).get(door, "")), joint)
    hstate = client.getLinkState(body, handle_link, computeForwardKinematics=1)
    grip = frame.inverse_apply(_local(hstate[4]))
    grip = (grip[0], grip[1] + GRIP_OUT, grip[2])
    return joint, DoorGeometry(
        joint="hinge" if info[2] == p.JOINT_REVOLUTE else "slide",
        origin=frame.pos, axis=tuple(float(v) for v in info[13]),  # type: ignore[arg-type]
        open_value=open_value, boxes=(), handle=grip)


def _knob(client: Any, body: int, names: dict[str, int], turning: dict[str, Any]
          ) -> tuple[int, KnobGeometry] | None:
    for link in turning.get("links") or ():
        joint = names.get(str(link))
        if joint is None or joint < 0:
            continue
        info = client.getJointInfo(body, joint)
        if info[2] != p.JOINT_REVOLUTE:
            continue
        state = client.getLinkState(body, joint, computeForwardKinematics=1)
        axis = rotate(tuple(state[5]), tuple(float(v) for v in info[13]))  # type: ignore[arg-type]
        on = min(KNOB_ON, float(info[9])) if info[9] > info[8] else KNOB_ON
        return joint, KnobGeometry(origin=_local(state[4]), axis=axis, on_value=on)
    return None


def joint_index(client: Any, body: int, joint_name: str | None) -> int | None:
    if joint_name is None:
        return None
    for j in range(client.getNumJoints(body)):
        if client.getJointInfo(body, j)[1].decode() == joint_name:
            return j
    return None


def measure_fixture(client: Any, body: int, known: TypeKnowledge, opens: bool,
                    switchable: bool) -> tuple[FixtureGeometry, str | None, str | None]:
    """A fixture's geometry from its model loaded unmerged, with the names of its
    door and knob joints.

    The door is the one in front of the first containment link (the fridge's,
    not the freezer's); `opens`/`switchable` say whether the scene uses them.
    """
    names = link_names(client, body)
    containment = known.section("containment")
    heights = containment.get("height") or {}
    levels: list[Level] = []
    regions: list[Box] = []
    for link in containment.get("links") or ():
        index = names.get(str(link))
        if index is None:
            continue
        found = _level(client, body, index, float(heights.get(link, 0.5)))
        if found is not None:
            levels.append(found[0])
            regions.append(found[1])
    lo, hi = (_local(v) for v in body_aabb(client, body))
    bounds = _box(lo, hi)
    if not regions:  # a model that holds nothing: its top, so the geometry stays usable
        top = Level(lo[0] + MARGIN, hi[0] - MARGIN, lo[1] + MARGIN, hi[1] - MARGIN, hi[2], 0.5)
        levels.append(top)
        regions.append(_box((lo[0], lo[1], hi[2] - 0.02), (hi[0], hi[1], hi[2] + 0.5)))
    door_joint = knob_joint = None
    door: DoorGeometry | None = None
    knob: KnobGeometry | None = None
    clopening = known.section("clopening")
    doors_by_link = containment.get("door") or {}
    first = next((doors_by_link[str(link)] for link in containment.get("links") or ()
                  if str(link) in doors_by_link), None)
    door_names = [first] if first else []
    door_names += [d for d in clopening.get("clopenableLinks") or () if d not in door_names]
    if opens:
        for name in door_names:
            found_door = _door(client, body, names, clopening, str(name))
            if found_door is not None:
                door_joint, door = found_door
                break
    if switchable:
        found_knob = _knob(client, body, names, known.section("turning"))
        if found_knob is not None:
            knob_joint, knob = found_knob
    family = fixture_family(known.kind)
    interior = _box(tuple(min(r.lo[i] for r in regions) for i in range(3)),  # type: ignore[arg-type]
                    tuple(max(r.hi[i] for r in regions) for i in range(3)))  # type: ignore[arg-type]
    geom = FixtureGeometry(
        family=family, size=tuple(2 * h for h in bounds.half),  # type: ignore[arg-type]
        carcass=(), interior=interior, levels=tuple(levels), door=door, knob=knob,
        color=(0.8, 0.8, 0.8, 1.0), surface=family == "counter", regions=tuple(regions),
        bounds=bounds, model=str(known.urdf))
    name_of = {j: client.getJointInfo(body, j)[1].decode() for j in (door_joint, knob_joint)
               if j is not None}
    return geom, name_of.get(door_joint), name_of.get(knob_joint)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Visual:
    """One mesh of a model's look, placed in the item frame (the box's centre)."""

    mesh: str
    scale: Vec3
    pos: Vec3
    orn: Quat
    rgba: RGBA


def measure_item(client: Any, body: int, known: TypeKnowledge
                 ) -> tuple[ItemGeometry, tuple[Visual, ...]]:
    """An item's bounding box about its centre, a vessel's inside, and its meshes.

    The item is then built with a primitive collision shape of that box (or a
    hollow vessel of it) and the model's meshes as its look: AbeSim's item
    meshes as collision shapes tip, roll and sink into shelves (their hulls
    and inertias are made for kinematic handling), while a box rests where it
    is put. `offset` is the box centre in the URDF's frame, to read and write
    AbeSim's poses.
    """
    lo, hi = (_local(v) for v in body_aabb(client, body))
    box = _box(lo, hi)
    hx, hy, hz = box.half
    cx, cy, cz = box.center
    mass = float(client.getDynamicsInfo(body, -1)[0]) or 0.1
    visuals: list[Visual] = []
    for data in client.getVisualShapeData(body):
        if data[2] != p.GEOM_MESH:
            continue
        link_pose = Pose(MEASURE_AT)
        if data[1] >= 0:
            state = client.getLinkState(body, data[1], computeForwardKinematics=1)
            link_pose = Pose(tuple(state[4]), tuple(state[5]))  # type: ignore[arg-type]
        world = link_pose.compose(Pose(tuple(data[5]), tuple(data[6])))  # type: ignore[arg-type]
        pos = _local(world.pos)
        visuals.append(Visual(data[4].decode(), tuple(data[3]),  # type: ignore[arg-type]
                              (pos[0] - cx, pos[1] - cy, pos[2] - cz), world.orn,
                              tuple(data[7])))  # type: ignore[arg-type]
    color: RGBA = visuals[0].rgba if visuals else (0.8, 0.8, 0.8, 1.0)
    if not known.flags.get("canContain"):
        return ItemGeometry("box", box.half, mass, color, offset=box.center,
                            model=str(known.urdf)), tuple(visuals)
    floor = _ray_z(client, body, cx, cy, hi[2] + 0.05, lo[2] - 0.01)
    bottom = min(max((floor - lo[2]) if floor is not None else 0.0, 0.008), hz)
    wall = max(0.006, 0.06 * min(hx, hy))
    return ItemGeometry("vessel", box.half, mass, color, wall=wall, bottom=bottom,
                        offset=box.center, model=str(known.urdf)), tuple(visuals)
