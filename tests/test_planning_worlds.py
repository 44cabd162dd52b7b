"""Hand-made WorldStates for the planning tests, and checks of the builder itself.

The planning tests import `kitchen_world` and `DEFAULT_TYPES` from here: the
default scene (scenes/yaml_kitchen.yaml) as a WorldState, with overrides for what
each test breaks or changes.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from world.state import FixtureState, ItemState, RobotState, WorldState

SCENE = Path(__file__).resolve().parent.parent / "scenes" / "yaml_kitchen.yaml"

# What the classifier decides for the default scene (the paper's typing).
DEFAULT_TYPES: dict[str, str] = {
    "kitchen_counter": "notclopenablestorage",
    "kitchen_cabinet": "clopenablestorage",
    "drawer": "clopenablestorage",
    "fridge": "fridge",
    "oven": "device",
    "medium_bowl1": "vessel",
    "medium_bowl2": "vessel",
    "medium_bowl3": "vessel",
    "baking_tray": "utensil",
    "sugar_bag": "nonperishable",
    "cooking_knife": "utensil",
    "whisk": "utensil",
    "butter": "perishable",
    "apple": "perishable",
    "onion": "perishable",
}

_ORIGIN = (0.0, 0.0, 0.0)
FLOOR = object()  # marker: `at={"onion": FLOOR}` puts the onion on the floor


def _default_layout() -> tuple[dict[str, dict], dict[str, dict]]:
    scene = yaml.safe_load(SCENE.read_text())
    fixtures = {f["name"]: f for f in scene["fixtures"]}
    items = {i["name"]: i for i in scene["items"]}
    return fixtures, items


def kitchen_world(
    *,
    left: str | None = None,
    right: str | None = None,
    at: dict[str, object] | None = None,
    opened: tuple[str, ...] = (),
    on: tuple[str, ...] = (),
    extra_items: dict[str, str | None] | None = None,
    without: tuple[str, ...] = (),
) -> WorldState:
    """The default scene, with `at` overrides (a location name, or FLOOR), held items,
    open doors, devices on, extra items (name -> location) and items or fixtures removed."""
    fixtures, items = _default_layout()
    locations: dict[str, str | None] = {n: i["at"] for n, i in items.items()}
    for name, where in (extra_items or {}).items():
        locations[name] = where
    for name, where in (at or {}).items():
        locations[name] = None if where is FLOOR else str(where)
    item_states = {}
    for name, where in sorted(locations.items()):
        if name in without:
            continue
        held = "left" if name == left else "right" if name == right else None
        spec = items.get(name, {})
        item_states[name] = ItemState(
            name=name,
            kind=spec.get("kind", "Thing"),
            at=None if held else where,
            held_by=held,
            position=_ORIGIN,
            aabb=(_ORIGIN, _ORIGIN),
            properties=dict(spec.get("properties", {})),
        )
    fixture_states = {}
    for name, spec in fixtures.items():
        if name in without:
            continue
        opens = bool(spec.get("opens", False))
        switchable = bool(spec.get("switchable", False))
        fixture_states[name] = FixtureState(
            name=name,
            kind=spec["kind"],
            opens=opens,
            switchable=switchable,
            open=(name in opened) if opens else None,
            on=(name in on) if switchable else None,
            position=_ORIGIN,
        )
    return WorldState(
        sim_time=0.0,
        robot=RobotState(at="kitchen_counter", left=left, right=right, position=_ORIGIN),
        items=item_states,
        fixtures=fixture_states,
    )


def test_default_world_matches_the_scene_file():
    world = kitchen_world()
    _, items = _default_layout()
    assert set(world.items) == set(items)
    assert world.items["apple"].at == "medium_bowl2"
    assert world.inside_transitively("kitchen_cabinet") >= {"medium_bowl2", "apple"}
    assert set(DEFAULT_TYPES) == set(world.items) | set(world.fixtures)


def test_builder_holds_drops_and_opens():
    world = kitchen_world(right="cooking_knife", at={"onion": FLOOR}, opened=("fridge",))
    assert world.robot.right == "cooking_knife"
    assert world.items["cooking_knife"].held_by == "right"
    assert world.items["cooking_knife"].at is None
    assert world.items["onion"].on_floor
    assert world.fixtures["fridge"].open is True
    assert world.fixtures["kitchen_counter"].open is None
