"""From a WorldState snapshot to a cleanup problem in the kitchen domain.

The mapper states facts only: where each item is, what each hand holds, which
doors are open and which devices are on. What is safe is decided by the
domain's derived predicates, never here; the mapper only chooses which goal
atoms to ask for (one per in-scope item, one per door or device, empty hands).

Types are given, not guessed: the classifier decides every item's and
fixture's PDDL type (and records why); a type the domain cannot use is an
error here rather than a silently wrong problem.

Beside where things are, the mapper states what the domain's placement and
cost rules need (see pddl/kitchen.pddl): each fixture's role from its kind
(planning.places), the scene's `store_in` choices, which containers could be
overfilled and how full they are (count facts, from the room the simulation
measured: measured_capacity), where the robot stands, and
the walking cost between every two fixtures from their positions.
"""

from __future__ import annotations

import math
import re
from collections.abc import Hashable, Iterable, Mapping
from dataclasses import replace

from pddl.core import Domain

from planning.domain import (
    FIXTURE_TYPES,
    FLOOR,
    HANDS_EMPTY,
    ITEM_TYPES,
    LEVEL_PREFIX,
    LEVEL_TYPE,
    goal_predicate,
    level_name,
    level_number,
    load_domain,
    type_ancestors,
)
from planning.errors import MappingError
from planning.evaluator import Evaluator, evaluator
from planning.kept import kept_for
from planning.places import (
    STORAGE_ROLES,
    VESSEL_CAPACITY,
    fixture_capacity,
    fixture_roles,
    is_cookware,
    is_oven,
)
from planning.problem import (
    RANK_PREDICATES,
    ROLE_PREFIX,
    SLOT_PREDICATES,
    Atom,
    MappedProblem,
    Term,
    render_problem,
    with_contents,
)
from world.state import HOT_C, WorldState

# PDDL names are case-insensitive and Fast Downward lowercases them; plans
# must name the scene's objects exactly, so only lowercase names are accepted.
_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")
_RESERVED = {FLOOR, "object", "either"}

# Walking cost: this much per step, plus one per tenth of a metre.
WALK_BASE_COST = 2
WALK_COST_PER_METRE = 10
CATEGORIES = (
    "perishable", "nonperishable", "utensil", "cookware", "vessel", "disposable", "unknown",
)  # fmt: skip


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
        elif name in _RESERVED or name.startswith(LEVEL_PREFIX):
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
    held = {a[0] for a in facts if a[0].startswith("holding-")}
    facts |= {(f"{hand}-free",) for hand in ("left", "right") if f"holding-{hand}" not in held}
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


# A door open at least this fraction of the way is open to reach through; one open
# less (but more than world's ajar threshold: an abort stopped it) is `ajar`: not
# safe, and a plan that uses the fixture opens it the rest of the way first.
WIDE_OPEN = 0.8


def _fixture_facts(world: WorldState, types: dict[str, str], domain: Domain) -> set[Atom]:
    facts: set[Atom] = set()
    for name, fixture in world.fixtures.items():
        ancestors = type_ancestors(types[name], domain)
        facts.add(("immobile", name))
        if fixture.open:
            if "clopenable" not in ancestors:
                raise MappingError(f"{name}: door open, but type {types[name]} has no door")
            wide = fixture.door_fraction is None or fixture.door_fraction >= WIDE_OPEN
            facts.add(("opened" if wide else "ajar", name))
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


def _categories(
    world: WorldState, types: Mapping[str, str], given: Mapping[str, str] | None, domain: Domain
) -> dict[str, str]:
    """Each item's category: its PDDL item type, or `cookware` for a utensil or
    vessel that is one (given, or from its kind and properties)."""
    given = dict(given or {})
    unknown = sorted(set(given) - set(world.items))
    if unknown:
        raise MappingError(f"categories name unknown items: {', '.join(unknown)}")
    out: dict[str, str] = {}
    problems: list[str] = []
    for name, item in sorted(world.items.items()):
        base = next(t for t in type_ancestors(types[name], domain) if t in ITEM_TYPES)
        category = given.get(name)
        if category is None:
            cook = base in ("utensil", "vessel") and is_cookware(item.kind, item.properties)
            category = "cookware" if cook else base
        elif category not in CATEGORIES:
            problems.append(f"{name}: unknown category {category!r}")
        elif category != base and not (category == "cookware" and base in ("utensil", "vessel")):
            problems.append(f"{name}: category {category} contradicts its type {types[name]}")
        out[name] = category
    if problems:
        raise MappingError("; ".join(problems))
    return out


