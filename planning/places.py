"""What the mapper states about places: fixture roles, capacities, item categories.

The placement *rules* (which category belongs where, in which order) are the
domain's derived predicates place0..place3 (pddl/kitchen.pddl). This module
only reads the facts those rules need off the world:

- a fixture's *role* (fridge, drawer, cabinet, pantry, counter, trash,
  appliance) from its kind, never from its name ("KitchenCabinet" is a
  cabinet, whatever the scene calls it); a kind that names no role falls
  back on the fixture's PDDL type (an unknown fixture that opens is
  cabinet-like, one that does not is a surface);
- a container's capacity when the simulation did not measure its room
  (planning.mapper.measured_capacity is the rule when it did): the scene's
  `capacity`, else a default per role (per vessel for items);
- whether a utensil or vessel is cookware (a baking tray goes with the pots
  in the cabinet, not with the knives in the drawer);
- whether a fixture is an oven (AbeSim's Oven bakes in its cavity and fries on
  its hob), where cookware is in a right place too.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from planning.errors import MappingError
from world.state import WorldState

ROLES: tuple[str, ...] = ("fridge", "drawer", "cabinet", "pantry", "counter", "trash", "appliance")
# The roles that are places to store things (the domain's role-* predicates).
STORAGE_ROLES: tuple[str, ...] = ("fridge", "drawer", "cabinet", "pantry", "counter", "trash")

# Words in a fixture kind, first match wins (so "FridgeDrawer" is a fridge).
_ROLE_WORDS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("fridge", ("fridge", "refrigerator", "freezer", "icebox", "cooler")),
    ("appliance", ("oven", "stove", "microwave", "dishwasher", "toaster", "cooktop", "hob")),
    ("trash", ("trash", "garbage", "waste", "rubbish", "dustbin")),
    ("drawer", ("drawer",)),
    ("pantry", ("pantry", "larder")),
    ("cabinet", ("cabinet", "cupboard", "sideboard", "dresser", "closet", "shelf")),
    ("counter", ("counter", "table", "island", "worktop", "bench")),
)
# When the kind names no role: what the fixture's PDDL type suggests.
_ROLE_OF_TYPE: dict[str, str] = {
    "fridge": "fridge",
    "device": "appliance",
    "trash_can": "trash",
    "clopenablestorage": "cabinet",
    "notclopenablestorage": "counter",
}

DEFAULT_CAPACITY: dict[str, int] = {
    "fridge": 8,
    "cabinet": 12,
    "drawer": 6,
    "counter": 20,
    "pantry": 12,
    "trash": 10,
    "appliance": 2,
}
VESSEL_CAPACITY = 3
OTHER_CAPACITY = 10

_COOKWARE_WORDS = ("tray", "pan", "pot", "skillet", "wok", "casserole", "saucepan", "sheet",
                   "tin", "dutch", "roaster", "griddle", "kettle")
_COOKWARE_PROPERTIES = ("canBake", "canFry", "canBoil", "canRoast")


def _words(kind: str) -> list[str]:
    """`KitchenCabinet` -> ["kitchen", "cabinet"]; `baking_tray` -> ["baking", "tray"]."""
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", " ", kind)
    return [w for w in re.split(r"[^a-z0-9]+", spaced.lower()) if w]


def role_of_kind(kind: str) -> str | None:
    """The role a fixture kind names, or None."""
    words = _words(kind)
    joined = "".join(words)
    for role, keys in _ROLE_WORDS:
        if any(k in words or (len(k) > 4 and k in joined) for k in keys):
            return role
    return None


def fixture_roles(
    world: WorldState, types: Mapping[str, str], roles: Mapping[str, str] | None = None
) -> dict[str, str]:
    """Every fixture's role: `roles` where given, else its kind's, else its type's."""
    given = dict(roles or {})
    unknown = sorted(set(given) - set(world.fixtures))
    if unknown:
        raise MappingError(f"roles name unknown fixtures: {', '.join(unknown)}")
    bad = sorted(f"{f}: {r!r}" for f, r in given.items() if r not in ROLES)
    if bad:
        raise MappingError(f"unknown roles ({', '.join(bad)}); roles are {', '.join(ROLES)}")
    out: dict[str, str] = {}
    for name, fixture in sorted(world.fixtures.items()):
        role = given.get(name) or role_of_kind(fixture.kind)
        if role is None:
            role = _ROLE_OF_TYPE.get(types.get(name, ""), "cabinet")
        out[name] = role
    return out


def is_cookware(kind: str, properties: Mapping[str, object] | None) -> bool:
    """A baking tray, a pan, a pot: by its capabilities or its kind's words."""
    props = properties or {}
    if any(props.get(p) is True for p in _COOKWARE_PROPERTIES):
        return True
    words = _words(kind)
    return any(w in words or w + "s" in words for w in _COOKWARE_WORDS)


_OVEN_WORDS = ("oven", "stove", "cooker", "range")


def is_oven(kind: str) -> bool:
    """An oven or a stove (its kind's words), not a microwave oven: what cookware is
    heated in and on, so cookware in or on it is where it is used."""
    words = _words(kind)
    return "microwave" not in words and any(w in _OVEN_WORDS for w in words)


def fixture_capacity(role: str, given: int | None) -> int:
    """The scene's capacity, else the role's default."""
    if given is not None:
        if given < 0:
            raise MappingError(f"capacity must not be negative, got {given}")
        return given
    return DEFAULT_CAPACITY.get(role, OTHER_CAPACITY)


def article(role: str) -> str:
    """`the fridge`, `a pantry`: how explanations name a role."""
    return f"a {role}" if role in ("pantry", "trash") else f"the {role}"
