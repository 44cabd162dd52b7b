"""From a WorldState snapshot to a cleanup problem in the kitchen domain.

The mapper states facts only: where each item is, what each hand holds, which
doors are open and which devices are on. What is safe is decided by the
domain's derived predicates, never here; the mapper only chooses which goal
atoms to ask for (one per in-scope item, one per door or device, empty hands).

Types are given, not guessed: the classifier decides every item's and
fixture's PDDL type (and records why); a type the domain cannot use is an
error here rather than a silently wrong problem.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from pddl.core import Domain

from planning.domain import (
    FIXTURE_TYPES,
    FLOOR,
    HANDS_EMPTY,
    ITEM_TYPES,
    goal_predicate,
    load_domain,
    type_ancestors,
)
from planning.errors import MappingError
from planning.problem import Atom, MappedProblem, render_problem
from sim.world_state import WorldState

# PDDL names are case-insensitive and Fast Downward lowercases them; plans
# must name the scene's objects exactly, so only lowercase names are accepted.
_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")
_RESERVED = {FLOOR, "object", "either"}


def expand_scope(world: WorldState, scope: Iterable[str] | None) -> set[str]:
    """The items a cleanup covers: `scope`, every held item, and everything
    inside any of those (through nested vessels). None means every item."""
    if scope is None:
        return set(world.items)
    names = set(scope)
    unknown = sorted(names - set(world.items))
    if unknown:
        raise MappingError(f"scope names unknown items: {', '.join(unknown)}")
    names |= {n for n in (world.robot.left, world.robot.right) if n is not None}
    names |= {n for n, s in world.items.items() if s.held_by is not None}
    for name in list(names):
        names |= world.inside_transitively(name)
    return names


def _holder(world: WorldState, name: str) -> str | None:
    return world.holder_of(name) or world.items[name].held_by


def _check_names(world: WorldState) -> None:
    problems = []
    for name in sorted(set(world.items) | set(world.fixtures)):
        if not _NAME.match(name):
            problems.append(f"{name!r} is not a lowercase PDDL name")
        elif name in _RESERVED:
            problems.append(f"{name!r} is reserved by the domain")
    clash = sorted(set(world.items) & set(world.fixtures))
    problems += [f"{n!r} is both an item and a fixture" for n in clash]
    if problems:
        raise MappingError("; ".join(problems))


def _check_types(world: WorldState, types: dict[str, str], domain: Domain) -> None:
    problems = []
    for name in sorted(set(world.items) | set(world.fixtures)):
        typ = types.get(name)
        if typ is None:
            problems.append(f"{name}: no type given")
            continue
        try:
            ancestors = type_ancestors(typ, domain)
        except KeyError:
            problems.append(f"{name}: type {typ!r} is not in the domain")
            continue
        if name in world.items and not set(ancestors) & set(ITEM_TYPES):
            problems.append(f"{name}: item type {typ!r} is not one of {', '.join(ITEM_TYPES)}")
        if name in world.fixtures and not set(ancestors) & set(FIXTURE_TYPES):
            problems.append(
                f"{name}: fixture type {typ!r} is not one of {', '.join(FIXTURE_TYPES)}"
            )
    if problems:
        raise MappingError("; ".join(problems))


def _support(world: WorldState, name: str, types: dict[str, str], domain: Domain) -> str | None:
    """What `name` is `at` in PDDL: its `at`, or, when that is an item that holds
    nothing (an onion resting on a knife), the nearest container below it. None
    for the floor."""
    at = world.items[name].at
    seen = {name}
    while at is not None and at in world.items:
        if "container" in type_ancestors(types[at], domain):
            return at
        if at in seen:
            raise MappingError(f"{name}: containment cycle through {at}")
        if _holder(world, at) is not None:
            raise MappingError(f"{name}: rests on {at}, which is held and holds nothing")
        seen.add(at)
        at = world.items[at].at
    return at


def _location_facts(world: WorldState, types: dict[str, str], domain: Domain) -> set[Atom]:
    facts: set[Atom] = set()
    known = set(world.items) | set(world.fixtures)
    for name, item in world.items.items():
        hand = _holder(world, name)
        if hand is not None:
            if hand not in ("left", "right"):
                raise MappingError(f"{name}: held by unknown hand {hand!r}")
            facts.add((f"holding-{hand}", name))
        elif item.at is not None and item.at not in known:
            raise MappingError(f"{name}: at {item.at!r}, which is neither an item nor a fixture")
        else:
            support = _support(world, name, types, domain)
            facts.add(("at", name, FLOOR if support is None else support))
    for hand, name in (("left", world.robot.left), ("right", world.robot.right)):
        if name is not None:
            if name not in world.items:
                raise MappingError(f"{hand} hand holds {name!r}, which is not an item")
            facts.add((f"holding-{hand}", name))
    _check_acyclic(facts)
    return facts


def _check_acyclic(facts: set[Atom]) -> None:
    parent = {a[1]: a[2] for a in facts if a[0] == "at"}
    for start in parent:
        seen = {start}
        node = parent[start]
        while node in parent:
            if node in seen:
                raise MappingError(f"{start}: containment cycle through {node}")
            seen.add(node)
            node = parent[node]


def _fixture_facts(world: WorldState, types: dict[str, str], domain: Domain) -> set[Atom]:
    facts: set[Atom] = set()
    for name, fixture in world.fixtures.items():
        ancestors = type_ancestors(types[name], domain)
        facts.add(("immobile", name))
        if fixture.open:
            if "clopenable" not in ancestors:
                raise MappingError(f"{name}: door open, but type {types[name]} has no door")
            facts.add(("opened", name))
        if fixture.on:
            if "device" not in ancestors:
                raise MappingError(f"{name}: switched on, but type {types[name]} is no device")
            facts.add(("turned-on", name))
    return facts


def _item_goal(typ: str, domain: Domain) -> str:
    predicate = goal_predicate(typ, domain)
    if predicate is None:  # _check_types rules this out
        raise MappingError(f"type {typ} has no safety rule")
    return predicate


def map_world(
    world: WorldState,
    types: dict[str, str],
    scope: set[str] | None = None,
    *,
    domain: Domain | None = None,
    name: str = "cleanup",
) -> MappedProblem:
    """The cleanup problem for `world`.

    `types` gives the PDDL type of every item and fixture name; `scope` names
    the items the cleanup is about (None: every item), expanded by
    `expand_scope`. Only in-scope items may be moved by a plan, and each gets
    its type's safe-* goal; every door and device gets its goal whatever the
    scope, and both hands must end empty.

    An item resting on an item that holds nothing (an onion on a knife) is
    `at` the nearest container below it: that is where it is, for safety.

    Raises MappingError, naming every offending object, when the world cannot
    be stated in the domain (missing or unusable types, bad names, dangling or
    cyclic `at`, a door on a fixture typed without one).
    """
    domain = domain or load_domain()
    _check_names(world)
    _check_types(world, types, domain)
    scoped = expand_scope(world, scope)

    objects = {n: types[n] for n in (*world.items, *world.fixtures)}
    objects[FLOOR] = FLOOR
    init = _location_facts(world, types, domain) | _fixture_facts(world, types, domain)
    init |= {("in-scope", n) for n in scoped}

    goal: list[Atom] = [(_item_goal(types[item], domain), item) for item in sorted(scoped)]
    for fixture in sorted(world.fixtures):
        predicate = goal_predicate(types[fixture], domain)
        if predicate is not None:
            goal.append((predicate, fixture))
    goal.append(HANDS_EMPTY)

    text = render_problem(objects, init, goal, name=name, domain_name=str(domain.name))
    return MappedProblem(
        text=text,
        objects=dict(sorted(objects.items())),
        init=frozenset(init),
        goal=goal,
        scope=sorted(scoped),
        name=name,
    )