def _store_in_facts(
    world: WorldState, store_in: Mapping[str, str] | None
) -> tuple[dict[str, str], set[Atom]]:
    chosen = dict(store_in or {})
    problems = [f"store_in: {i!r} is not an item" for i in sorted(chosen) if i not in world.items]
    problems += [
        f"store_in: {i} -> {f!r} is not a fixture"
        for i, f in sorted(chosen.items())
        if f not in world.fixtures
    ]
    if problems:
        raise MappingError("; ".join(problems))
    return chosen, {("store-in", i, f) for i, f in chosen.items()}


def touchable(init: Iterable[Atom], scoped: Iterable[str]) -> set[str]:
    """The items a plan may move or that matter to one it moves: in scope, held,
    everything inside those, and the items they rest in (up to the fixture),
    from the basic facts."""
    parent: dict[str, str] = {}
    children: dict[str, list[str]] = {}
    keep = set(scoped)
    for a in init:
        if a[0] == "at":
            parent[a[1]] = a[2]
            children.setdefault(a[2], []).append(a[1])
        elif a[0] in ("holding-left", "holding-right"):
            keep.add(a[1])
    keep = with_contents(keep, children)
    for name in list(keep):
        seen: set[str] = set()
        at = parent.get(name)
        while at in parent and at not in seen:  # an item (fixtures rest nowhere)
            seen.add(at)
            keep.add(at)
            at = parent.get(at)
    return keep


def rank_facts(objects: Mapping[str, str], init: Iterable[Atom], domain: Domain,
               items: Iterable[str] | None = None) -> set[Atom]:
    """The rank0..rank3 facts of `rank_table`."""
    return _rank_facts_of(rank_table(objects, init, domain, items))


def _rank_facts_of(table: Mapping[str, frozenset[tuple[str, str]]]) -> set[Atom]:
    return {(rank, name, fixture) for name, places in table.items() for rank, fixture in places}


def rank_table(objects: Mapping[str, str], init: Iterable[Atom], domain: Domain,
               items: Iterable[str] | None = None) -> dict[str, frozenset[tuple[str, str]]]:
    """The domain's placement rules (its derived place0..place3), evaluated on the
    static facts and stated as the basic rank0..rank3 facts the planner uses;
    for `items` only when given (each item's places depend on its own facts and
    the fixtures' alone): item -> its (rank, fixture) pairs, one frozenset
    shared by the items alike.

    So items alike (one type, the same facts of their own) have the same places:
    the rules are evaluated once per kind of item, on one of them, and kept for
    the fixtures' facts they were evaluated on (a big kitchen's hundred items
    are a dozen kinds, and the run maps the same fixtures again and again)."""
    all_items = {n for n, t in objects.items()
                 if set(type_ancestors(t, domain)) & set(ITEM_TYPES)}
    wanted = all_items if items is None else all_items & set(items)
    static = [a for a in init if (a[0] in _RANK_INPUTS or a[0].startswith(ROLE_PREFIX))
              and all(x in objects for x in a[1:])]
    fixtures = {n: t for n, t in objects.items() if n not in all_items}
    around = frozenset(a for a in static if not any(x in all_items for x in a[1:]))
    own: dict[str, list[Atom]] = {n: [] for n in wanted}
    for atom in static:
        for x in atom[1:]:
            if x in own:
                own[x].append(atom)
    kinds: dict[Hashable, list[str]] = {}
    for name in sorted(wanted):
        kind = (objects[name], frozenset(tuple(_ITEM if x == name else x for x in a)
                                          for a in own[name]))
        kinds.setdefault(kind, []).append(name)
    if len(_PLACES_KEPT) >= _PLACES_KEPT_MAX:
        _PLACES_KEPT.clear()
    kept = _PLACES_KEPT.setdefault((id(domain), around, frozenset(fixtures.items())), {})
    out: dict[str, frozenset[tuple[str, str]]] = {}
    for kind, names in kinds.items():
        if kind not in kept:
            kept[kind] = _ranks_of(names[0], kind[0], own[names[0]], around, fixtures, domain)
        for name in names:
            out[name] = kept[kind]
    return out


def ranked_places(table: Mapping[str, frozenset[tuple[str, str]]],
                  unfit: Iterable[Atom] = ()) -> dict[str, list[list[str]]]:
    """item -> its places by rank (rank0 .. rank3), each list sorted, from a
    rank_table less the `unfit` rank facts: sorted once per kind of item (the
    lists are shared: read them, never change them). From the 32,000 rank facts
    of a 400-item kitchen that took 90 ms a call, twice a mapping (measured)."""
    unfit_of: dict[str, set[tuple[str, str]]] = {}
    for a in unfit:
        unfit_of.setdefault(a[1], set()).add((a[0], a[2]))
    by_kind: dict[int, list[list[str]]] = {}
    out: dict[str, list[list[str]]] = {}
    for name, places in table.items():
        gone = unfit_of.get(name)
        if gone:
            out[name] = _by_rank(p for p in places if p not in gone)
            continue
        lists = by_kind.get(id(places))
        if lists is None:
            lists = by_kind[id(places)] = _by_rank(places)
        out[name] = lists
    return out


