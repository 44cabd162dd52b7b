"""YAML scene files into validated `world.scene.Scene` records.

Everything wrong with a scene is collected and reported at once as
`path:line: message`; nothing is simulated from a scene that has errors.
"""

from __future__ import annotations

import re
from dataclasses import replace
from typing import Any

from executive.inputs.scene_records import check_cycles, check_nesting, containers_first
from executive.inputs.validation import Problems, describe, line_of, own_line
from world.scene import FixtureSpec, ItemSpec, RobotSpec, Scene

NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")
KIND_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_'\-]*$")

FIXTURE_FIELDS = {"name", "kind", "opens", "switchable", "pose", "capacity", "open", "on"}
ITEM_FIELDS = {"name", "kind", "at", "properties", "store_in", "temperature"}
# What a `temperature:` may say, degrees Celsius: a freezer's to a hot oven's.
TEMPERATURE_RANGE = (-40.0, 300.0)


def parse_scene(data: Any, path: str, default_line: int = 1) -> Scene:
    """Validate a scene mapping (from a file or inlined in a recipe)."""
    problems = Problems(path)
    if not isinstance(data, dict):
        problems.add(own_line(data, default_line),
                     f"a scene must be a mapping, found {describe(data)}")
        problems.raise_if_any()
    base = own_line(data, default_line)
    unknown = set(data) - {"name", "fixtures", "items", "robot"}
    for key in sorted(unknown, key=str):
        problems.add(line_of(data, key, base), f"unknown scene field {key!r} "
                     "(expected name, fixtures, items, robot)")
    name = data.get("name", "scene")
    if not isinstance(name, str) or not name:
        problems.add(line_of(data, "name", base),
                     f"scene name must be text, found {describe(name)}")
        name = "scene"

    fixtures = _parse_fixtures(data, problems, base)
    items = _parse_items(data, problems, base)
    robot = _parse_robot(data, problems, base)

    seen: dict[str, int] = {}
    for spec, line in [*fixtures, *items]:
        if spec.name in seen:
            problems.add(line, f"duplicate name {spec.name!r} "
                         f"(first defined on line {seen[spec.name]})")
        else:
            seen[spec.name] = line
    fixture_names = {f.name for f, _ in fixtures}
    item_names = {i.name for i, _ in items}
    if not fixtures and "fixtures" in data:
        problems.add(line_of(data, "fixtures", base), "a scene needs at least one fixture")
    for item, line in items:
        if item.at == item.name:
            problems.add(line, f"item {item.name!r} cannot be at itself")
        elif item.at not in fixture_names and item.at not in item_names:
            problems.add(line, f"item {item.name!r} is at {item.at!r}, which is not a fixture "
                         f"or item of this scene")
    for item, line in items:
        if item.store_in is not None and item.store_in not in fixture_names:
            problems.add(line, f"item {item.name!r} store_in {item.store_in!r} is not a fixture "
                         f"of this scene")
    check_cycles(items, problems)
    check_nesting(items, problems)
    if robot is not None:
        spec, line = robot
        if spec.at not in fixture_names:
            problems.add(line, f"robot is at {spec.at!r}, which is not a fixture of this scene")
    problems.raise_if_any()
    assert robot is not None
    return Scene(
        name=name,
        fixtures=tuple(f for f, _ in fixtures),
        items=containers_first(tuple(replace(i, where=f"{path}:{line}") for i, line in items)),
        robot=robot[0],
        source=path,
        lines=dict(seen),
    )


def _entries(data: dict, key: str, problems: Problems, base: int, required: bool) -> list:
    if key not in data:
        if required:
            problems.add(base, f"scene has no {key!r} list")
        return []
    value = data[key]
    if value is None:
        return []
    if not isinstance(value, list):
        problems.add(line_of(data, key, base), f"{key!r} must be a list, found {describe(value)}")
        return []
    return [(entry, line_of(value, i, own_line(value, base))) for i, entry in enumerate(value)]


def _text_field(entry: dict, key: str, line: int, problems: Problems, what: str,
                pattern: re.Pattern[str] | None = None) -> str | None:
    value = entry.get(key)
    where = line_of(entry, key, line)
    if value is None:
        problems.add(line, f"{what} has no {key!r}")
        return None
    if not isinstance(value, str) or not value:
        problems.add(where, f"{what} {key!r} must be text, found {describe(value)}")
        return None
    if pattern is not None and not pattern.match(value):
        rule = "lowercase letters, digits and _" if pattern is NAME_RE else "letters, digits and _"
        problems.add(where, f"{what} {key!r} is {value!r}: use {rule}")
        return None
    return value


def _bool_field(entry: dict, key: str, line: int, problems: Problems, what: str) -> bool:
    value = entry.get(key, False)
    if not isinstance(value, bool):
        problems.add(line_of(entry, key, line), f"{what} {key!r} must be true or false, "
                     f"found {describe(value)}")
        return False
    return value


