"""AbeSim world dumps (JSON written by AbeSim's worldDump()) as scenes.

A dump has one entry per object: `type`, `at`, `fn` capability flags,
`immobile`, position and orientation. Fixtures are the immobile entries that
can contain things or open; items are the graspable ones; walls, floor,
furniture that contains nothing and the robots are left out. Names stay as
AbeSim writes them (`mediumBowl3`, `kitchenCounter`), in recipes, plans and
reports alike.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

from executive.errors import InputError
from executive.inputs.scene_records import parse_scene_records
from executive.inputs.validation import Problems
from world.scene import FixtureSpec, ItemSpec, RobotSpec, Scene

ROBOT_TYPES = {"Abe", "Bea"}
NOT_FIXTURES = {"Floor", "Ceiling", "NorthWall", "EastWall", "SouthWall", "WestWall"}


def looks_like_dump(path: Path) -> bool:
    return path.suffix.lower() == ".json"


def _yaw(orientation: Any) -> float:
    if not (isinstance(orientation, list) and len(orientation) == 4):
        return 0.0
    x, y, z, w = (float(v) for v in orientation)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _flags(entry: dict[str, Any]) -> dict[str, bool]:
    fn = entry.get("fn") or {}
    return {k: v for k, v in fn.items() if isinstance(v, bool)} if isinstance(fn, dict) else {}


def _entry_lines(text: str) -> dict[str, int]:
    """The line of each top-level entry, for `path:line:` messages."""
    lines: dict[str, int] = {}
    for match in re.finditer(r'"([^"\\]+)"\s*:\s*\{\s*"name"', text):
        lines.setdefault(match.group(1), text.count("\n", 0, match.start()) + 1)
    return lines


def load_dump(path: Path) -> Scene:
    shown = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise InputError([f"{shown}:1: cannot read world dump: {err.strerror or err}"]) from err
    except UnicodeDecodeError as err:
        raise InputError([f"{shown}:1: world dump is not UTF-8 text"]) from err
    return load_dump_text(text, shown, path.stem)


def load_dump_text(text: str, shown: str, name: str) -> Scene:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise InputError([f"{shown}:{err.lineno}: not valid JSON: {err.msg}"]) from err
    return parse_dump(data, shown, _entry_lines(text), name=name)


def parse_dump(data: Any, path: str, lines: dict[str, int] | None = None,
               name: str = "abesim") -> Scene:
    problems = Problems(path)
    lines = lines or {}
    if not isinstance(data, dict) or not data:
        problems.add(1, "an AbeSim world dump is a JSON object of named entries")
        problems.raise_if_any()
    entries: dict[str, dict[str, Any]] = {}
    for key, entry in data.items():
        if not isinstance(entry, dict) or not isinstance(entry.get("type"), str):
            problems.add(lines.get(key, 1), f"entry {key!r} has no 'type'")
            continue
        entries[key] = entry
    fixtures: list[FixtureSpec] = []
    items: list[tuple[str, dict[str, Any]]] = []
    robot_pos: tuple[float, float] | None = None
    new_names: dict[str, str] = {}
    for key, entry in entries.items():
        kind = entry["type"]
        flags = _flags(entry)
        pos = entry.get("position") or [0.0, 0.0, 0.0]
        if kind in ROBOT_TYPES:
            if kind == "Abe" or robot_pos is None:
                robot_pos = (float(pos[0]), float(pos[1]))
            continue
        if kind in NOT_FIXTURES:
            continue
        immobile = bool(entry.get("immobile", False))
        if immobile:
            opens = bool(flags.get("clopenable"))
            if not (flags.get("canContain") or opens):
                continue  # furniture that holds nothing (tables, chairs, the sink)
            new_names[key] = key
            fixtures.append(FixtureSpec(
                name=key, kind=kind, opens=opens, switchable=bool(flags.get("turnable")),
                pose=(float(pos[0]), float(pos[1]), _yaw(entry.get("orientation")))))
        elif flags.get("graspable"):
            new_names[key] = key
            items.append((key, entry))
    fixture_names = {f.name for f in fixtures}
    item_specs: list[ItemSpec] = []
    for key, entry in items:
        at = entry.get("at")
        if not isinstance(at, str) or at not in new_names:
            problems.add(lines.get(key, 1), f"item {key!r} is at {at!r}, which is not a fixture "
                         "or item of this dump (items must start in or on something)")
            continue
        item_specs.append(ItemSpec(name=new_names[key], kind=entry["type"],
                                   at=new_names[at], properties=_flags(entry),
                                   temperature=_temperature(entry)))
    if not fixtures:
        problems.add(1, "the dump has no fixture that can contain things")
    problems.raise_if_any()
    robot_at = _nearest_fixture(fixtures, robot_pos or (0.0, 0.0))
    return parse_scene_records(name, tuple(fixtures), tuple(item_specs), RobotSpec(robot_at),
                               path, fixture_names, lines)


def _temperature(entry: dict) -> float | None:
    """The warmest of an item's links, as the dump records them
    (`customStateVariables.temperature`: link -> degrees Celsius); None when it has none."""
    state = entry.get("customStateVariables")
    links = state.get("temperature") if isinstance(state, dict) else None
    if not isinstance(links, dict):
        return None
    values = [float(v) for v in links.values()
              if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)]
    return max(values) if values else None


def _nearest_fixture(fixtures: list[FixtureSpec], xy: tuple[float, float]) -> str:
    def distance(f: FixtureSpec) -> float:
        assert f.pose is not None
        return math.hypot(f.pose[0] - xy[0], f.pose[1] - xy[1])

    return min(fixtures, key=distance).name
