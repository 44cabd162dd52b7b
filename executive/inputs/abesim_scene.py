"""AbeSim scene files (`defaultScene.json`, `saladScene.json`) as scenes.

A scene file is a JSON list of `[Type, name, position, orientation, extras?]`
entries and says nothing about what holds what. Each type's properties come
from AbeSim's own knowledge (`fn` flags: `graspable`, `canContain`,
`clopenable`, `turnable`); what an item rests on or in is read from geometry
once the scene is loaded and has settled (`sim.survey`). Walls, floor,
ceiling, chairs, plants, sinks, tables that hold nothing, and the robots are
never items: they stand as obstacles. A trash can is a fixture even when empty
(it is where waste goes: peel, scraps), turned to face the room when its front
faces a wall (it opens at the top, so any side reaches it). Names stay as written.
JSON has no line per entry that survives reformatting, so problems read
`path: entry N: message`.
"""

from __future__ import annotations

import json
import math
from typing import Any

from executive.errors import InputError
from executive.inputs.validation import describe, did_you_mean
from sim.models import ROBOT_KINDS, TypeKnowledge, knowledge
from sim.survey import survey
from world.scene import FixtureSpec, ItemSpec, PropSpec, Quat, RobotSpec, Scene, Vec3, with_robot

# Immobile kinds that count as a fixture only while something rests on or in them.
FIXTURE_IF_USED = frozenset({"Table"})
# Fixtures that open at the top (AbeSim's heap containers without a door, the trash
# can): reached from whichever side faces the room.
ANY_SIDE = "heap"
NEVER_FIXTURES = frozenset({"Floor", "Ceiling"})


class _Problems:
    def __init__(self, path: str) -> None:
        self.path = path
        self.messages: list[str] = []

    def add(self, entry: int | None, message: str) -> None:
        where = f"{self.path}: entry {entry}: " if entry is not None else f"{self.path}: "
        self.messages.append(where + message)

    def raise_if_any(self) -> None:
        if self.messages:
            raise InputError(self.messages)


def looks_like_scene_file(data: Any) -> bool:
    """AbeSim scene files are lists; world dumps are objects."""
    return isinstance(data, list)


def _numbers(value: Any, n: int) -> bool:
    return (isinstance(value, list) and len(value) == n and all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        for v in value))


def _yaw(q: Quat) -> float:
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _entry(raw: Any, index: int, problems: _Problems, types: dict[str, TypeKnowledge]
           ) -> tuple[str, str, Vec3, Quat, dict[str, Any]] | None:
    if not isinstance(raw, list) or len(raw) not in (4, 5):
        problems.add(index, "an entry is [Type, name, position, orientation] with optional "
                     f"extras, found {describe(raw)}" + (
                         f" of {len(raw)} elements" if isinstance(raw, list) else ""))
        return None
    kind, name, pos, orn = raw[:4]
    extras = raw[4] if len(raw) == 5 else {}
    ok = True
    if not isinstance(kind, str) or not kind:
        problems.add(index, f"the type must be text, found {describe(kind)}")
        ok = False
    elif kind not in types:
        problems.add(index, f"unknown type {kind!r}{did_you_mean(kind, types)}")
        ok = False
    if not isinstance(name, str) or not name:
        problems.add(index, f"the name must be text, found {describe(name)}")
        ok = False
    if not _numbers(pos, 3):
        problems.add(index, f"the position must be [x, y, z], found {describe(pos)}")
        ok = False
    if not _numbers(orn, 4) or math.sqrt(sum(v * v for v in orn)) < 1e-6:
        problems.add(index, f"the orientation must be a quaternion [x, y, z, w], found "
                     f"{describe(orn)}")
        ok = False
    if not isinstance(extras, dict):
        problems.add(index, f"the extras must be a mapping, found {describe(extras)}")
        ok = False
    if not ok:
        return None
    norm = math.sqrt(sum(v * v for v in orn))
    quat = tuple(float(v) / norm for v in orn)
    return kind, name, tuple(float(v) for v in pos), quat, extras  # type: ignore[return-value]


def _joints(extras: dict[str, Any]) -> dict[str, float]:
    joints = extras.get("jointPositions")
    if not isinstance(joints, dict):
        return {}
    return {str(k): float(v) for k, v in joints.items()
            if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)}


