"""Generated kitchens for the planning benchmarks: N items, fixtures that grow
with N, positions on a floor plan, items strewn where they do not belong.

Deterministic per seed. The kitchen is the paper's (counter, cabinet, drawer,
fridge, oven) plus, for every ten items beyond ten, one more cabinet, drawer
and counter, so the fixtures' capacities (defaults per role) keep up with the
items; the fridge alone may run full, as fridges do.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from world.state import FixtureState, ItemState, RobotState, WorldState

# (kind, PDDL type, properties) of the things a kitchen holds.
ITEM_KINDS: tuple[tuple[str, str, dict[str, bool]], ...] = (
    ("Onion", "perishable", {}),
    ("Apple", "perishable", {}),
    ("Butter", "perishable", {}),
    ("Milk", "perishable", {}),
    ("Fork", "utensil", {}),
    ("CookingKnife", "utensil", {"canCut": True}),
    ("Whisk", "utensil", {}),
    ("Spoon", "utensil", {}),
    ("BakingTray", "utensil", {"canBake": True}),
    ("MediumBowl", "vessel", {}),
    ("Cup", "vessel", {}),
    ("SugarBag", "nonperishable", {}),
    ("RiceBag", "nonperishable", {}),
)

_ORIGIN = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Scene:
    world: WorldState
    types: dict[str, str]
    scope: set[str]


def _fixture(name: str, kind: str, pos: tuple[float, float], *, opens: bool = False,
             switchable: bool = False, open_: bool = False, on: bool = False,
             capacity: int | None = None) -> FixtureState:
    return FixtureState(
        name=name, kind=kind, opens=opens, switchable=switchable,
        open=open_ if opens else None, on=on if switchable else None,
        position=(pos[0], pos[1], 0.0), capacity=capacity,
    )


def fixtures_for(n_items: int) -> dict[str, FixtureState]:
    """The paper's five fixtures on a 9 m x 9 m floor, plus more storage for more items."""
    out = {
        "kitchen_counter": _fixture("kitchen_counter", "KitchenCounter", (0.0, -4.5)),
        "kitchen_cabinet": _fixture("kitchen_cabinet", "KitchenCabinet", (0.0, 4.5), opens=True),
        "drawer": _fixture("drawer", "Drawer", (2.0, -4.5), opens=True),
        "fridge": _fixture("fridge", "Fridge", (-3.6, 1.0), opens=True),
        "oven": _fixture("oven", "Oven", (-4.0, -2.2), opens=True, switchable=True),
    }
    extra = max(0, math.ceil((n_items - 10) / 10))
    for i in range(1, extra + 1):
        angle = 2 * math.pi * i / (extra + 1)
        x, y = 4.0 * math.cos(angle), 4.0 * math.sin(angle)
        out[f"cabinet{i}"] = _fixture(f"cabinet{i}", "WallCabinet", (x, y), opens=True)
        out[f"drawer{i}"] = _fixture(f"drawer{i}", "CutleryDrawer", (x + 0.8, y), opens=True)
        out[f"counter{i}"] = _fixture(f"counter{i}", "SideTable", (x, y - 0.8))
    return out


FIXTURE_TYPES = {
    "KitchenCounter": "notclopenablestorage", "SideTable": "notclopenablestorage",
    "KitchenCabinet": "clopenablestorage", "WallCabinet": "clopenablestorage",
    "Drawer": "clopenablestorage", "CutleryDrawer": "clopenablestorage",
    "Fridge": "fridge", "Oven": "device",
}  # fmt: skip


