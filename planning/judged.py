"""Items' verdicts kept by what they read, so that a kitchen is judged again
only where it changed.

Whether an item is put away (pddl/kitchen.pddl: stowed and the safe-* rules)
reads only the facts of the things that move with it (its containers up to
the fixture, and everything inside its topmost container: a vessel holds
perishables or not), the fixture it rests in (its role, whether it bakes, its
slots), the slots of its ranked places (whether a better one has room), the
slot levels, and the types of these objects. Not the doors, not where the
robot stands, not any other item. Those facts are the item's `inputs`: the
same inputs, the same verdict, so a verdict is kept under them.

A 400-item kitchen took 0.3 s to judge alone and 0.6 s beside the ticking
simulation (measured), and a large cleanup judges its whole kitchen several
times (after the first batch, for the repair, at the end) while most items
did not change in between.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping

from planning.fact_index import index_of
from planning.problem import (
    RANK_PREDICATES,
    ROLE_PREFIX,
    Atom,
    better_places,
    outermost_below,
    what_rests_where,
    with_contents,
)

# What an item's verdict reads of the fixture it rests in, besides its roles: not
# its slots (the item is in it already) nor its door.
_FIXTURE_FACTS = ("bakes", "immobile")
_NOT_READ = frozenset({"in-scope"})  # what only the actions read
_KEPT_MAX = 100_000

_KEPT: dict[Hashable, bool] = {}  # (domain, goal atom, its inputs) -> the goal holds


def item_inputs(objects: Mapping[str, str], fixtures: Iterable[str],
                basic: frozenset[Atom], items: Iterable[str]) -> dict[str, Hashable]:
    """Each of `items`' inputs in `basic` (the basic facts): the facts its verdict
    reads, the types of the objects they name, and whether each of its places of
    a rank better than the fixture it rests in has room (the domain's `room`:
    uncapped, or a capped level not filled; what free0..free2 read of a place)."""
    facts = index_of(basic)
    stops = set(fixtures) | {o for o, t in objects.items() if t == "floor"}
    parent, children = what_rests_where(facts.of("at"))
    filled = set(facts.of("filled"))
    room = {a[1] for a in facts.of("uncapped")}
    room |= {a[1] for a in facts.of("cap-level") if ("filled", a[1], a[2]) not in filled}
    trees: dict[str, Hashable] = {}
    rests: dict[str | None, Hashable] = {}
    better: dict[frozenset[str], Hashable] = {}
    out: dict[str, Hashable] = {}
    for x in items:
        root = outermost_below(x, parent, stops)
        tree = trees.get(root)
        if tree is None:
            moving = with_contents([root], children)
            tree = trees[root] = (
                frozenset(a for a in facts.naming_first(moving) if a[0] not in _NOT_READ),
                frozenset((o, objects.get(o, "")) for o in moving))
        fixture = parent.get(root)
        rest = rests.get(fixture)
        if rest is None:
            rest = rests[fixture] = (fixture, objects.get(fixture or "", ""), frozenset(
                a for a in facts.by_first.get(fixture or "", ())
                if a[0] in _FIXTURE_FACTS or a[0].startswith(ROLE_PREFIX)))
        # Only the places ranked better than where it rests can unstow it: an item
        # in its rank-1 place reads no rank-1 or rank-2 place's room (a later batch
        # filling another fridge then leaves its verdict kept).
        places = frozenset(better_places(
            (a for a in facts.by_first.get(x, ()) if a[0] in RANK_PREDICATES), fixture))
        rooms = better.get(places)
        if rooms is None:
            rooms = better[places] = frozenset(
                (f, objects.get(f, ""), f in room) for f in places)
        out[x] = (tree, rest, rooms)
    return out


def kept_verdict(key: Hashable) -> bool | None:
    """The verdict kept under `key` (domain, goal atom, inputs), if any."""
    return _KEPT.get(key)


def keep_verdict(key: Hashable, holds: bool) -> None:
    if len(_KEPT) >= _KEPT_MAX:
        _KEPT.clear()
    _KEPT[key] = holds