def _parse_fixtures(data: dict, problems: Problems, base: int) -> list[tuple[FixtureSpec, int]]:
    result = []
    for entry, line in _entries(data, "fixtures", problems, base, required=True):
        if not isinstance(entry, dict):
            problems.add(line, f"a fixture must be a mapping, found {describe(entry)}")
            continue
        line = own_line(entry, line)
        for key in sorted(set(entry) - FIXTURE_FIELDS, key=str):
            problems.add(line_of(entry, key, line), f"unknown fixture field {key!r} "
                         f"(expected one of {', '.join(sorted(FIXTURE_FIELDS))})")
        name = _text_field(entry, "name", line, problems, "fixture", NAME_RE)
        what = f"fixture {name!r}" if name else "fixture"
        kind = _text_field(entry, "kind", line, problems, what, KIND_RE)
        opens = _bool_field(entry, "opens", line, problems, what)
        switchable = _bool_field(entry, "switchable", line, problems, what)
        is_open = _bool_field(entry, "open", line, problems, what)
        is_on = _bool_field(entry, "on", line, problems, what)
        if is_open and not opens:
            problems.add(line_of(entry, "open", line), f"{what} is open but does not open "
                         "(add opens: true)")
        if is_on and not switchable:
            problems.add(line_of(entry, "on", line), f"{what} is on but is not switchable "
                         "(add switchable: true)")
        pose = _pose(entry, line, problems, what)
        capacity = entry.get("capacity")
        if capacity is not None and (isinstance(capacity, bool) or not isinstance(capacity, int)
                                     or capacity < 1):
            problems.add(line_of(entry, "capacity", line), f"{what} capacity must be a whole "
                         f"number of at least 1, found {describe(capacity)}")
            capacity = None
        if name and kind:
            result.append((FixtureSpec(name, kind, opens, switchable, pose, capacity,
                                       is_open, is_on), line))
    return result


def _pose(entry: dict, line: int, problems: Problems, what: str
          ) -> tuple[float, float, float] | None:
    pose = entry.get("pose")
    if pose is None:
        return None
    if (isinstance(pose, list) and len(pose) == 3
            and all(isinstance(v, int | float) and not isinstance(v, bool) for v in pose)):
        return (float(pose[0]), float(pose[1]), float(pose[2]))
    problems.add(line_of(entry, "pose", line), f"{what} pose must be [x, y, yaw], "
                 f"found {describe(pose)}")
    return None


def _parse_items(data: dict, problems: Problems, base: int) -> list[tuple[ItemSpec, int]]:
    result = []
    for entry, line in _entries(data, "items", problems, base, required=False):
        if not isinstance(entry, dict):
            problems.add(line, f"an item must be a mapping, found {describe(entry)}")
            continue
        line = own_line(entry, line)
        for key in sorted(set(entry) - ITEM_FIELDS, key=str):
            problems.add(line_of(entry, key, line), f"unknown item field {key!r} "
                         f"(expected one of {', '.join(sorted(ITEM_FIELDS))})")
        name = _text_field(entry, "name", line, problems, "item", NAME_RE)
        what = f"item {name!r}" if name else "item"
        kind = _text_field(entry, "kind", line, problems, what, KIND_RE)
        at = _text_field(entry, "at", line, problems, what)
        props = entry.get("properties", {}) or {}
        properties: dict[str, bool] = {}
        if not isinstance(props, dict):
            problems.add(line_of(entry, "properties", line), f"{what} properties must be a "
                         f"mapping of flags, found {describe(props)}")
        else:
            for key, value in props.items():
                if not isinstance(key, str) or not isinstance(value, bool):
                    problems.add(line_of(props, key, line), f"{what} property {key!r} must be "
                                 f"true or false, found {describe(value)}")
                else:
                    properties[key] = value
        store_in = entry.get("store_in")
        if store_in is not None and (not isinstance(store_in, str) or not store_in):
            problems.add(line_of(entry, "store_in", line), f"{what} store_in must name a "
                         f"fixture, found {describe(store_in)}")
            store_in = None
        temperature = _temperature(entry, line, problems, what)
        if name and kind and at:
            result.append((ItemSpec(name, kind, at, properties, store_in,
                                    temperature=temperature), line))
    return result


def _temperature(entry: dict, line: int, problems: Problems, what: str) -> float | None:
    """An item's starting temperature in degrees Celsius, when the scene gives one."""
    value = entry.get("temperature")
    if value is None:
        return None
    low, high = TEMPERATURE_RANGE
    if isinstance(value, bool) or not isinstance(value, int | float) or not (
            low <= value <= high):
        problems.add(line_of(entry, "temperature", line), f"{what} temperature must be a "
                     f"number of degrees Celsius from {low:g} to {high:g}, found "
                     f"{describe(value)}")
        return None
    return float(value)


def _parse_robot(data: dict, problems: Problems, base: int) -> tuple[RobotSpec, int] | None:
    robot = data.get("robot")
    if robot is None:
        problems.add(base, "scene has no 'robot' (e.g. robot: {at: kitchen_counter})")
        return None
    line = own_line(robot, line_of(data, "robot", base))
    if not isinstance(robot, dict):
        problems.add(line, f"robot must be a mapping, found {describe(robot)}")
        return None
    for key in sorted(set(robot) - {"at"}, key=str):
        problems.add(line_of(robot, key, line), f"unknown robot field {key!r} (expected at)")
    at = _text_field(robot, "at", line, problems, "robot")
    return (RobotSpec(at), line) if at else None