def parse_scene_file(data: Any, path: str, name: str = "abesim") -> Scene:
    """Validate a scene file's entries, load them, and read containment from geometry."""
    problems = _Problems(path)
    if not isinstance(data, list) or not data:
        problems.add(None, "an AbeSim scene file is a non-empty JSON list of "
                     f"[Type, name, position, orientation] entries, found {describe(data)}")
        problems.raise_if_any()
    types = knowledge()
    fixtures: list[FixtureSpec] = []
    items: list[ItemSpec] = []
    props: list[PropSpec] = []
    robots: list[PropSpec] = []
    index_of: dict[str, int] = {}
    for index, raw in enumerate(data, start=1):
        entry = _entry(raw, index, problems, types)
        if entry is None:
            continue
        kind, obj, pos, orn, extras = entry
        if obj in index_of:
            problems.add(index, f"the name {obj!r} is already entry {index_of[obj]}'s")
            continue
        index_of[obj] = index
        known = types[kind]
        flags = known.flags
        if kind in ROBOT_KINDS:
            robots.append(PropSpec(obj, kind, pos, orn, _joints(extras)))
        elif known.immobile and kind not in NEVER_FIXTURES and (
                flags.get("canContain") or flags.get("clopenable") or kind in FIXTURE_IF_USED):
            yaw = _yaw(orn)
            if _open_topped(known):
                yaw = _facing_room(pos, yaw)
            fixtures.append(FixtureSpec(
                name=obj, kind=kind, opens=bool(flags.get("clopenable")),
                switchable=bool(flags.get("turnable")), pose=(pos[0], pos[1], yaw),
                z=pos[2]))
        elif flags.get("graspable") and not known.immobile:
            items.append(ItemSpec(name=obj, kind=kind, at="", properties=flags,
                                  pose=(pos, orn)))
        else:
            props.append(PropSpec(obj, kind, pos, orn, _joints(extras)))
    if not fixtures and not problems.messages:
        problems.add(None, "the scene has no fixture that can hold things (a counter, a "
                     "cabinet, a fridge, ...)")
    problems.raise_if_any()
    provisional = Scene(name=name, fixtures=tuple(fixtures), items=tuple(items),
                        robot=RobotSpec(at=fixtures[0].name), source=path, models=True,
                        props=tuple(props), robots=tuple(robots))
    try:
        found = survey(with_robot(provisional, None))
    except ValueError as err:
        raise InputError([f"{path}: the scene cannot be built: {err}"]) from err
    used = {at for at in found.at.values() if at is not None}
    kept = tuple(f for f in fixtures if f.kind not in FIXTURE_IF_USED or f.name in used)
    props += [PropSpec(f.name, f.kind, (f.pose[0], f.pose[1], f.z),  # type: ignore[index]
                       _quat_of(f.pose[2]))  # type: ignore[index]
              for f in fixtures if f not in kept]
    placed: list[ItemSpec] = []
    for item in items:
        at = found.at.get(item.name)
        if at is None:
            x, y, z = found.poses[item.name][0]
            problems.add(index_of[item.name], f"item {item.name!r} rests on no fixture or "
                         f"vessel once the scene settles (it ends at {x:.2f}, {y:.2f}, "
                         f"{z:.2f}); place it above a counter, a shelf or a bowl")
            continue
        placed.append(ItemSpec(name=item.name, kind=item.kind, at=at,
                               properties=item.properties, pose=found.poses[item.name],
                               where=f"{path}: entry {index_of[item.name]}"))
    problems.raise_if_any()
    scene = Scene(name=name, fixtures=kept, items=tuple(placed), robot=provisional.robot,
                  source=path, models=True, props=tuple(props), robots=tuple(robots))
    return with_robot(scene, None)


def _open_topped(known: TypeKnowledge) -> bool:
    arrangement = known.section("containment").get("arrangement")
    return (not known.flags.get("clopenable") and isinstance(arrangement, dict)
            and arrangement.get("mode") == ANY_SIDE)


def _facing_room(pos: Vec3, yaw: float) -> float:
    """Of the four quarter turns of `yaw`, the one whose front (the fixture's +y, where
    the robot stands) points most towards the middle of the room (the origin)."""
    def towards_middle(turned: float) -> float:
        front = (-math.sin(turned), math.cos(turned))
        return -(front[0] * pos[0] + front[1] * pos[1])

    return max((yaw + k * math.pi / 2 for k in range(4)), key=towards_middle)


def _quat_of(yaw: float) -> Quat:
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def load_scene_text(text: str, path: str, name: str) -> Scene:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise InputError([f"{path}:{err.lineno}: not valid JSON: {err.msg}"]) from err
    return parse_scene_file(data, path, name)