def _by_rank(places: Iterable[tuple[str, str]]) -> list[list[str]]:
    out: list[list[str]] = [[], [], [], []]
    for rank, fixture in places:
        out[int(rank[-1])].append(fixture)
    for fixtures in out:
        fixtures.sort()
    return out


_ITEM = "?item"  # an item's own facts with its name left out: what makes items alike
_PLACES_KEPT: dict[Hashable, dict[Hashable, frozenset[tuple[str, str]]]] = {}
_PLACES_KEPT_MAX = 64


def _ranks_of(name: str, kind: str, own: list[Atom], around: frozenset[Atom],
              fixtures: Mapping[str, str], domain: Domain) -> frozenset[tuple[str, str]]:
    """(rank, fixture) for the item `name` of type `kind` with its own facts `own`."""
    ev = evaluator() if domain is load_domain() else Evaluator(domain)
    objects = {**fixtures, name: kind}
    return frozenset(
        ("rank" + atom[0].removeprefix("place"), atom[2])
        for atom in ev.closure([*around, *own], objects, only=_PLACES)
        if atom[0] in _PLACES and atom[1] == name)


_PLACES = ("place0", "place1", "place2", "place3")
_RANK_INPUTS = ("immobile", "cookware", "store-in", "hot", "bakes")


def heat_facts(world: WorldState) -> tuple[set[Atom], dict[str, float]]:
    """(hot x) for every item above world.state.HOT_C and (bakes f) for every oven;
    and the hot items' temperatures, for the verdict's words."""
    hot = {n: s.temperature for n, s in world.items.items() if s.temperature > HOT_C}
    facts: set[Atom] = {("hot", n) for n in hot}
    facts |= {("bakes", f) for f, s in world.fixtures.items() if is_oven(s.kind)}
    return facts, hot