def generated_scene(
    n_items: int,
    seed: int = 0,
    *,
    held: int = 0,
    open_doors: float = 0.2,
    oven_on: bool = False,
    fridge_capacity: int | None = None,
) -> Scene:
    """`n_items` things in a generated kitchen, each strewn somewhere at random
    (counters, storages, the fridge, the floor rarely), `held` of them in the
    robot's hands; every item is in scope. Doors open with probability
    `open_doors`."""
    rnd = random.Random(seed)
    fixtures = fixtures_for(n_items)
    if fridge_capacity is not None:
        f = fixtures["fridge"]
        fixtures["fridge"] = FixtureState(**{**f.__dict__, "capacity": fridge_capacity})
    for name, f in list(fixtures.items()):
        if f.opens and rnd.random() < open_doors:
            fixtures[name] = FixtureState(**{**f.__dict__, "open": True})
    if oven_on:
        f = fixtures["oven"]
        fixtures["oven"] = FixtureState(**{**f.__dict__, "on": True})
    surfaces = [n for n in fixtures if n != "oven"]
    items: dict[str, ItemState] = {}
    types = {n: FIXTURE_TYPES[f.kind] for n, f in fixtures.items()}
    hands: list[str | None] = [None, None]
    fill: dict[str, int] = dict.fromkeys(fixtures, 0)
    for i in range(n_items):
        kind, typ, props = ITEM_KINDS[rnd.randrange(len(ITEM_KINDS))]
        name = f"{kind.lower()}_{i}"
        at: str | None
        held_by = None
        if i < min(held, 2):
            held_by = ("left", "right")[i]
            hands[i] = name
            at = None
        else:
            # Somewhere with room (fridge excepted: it may be found overfull).
            choices = [s for s in surfaces if fill[s] < 5]
            at = rnd.choice(choices or surfaces)
            fill[at] += 1
        pos = fixtures[at].position if at else _ORIGIN
        items[name] = ItemState(name, kind, at, held_by, pos, (pos, pos), dict(props))
        types[name] = typ
    robot = RobotState(at="kitchen_counter", left=hands[0], right=hands[1],
                       position=(0.0, -3.65, 0.0))
    world = WorldState(sim_time=0.0, robot=robot, items=items, fixtures=fixtures)
    return Scene(world, types, set(items))


# ---------------------------------------------------------------- YAML kitchens


# What each role's fixture is given, and how many things it starts with at
# most: few enough that every one has room on its shelves in the simulation
# (drawers are shallow: nothing taller than a bowl goes in), and that the
# cleanup finds room where things belong.
YAML_ROLES: tuple[tuple[str, str, bool, int], ...] = (
    ("counter", "KitchenCounter", False, 5),
    ("fridge", "Fridge", True, 3),
    ("cabinet", "KitchenCabinet", True, 3),
    ("drawer", "Drawer", True, 2),
)
_TALL = ("SugarBag", "RiceBag")  # too tall for a drawer
_NESTED_KINDS = ("Onion", "Apple")  # what may start in a bowl


def yaml_kitchen(n_items: int, seed: int | None = None, *, open_doors: float = 0.3,
                 fixtures_per_ten: int = 1) -> dict[str, object]:
    """A scene mapping (`docs/CONTRACT.md`, Scene files) for the real simulation:
    for every ten items one counter, fridge, cabinet and drawer (100 items: 40
    fixtures, 10 of each role), items of ITEM_KINDS strewn over them at random
    (some fruit in bowls), a share of the doors open, the robot at counter1.
    Deterministic per seed (default: the size)."""
    rnd = random.Random(n_items if seed is None else seed)
    per_role = max(1, math.ceil(n_items / 10) * fixtures_per_ten)
    fixtures: list[dict[str, object]] = []
    room: dict[str, int] = {}
    for i in range(1, per_role + 1):
        for role, kind, opens, holds in YAML_ROLES:
            entry: dict[str, object] = {"name": f"{role}{i}", "kind": kind}
            if opens:
                entry["opens"] = True
                if rnd.random() < open_doors:
                    entry["open"] = True
            fixtures.append(entry)
            room[f"{role}{i}"] = holds
    items: list[dict[str, object]] = []
    bowls: dict[str, int] = {}
    for i in range(n_items):
        kind, _, props = ITEM_KINDS[rnd.randrange(len(ITEM_KINDS))]
        name = f"{kind.lower()}_{i}"
        at: str | None = None
        if kind in _NESTED_KINDS and bowls and rnd.random() < 0.25:
            at = rnd.choice(sorted(bowls))
            bowls[at] -= 1
            if bowls[at] == 0:
                del bowls[at]
        if at is None:
            free = [f for f, n in room.items() if n > 0
                    and not (kind in _TALL and f.startswith("drawer"))]
            if not free:  # more items than shelves: the counters take the rest
                free = [f for f in room if f.startswith("counter")]
            at = rnd.choice(free)
            room[at] = max(0, room[at] - 1)
        entry = {"name": name, "kind": kind, "at": at}
        if props:
            entry["properties"] = dict(props)
        items.append(entry)
        if kind == "MediumBowl":
            bowls[name] = 1
    return {"name": f"generated_{n_items}", "fixtures": fixtures, "items": items,
            "robot": {"at": "counter1"}}