def _xy_distance(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def nearest_fixture(world: WorldState, position: tuple[float, ...]) -> str | None:
    """The fixture whose position is nearest to `position` (ties: by name)."""
    if not world.fixtures:
        return None
    return min(sorted(world.fixtures), key=lambda f: _xy_distance(world.fixtures[f].position,
                                                                   position))


_TRAVEL_KEPT: list = []  # [the fixtures' floor positions, their travel costs]


def travel_costs(world: WorldState) -> dict[Term, int]:
    """(travel-cost a b) for every two fixtures: a base cost per walk plus one per
    tenth of a metre between their positions (on the floor plane). Kept while
    the fixtures stand where they stood (they do not move): 25,000 walks of a
    160-fixture kitchen took 50-100 ms a mapping (measured). Shared: read it,
    never change it."""
    names = sorted(world.fixtures)
    key = tuple((n, *world.fixtures[n].position[:2]) for n in names)
    if _TRAVEL_KEPT and _TRAVEL_KEPT[0] == key:
        return _TRAVEL_KEPT[1]
    out: dict[Term, int] = {}
    for a in names:
        for b in names:
            if a != b:
                metres = _xy_distance(world.fixtures[a].position, world.fixtures[b].position)
                out[("travel-cost", a, b)] = WALK_BASE_COST + round(metres * WALK_COST_PER_METRE)
    _TRAVEL_KEPT[:] = [key, out]
    return out


def _robot_facts(world: WorldState) -> tuple[set[Atom], list[str]]:
    at = world.robot.at if world.robot.at in world.fixtures else None
    notes: list[str] = []
    if at is None:
        at = nearest_fixture(world, world.robot.position)
        if at is not None:
            notes.append(f"robot stands at no fixture: planned from the nearest, {at}")
    facts: set[Atom] = {("robot-at", at)} if at is not None else set()
    for name, item in sorted(world.items.items()):
        if item.on_floor and _holder(world, name) is None:
            near = nearest_fixture(world, item.position)
            if near is not None:
                facts.add(("dropped-near", name, near))
    return facts, notes


def capacities(
    world: WorldState,
    objects: Mapping[str, str],
    roles: Mapping[str, str],
    capacity: Mapping[str, int] | None,
    domain: Domain,
) -> dict[str, int]:
    """Every container's capacity: `capacity` where given, else the fixture's
    measured room (measured_capacity), else its stated capacity or its role's
    default (planning.places); a vessel holds VESSEL_CAPACITY."""
    given = dict(capacity or {})
    unknown = sorted(set(given) - set(objects))
    if unknown:
        raise MappingError(f"capacity names unknown containers: {', '.join(unknown)}")
    caps: dict[str, int] = {}
    for c, t in sorted(objects.items()):
        if c == FLOOR or "container" not in type_ancestors(t, domain):
            continue
        if c in given:
            caps[c] = fixture_capacity("", given[c])
        elif c in world.fixtures:
            measured = measured_capacity(world, c)
            caps[c] = (fixture_capacity(roles[c], world.fixtures[c].capacity)
                       if measured is None else measured)
        else:
            caps[c] = VESSEL_CAPACITY
    return caps


def measured_capacity(world: WorldState, fixture: str) -> int | None:
    """What is in `fixture` plus the room the simulation measured for what may
    come (world.state.FixtureState.room), never above the scene's stated
    `capacity`; None when the room was not measured. When everything that may
    come fits, SLOT_MARGIN more: the count then bounds the cleanup, not the
    storage, and the fixture gets no slots (tight_fixtures)."""
    state = world.fixtures[fixture]
    if state.room is None:
        return None
    cap = len(world.contents(fixture)) + state.room + (SLOT_MARGIN if state.room_for_all else 0)
    return cap if state.capacity is None else min(cap, state.capacity)


def room_wanted(
    world: WorldState,
    types: Mapping[str, str],
    scope: set[str] | None = None,
    *,
    domain: Domain | None = None,
    store_in: Mapping[str, str] | None = None,
    roles: Mapping[str, str] | None = None,
    categories: Mapping[str, str] | None = None,
) -> dict[str, list[str]]:
    """For each fixture, the items a cleanup of `scope` may put there (one of
    their places, rank0..rank3, names it) and that are not in it yet: what the
    simulation packs to measure its room (sim/room.py), on the tick thread,
    before the mapping. The same placement rules as map_world's."""
    domain = domain or load_domain()
    scoped = expand_scope(world, scope)
    # (where each item is, once: asked per rank fact, 38,000 times at 400 items)
    home = {x: world.fixture_of(x) for x in scoped}
    out: dict[str, set[str]] = {}
    for a in _static_ranks(world, types, domain, store_in, roles, categories):
        if a[1] in home and a[2] in world.fixtures and home[a[1]] != a[2]:
            out.setdefault(a[2], set()).add(a[1])
    return {f: sorted(xs) for f, xs in sorted(out.items())}


_STATIC_RANKS: dict[tuple[object, ...], frozenset[Atom]] = {}


def _static_ranks(world: WorldState, types: Mapping[str, str], domain: Domain,
                  store_in: Mapping[str, str] | None, roles: Mapping[str, str] | None,
                  categories: Mapping[str, str] | None) -> frozenset[Atom]:
    """Every item's places (rank_facts on the static facts map_world states),
    kept while what they depend on stays the same: names, types, kinds and
    properties, the overrides. A run asks at every look, on the tick thread,
    where working them out costs 5-15 ms and the answer seldom changes."""
    key = (
        frozenset((n, types.get(n), s.kind, frozenset(s.properties.items()))
                  for n, s in world.items.items()),
        frozenset((n, types.get(n), s.kind, s.opens) for n, s in world.fixtures.items()),
        frozenset((store_in or {}).items()), frozenset((roles or {}).items()),
        frozenset((categories or {}).items()), id(domain),
    )
    hit = _STATIC_RANKS.get(key)
    if hit is not None:
        return hit
    _check_types(world, dict(types), domain)
    objects = {n: types[n] for n in (*world.items, *world.fixtures)}
    fixture_role = fixture_roles(world, types, roles)
    init: set[Atom] = {("immobile", f) for f in world.fixtures}
    init |= {(ROLE_PREFIX + r, f) for f, r in fixture_role.items() if r in STORAGE_ROLES}
    category = _categories(world, types, categories, domain)
    init |= {("cookware", n) for n, c in category.items() if c == "cookware"}
    init |= _store_in_facts(world, store_in)[1]
    if len(_STATIC_RANKS) > 8:
        _STATIC_RANKS.clear()
    hit = _STATIC_RANKS[key] = frozenset(rank_facts(objects, init, domain))
    return hit


def unfit_ranks(world: WorldState, init: Iterable[Atom]) -> set[Atom]:
    """The rank0..rank2 facts naming a storage the item fits nowhere in (the
    simulation found no free spot for it, FixtureState.unfit): the mapper takes
    them out, so the plan takes the next best place, and keeps them
    (MappedProblem.unfit) so the verdict can say the storage was full for it."""
    unfit = {(x, f) for f, s in world.fixtures.items() for x in s.unfit}
    return {a for a in init if a[0] in ("rank0", "rank1", "rank2") and (a[1], a[2]) in unfit}


def direct_contents(containers: Iterable[str], facts: Iterable[Atom]) -> dict[str, int]:
    """How many things rest directly in each container (held things rest nowhere)."""
    out = dict.fromkeys(containers, 0)
    for a in facts:
        if a[0] == "at" and a[2] in out:
            out[a[2]] += 1
    return out


# Room left for what a cleanup puts down on the way (two hands' worth).
SLOT_MARGIN = 2


def _ranked_places(init: Iterable[Atom]) -> dict[str, list[list[str]]]:
    """item -> its places by rank (rank0 .. rank3), each list sorted."""
    out: dict[str, list[list[str]]] = {}
    for a in init:
        if a[0] in RANK_PREDICATES:
            out.setdefault(a[1], [[], [], [], []])[RANK_PREDICATES.index(a[0])].append(a[2])
    for ranks in out.values():
        for places in ranks:
            places.sort()
    return out


def tight_fixtures(
    fixtures: Iterable[str],
    init: Iterable[Atom],
    scoped: Iterable[str],
    caps: Mapping[str, int],
    ranked: Mapping[str, list[list[str]]] | None = None,
) -> set[str]:
    """The fixtures a cleanup may fill: those whose contents, after a greedy
    estimate of where every in-scope item will go (its best place with room),
    come within SLOT_MARGIN of their capacity, or start there.

    Only these get slots (see the domain); planning.check counts the others
    along every plan, and planning.cleanup gives a fixture slots when a plan
    would overfill it. `ranked`: the items' places (ranked_places), when the
    caller has them; `init` then need not hold the rank facts."""
    init = set(init)
    fixtures = sorted(fixtures)
    direct = direct_contents(fixtures, init)
    parent = {a[1]: a[2] for a in init if a[0] == "at"}
    scoped = set(scoped)
    if ranked is None:
        ranked = _ranked_places(init)
    load = dict.fromkeys(fixtures, 0)
    for x, c in parent.items():
        if c in load and x not in scoped:
            load[c] += 1
    leftover: list[str] = []
    for x in sorted(scoped):
        ranks = ranked.get(x)
        if not ranks:
            continue
        best = next((r for r in ranks if r), [])
        if parent.get(x) in best:
            load[parent[x]] += 1
        else:
            leftover.append(x)
    for x in leftover:
        for places in ranked[x]:
            free = [f for f in places if f in load and load[f] < caps.get(f, 0)]
            if free:
                load[free[0]] += 1
                break
    return {f for f in fixtures if max(direct[f], load[f]) + SLOT_MARGIN > caps.get(f, 0)}


def slot_facts(
    fixtures: Iterable[str],
    counted: Iterable[str],
    caps: Mapping[str, int],
    direct: Mapping[str, int],
) -> tuple[set[Atom], dict[str, str]]:
    """The capacity facts (see the domain): slots for the `counted` fixtures,
    `uncapped` for the other `fixtures`; and the level objects the slots need."""
    counted = sorted(set(counted))
    facts: set[Atom] = {("uncapped", f) for f in fixtures if f not in counted}
    if not counted:
        return facts, {}
    top = max(1, *(max(caps[c], direct[c]) for c in counted))
    levels = {level_name(i): LEVEL_TYPE for i in range(1, top + 1)}
    facts |= {("next", level_name(i), level_name(i + 1)) for i in range(1, top)}
    facts |= {("first-level", level_name(1)), ("top-level", level_name(top))}
    for c in counted:
        facts |= {("filled", c, level_name(i)) for i in range(1, direct[c] + 1)}
        if caps[c] > 0:
            facts.add(("cap-level", c, level_name(caps[c])))
    return facts, levels


def counted_fixtures(problem: MappedProblem) -> set[str]:
    """The fixtures of `problem` that have slots."""
    uncapped = {a[1] for a in problem.init if a[0] == "uncapped"}
    return set(problem.roles) - uncapped


def domain_name_of(problem: MappedProblem) -> str:
    """The domain a problem's text names (the default domain's when it has none yet)."""
    found = re.search(r"\(:domain\s+([^\s)]+)", problem.text)
    return found.group(1) if found else "kitchen"


def recount(problem: MappedProblem, also: Iterable[str], *,
            render: bool = True) -> MappedProblem:
    """`problem` with slots for the fixtures `also` too (a plan overfilled them);
    without `render`, its text is left empty (the caller writes it)."""
    counted = counted_fixtures(problem) | set(also)
    unknown = sorted(counted - set(problem.roles))
    if unknown:
        raise MappingError(f"no such fixtures: {', '.join(unknown)}")
    init = {a for a in problem.init if a[0] not in SLOT_PREDICATES}
    objects = {n: t for n, t in problem.objects.items() if t != LEVEL_TYPE}
    direct = direct_contents(problem.roles, init)
    facts, levels = slot_facts(problem.roles, counted, problem.capacity, direct)
    init |= facts
    objects |= levels
    text = render_shown(
        objects, init, problem.goal, problem.hidden, name=problem.name,
        domain_name=domain_name_of(problem),
        functions=problem.functions if problem.functions else None,
    ) if render else ""  # fmt: skip
    return replace(problem, text=text, objects=dict(sorted(objects.items())),
                   init=frozenset(init))


def trimmed_levels(objects: Mapping[str, str], init: Iterable[Atom],
                   hidden: Iterable[str]) -> tuple[set[str], set[Atom]]:
    """The slot levels a problem without `hidden` does not need, and the facts that
    stand in for them: levels above the highest capacity or count of a shown
    counted fixture go, and the highest one kept becomes (top-level ...).

    Every put and pick grounds one conditional effect per level: a hidden
    20-slot counter made every batch of a large cleanup carry 20 levels
    (translation 0.14-0.26 s -> 0.12 s with 8). Exact: no shown fixture's
    slots reach a level left out, so next-slot and last-slot are unchanged."""
    gone = set(hidden)
    need = 0
    init = list(init)
    for a in init:
        if a[0] in ("cap-level", "filled") and a[1] not in gone:
            need = max(need, level_number(a[2]))
    levels = {o for o, t in objects.items() if t == LEVEL_TYPE}
    extra = {o for o in levels if level_number(o) > need}
    if not extra:
        return set(), set()
    facts = {("top-level", level_name(need))} if need > 0 else set()
    return extra, facts - set(init)


def with_text(problem: MappedProblem, init: Iterable[Atom] | None = None,
              domain_name: str | None = None) -> MappedProblem:
    """`problem` with its PDDL text, if it has none yet (map_world or recount with
    `render=False`); stating `init` instead of the problem's own facts when given
    (a planner's view of them)."""
    if problem.text:
        return problem
    return replace(problem, text=render_shown(
        problem.objects, problem.init if init is None else init, problem.goal,
        problem.hidden, name=problem.name,
        domain_name=domain_name or domain_name_of(problem),
        functions=problem.functions or None))


def render_shown(
    objects: Mapping[str, str],
    init: Iterable[Atom],
    goal: Iterable[Atom],
    hidden: Iterable[str],
    *,
    name: str,
    domain_name: str,
    functions: Mapping[Term, int] | None,
) -> str:
    """The PDDL text of a problem without the `hidden` objects and every atom, goal
    and cost term that names one (and without the slot levels that leaves
    unused: `trimmed_levels`)."""
    gone = set(hidden)
    init = list(init)
    levels, facts = trimmed_levels(objects, init, gone)
    if not gone and not levels:
        return render_problem(dict(objects), init, goal, name=name, domain_name=domain_name,
                              functions=functions)
    gone |= levels

    def shown(atom: Atom) -> bool:
        return not any(x in gone for x in atom[1:])

    return render_problem(
        {o: t for o, t in objects.items() if o not in gone},
        [a for a in init if shown(a)] + sorted(facts), [a for a in goal if shown(a)],
        name=name, domain_name=domain_name,
        functions=None if functions is None else _shown_functions(functions, gone),
    )


def _shown_functions(functions: Mapping[Term, int], gone: set[str]) -> dict[Term, int]:
    """The cost terms naming no object in `gone`, in their order. A batch shows a
    few of a large kitchen's fixtures: its terms are read row by row (the rows
    kept while the same terms come back, planning.kept), not all 25,600 walks of
    160 fixtures per batch."""
    out: dict[Term, int] = {}
    for first, row in kept_for(functions, _rows_by_first).items():
        if first in gone:
            continue
        for t, v in row:
            if not any(x in gone for x in t[2:]):
                out[t] = v
    return out


def _rows_by_first(functions: Mapping[Term, int]) -> dict[str | None, list[tuple[Term, int]]]:
    rows: dict[str | None, list[tuple[Term, int]]] = {}
    for t, v in functions.items():
        rows.setdefault(t[1] if len(t) > 1 else None, []).append((t, v))
    return rows


def _home_fixture(name: str, facts: set[Atom], parent: Mapping[str, str],
                  fixtures: set[str]) -> str | None:
    """The fixture `name` is in or on (through vessels), lies near (on the floor,
    or in something that is), or, when held, where the robot stands."""
    seen = {name}
    at = parent.get(name)
    while at is not None and at not in fixtures and at != FLOOR and at not in seen:
        seen.add(at)
        name, at = at, parent.get(at)
    if at in fixtures:
        return at
    if at == FLOOR:
        return next((a[2] for a in facts if a[0] == "dropped-near" and a[1] == name), None)
    if at is None:  # held (or in something held): where the robot stands
        return next((a[1] for a in facts if a[0] == "robot-at"), None)
    return None


def needed_fixtures(
    fixtures: Iterable[str],
    init: Iterable[Atom],
    touched: Iterable[str],
    movable: Iterable[str],
    caps: Mapping[str, int],
    direct: Mapping[str, int],
    travel: Mapping[Term, int],
    *,
    fixture_goals: bool = True,
    ranked: Mapping[str, list[list[str]]] | None = None,
) -> set[str]:
    """The fixtures a plan for this cleanup may need: where the robot stands, every
    open door and device that is on (goals, when `fixture_goals`), where a touched item is or lies
    near, and, for each movable item, its nearest places of each rank (walking
    cost from where the item is), best rank first, until the places taken have
    room for the movable items they are a place of (any rank), plus SLOT_MARGIN;
    full places are skipped. (Room for every movable item kept five nearly
    full drawers for three utensils: 400 items, 11 s -> 7-8 s.) Every other fixture
    is closed, holds nothing a plan may move, and is not where anything belongs
    better than a place kept: leaving it out changes no plan's safety
    (check_plan replays every plan on the whole world)."""
    facts = set(init)
    fixtures = set(fixtures)
    touched = set(touched)
    parent = {a[1]: a[2] for a in facts if a[0] == "at"}
    kept_as = ("robot-at", "opened", "ajar", "turned-on") if fixture_goals else ("robot-at",)
    keep = {a[1] for a in facts if a[0] in kept_as}
    keep |= {a[2] for a in facts if a[0] == "dropped-near" and a[1] in touched}
    homes = {x: _home_fixture(x, facts, parent, fixtures) for x in touched}
    keep |= {h for h in homes.values() if h is not None}
    if ranked is None:
        ranked = _ranked_places(facts)
    movable = sorted(set(movable))
    # who may take a place's slots: the movable items it is a place of (any rank)
    coming: dict[str, set[str]] = {}
    for x in movable:
        for places in ranked.get(x, []):
            for f in places:
                coming.setdefault(f, set()).add(x)
    # (places of a kind share their comers: each set is joined once per item)
    shared: dict[frozenset[str], frozenset[str]] = {}
    comers = {f: shared.setdefault(frozenset(xs), frozenset(xs)) for f, xs in coming.items()}
    everyone = len(movable)
    for x in movable:
        home = homes.get(x)

        def walk(f: str, home: str | None = home) -> tuple[int, str]:
            return (0 if f == home else travel.get(("travel-cost", home or "", f), 0), f)

        for places in ranked.get(x, []):
            room, rivals, joined = 0, {x}, set()
            for f in sorted(places, key=walk):
                # an uncapped place has no slots, not unlimited room: the check counts
                # its contents, and a plan that overfills it is planned again with slots
                free = caps.get(f, 0) - direct.get(f, 0)
                if free <= 0:
                    continue
                keep.add(f)
                room += free
                more = comers.get(f)
                if more is not None and len(rivals) < everyone and more not in joined:
                    joined.add(more)
                    rivals |= more
                if room >= len(rivals) + SLOT_MARGIN:
                    break
            if room >= len(rivals) + SLOT_MARGIN:
                break
    return keep & fixtures


def hidden_objects(
    objects: Mapping[str, str],
    init: Iterable[Atom],
    scoped: Iterable[str],
    fixtures: Iterable[str],
    caps: Mapping[str, int],
    travel: Mapping[Term, int],
    *,
    fixture_goals: bool = True,
    ranked: Mapping[str, list[list[str]]] | None = None,
) -> tuple[set[str], set[str]]:
    """(items, fixtures) no plan for the cleanup of `scoped` can touch or needs
    (`fixture_goals=False`: a problem that asks nothing of the doors and devices;
    `ranked`: the items' places, when the caller has them, and `init` then need
    not hold the rank facts)."""
    init = set(init)
    fixtures = set(fixtures)
    items = {o for o in objects if o not in fixtures and o != FLOOR
             and objects[o] != LEVEL_TYPE}
    keep = touchable(init, scoped)
    held = {a[1] for a in init if a[0] in ("holding-left", "holding-right")}
    direct = direct_contents(caps, init)
    needed = needed_fixtures(fixtures, init, keep, set(scoped) | held, caps, direct, travel,
                             fixture_goals=fixture_goals, ranked=ranked)
    return items - keep, fixtures - needed



def _stowed_at_best(x: str, init: set[Atom], ranked: Mapping[str, list[list[str]]],
                    world: WorldState) -> bool:
    ranks = ranked.get(x)
    if not ranks or world.contents(x):
        return False
    best = next((r for r in ranks if r), [])
    return any(("at", x, f) in init for f in best)


def map_world(
    world: WorldState,
    types: dict[str, str],
    scope: set[str] | None = None,
    *,
    domain: Domain | None = None,
    name: str = "cleanup",
    store_in: Mapping[str, str] | None = None,
    roles: Mapping[str, str] | None = None,
    categories: Mapping[str, str] | None = None,
    capacity: Mapping[str, int] | None = None,
    prune_stowed: bool = False,
    prune_ranks: bool = False,
    prune_objects: bool = False,
    render: bool = True,
) -> MappedProblem:
    """The cleanup problem for `world` over `scope` (None: every item; expanded
    by `expand_scope`), every item and fixture typed by `types`. Without
    `render`, its `text` is empty until `with_text` (a scope planned in batches
    never gives the planner its whole text: 0.3 s of a 400-item mapping).

    Only in-scope items may be moved, each gets its type's safe-* goal; every
    door and device gets its goal whatever the scope, and both hands must end
    empty. `store_in`, `roles`, `categories` and `capacity` override what the
    world says; the `prune_*` flags leave out what no plan needs (each is
    explained, with its measured effect, in docs/planning.md). Raises
    MappingError naming every object the domain cannot state.
    """
    domain = domain or load_domain()
    _check_names(world)
    _check_types(world, types, domain)
    scoped = expand_scope(world, scope)

    objects = {n: types[n] for n in (*world.items, *world.fixtures)}
    objects[FLOOR] = FLOOR
    init = _location_facts(world, types, domain) | _fixture_facts(world, types, domain)

    fixture_role = fixture_roles(world, types, roles)
    init |= {(ROLE_PREFIX + r, f) for f, r in fixture_role.items() if r in STORAGE_ROLES}
    category = _categories(world, types, categories, domain)
    init |= {("cookware", n) for n, c in category.items() if c == "cookware"}
    facts, temperatures = heat_facts(world)
    init |= facts
    chosen, facts = _store_in_facts(world, store_in)
    init |= facts
    held = {n for n, s in world.items.items() if s.held_by is not None}
    table = rank_table(objects, init, domain, scoped | held if prune_ranks else None)
    ranks = _rank_facts_of(table)
    unfit = unfit_ranks(world, ranks)
    ranks -= unfit
    init |= ranks
    ranked = ranked_places(table, unfit)
    facts, notes = _robot_facts(world)
    init |= facts
    notes += [f"{n} is hot ({t:.0f} C): until it cools only an oven (for cookware) or a "
              "counter will take it" for n, t in sorted(temperatures.items()) if n in scoped]

    if prune_stowed:
        pruned = {x for x in scoped if _stowed_at_best(x, init, ranked, world)}
        if pruned:
            scoped -= pruned
            notes.append(f"{len(pruned)} item(s) already in their place left out of the plan")
    init |= {("in-scope", n) for n in scoped}

    caps = capacities(world, objects, fixture_role, capacity, domain)
    direct = direct_contents(caps, init)
    # (what follows reads where things are, and the places from `ranked`: not the
    # rank facts, 96% of a big kitchen's)
    counted = tight_fixtures(world.fixtures, init - ranks, scoped, caps, ranked)
    facts, levels = slot_facts(world.fixtures, counted, caps, direct)
    init |= facts
    objects |= levels
    if prune_ranks:
        movable = scoped | held
        init = {a for a in init if a[0] not in RANK_PREDICATES or a[1] in movable}

    functions = travel_costs(world)

    goal: list[Atom] = [(_item_goal(types[item], domain), item) for item in sorted(scoped)]
    for fixture in sorted(world.fixtures):
        predicate = goal_predicate(types[fixture], domain)
        if predicate is not None:
            goal.append((predicate, fixture))
    goal.append(HANDS_EMPTY)

    for c in sorted(world.fixtures):
        if direct[c] >= caps[c] and fixture_role[c] in STORAGE_ROLES:
            notes.append(f"{c} full ({direct[c]}/{caps[c]})")

    hidden: set[str] = set()
    if prune_objects:
        gone_items, gone_fixtures = hidden_objects(objects, init - ranks, scoped, world.fixtures,
                                                   caps, functions, ranked=ranked)
        hidden = gone_items | gone_fixtures
        if gone_items:
            notes.append(f"{len(gone_items)} item(s) no plan can touch left out of the "
                         "planner's problem")
        if gone_fixtures:
            notes.append(f"{len(gone_fixtures)} closed fixture(s) no plan needs left out of "
                         "the planner's problem")
    text = render_shown(objects, init, goal, hidden, name=name, domain_name=str(domain.name),
                        functions=functions) if render else ""
    return MappedProblem(
        text=text,
        objects=dict(sorted(objects.items())),
        init=frozenset(init),
        goal=goal,
        scope=sorted(scoped),
        name=name,
        functions=functions,
        roles=fixture_role,
        capacity=caps,
        contents=direct,
        categories=category,
        store_in=chosen,
        notes=notes,
        hidden=frozenset(hidden),
        unfit=frozenset(unfit),
        temperatures=temperatures,
    )
