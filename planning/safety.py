"""Is the kitchen safe? The domain's own safety rules, evaluated in Python.

Nothing here restates a rule: truth comes from the domain's derived
predicates (via `planning.evaluator`) applied to a problem's facts, and the
goal atoms the mapper chose say what must hold. This module only turns each
unmet goal atom into words a report can show, and replays plans so a plan can
be checked without a planner.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from planning.domain import DOMAIN_PATH, FLOOR
from planning.errors import PlanExecutionError
from planning.evaluator import evaluator
from planning.fact_index import index_of
from planning.plan import PlanAction
from planning.problem import (
    FIXTURE_GOALS,
    RANK_PREDICATES,
    Atom,
    MappedProblem,
    atom_str,
    what_rests_where,
    with_contents,
)

# What an unmet safe-* atom means for an item, in the report's words.
_ITEM_MESSAGES: dict[str, str] = {
    "safe-perishable": "perishable not in fridge",
    "safe-nonperishable": "nonperishable not put away",
    "safe-utensil": "utensil not put away",
    "safe-vessel": "vessel not put away",
    "safe-disposable": "disposable not put away",
    "safe-unknown": "could not classify; not set down on a counter",
}
#: What a met safe-unknown atom still means: the item is where anything may
#: be, but nobody knows where it belongs, so the kitchen is not called safe.
UNCLASSIFIED = "could not classify; left"
# Where each category belongs first (the domain's place1), for a verdict's words.
_HOME_ROLES: dict[str, tuple[str, ...]] = {
    "safe-perishable": ("fridge",), "safe-utensil": ("drawer",), "safe-vessel": ("cabinet",),
    "safe-nonperishable": ("cabinet", "pantry"), "safe-disposable": ("trash",),
}  # fmt: skip


@dataclass(frozen=True)
class Violation:
    """One way the state is not safe: the unmet goal atom and why, in words."""

    atom: Atom
    message: str  # "onion: perishable not in fridge"
    detail: str = ""  # where the object is: "at kitchen_counter", "held in the right hand"
    #: True when no cleanup can mend it (an item nobody could classify, already
    #: where anything may be): replanning is pointless, a rule is missing.
    standing: bool = False

    def __str__(self) -> str:
        return self.message


def where(name: str, facts: Iterable[Atom], rename: Callable[[str], str] = str) -> str:
    """Where `name` is, from the basic facts: "at kitchen_counter", "in medium_bowl2 in
    kitchen_cabinet", "on the floor", "in medium_bowl3, held in the right hand"."""
    facts = set(facts)
    parent = {a[1]: a[2] for a in facts if a[0] == "at"}
    hands = {a[1]: a[0].removeprefix("holding-") for a in facts if a[0].startswith("holding-")}
    chain: list[str] = []
    end = ""
    node = name
    while True:
        if node in hands:
            end = f"held in the {hands[node]} hand"
            break
        above = parent.get(node)
        if above is None or above in chain:
            break
        if above == FLOOR:
            end = "on the floor"
            break
        chain.append(above)
        node = above
    if not chain:
        return end or "nowhere known"
    chain = [rename(x) for x in chain]
    inside = f"at {chain[0]}" if len(chain) == 1 and not end else "in " + " in ".join(chain)
    return f"{inside}, {end}" if end else inside


def _explain(atom: Atom, basic: frozenset[Atom], rename: Callable[[str], str]
             ) -> list[Violation]:
    predicate, args = atom[0], atom[1:]
    name = rename(args[0]) if args else ""
    if predicate in _ITEM_MESSAGES and len(args) == 1:
        return [Violation(atom, f"{name}: {_ITEM_MESSAGES[predicate]}",
                          where(args[0], basic, rename))]
    if predicate == "safe-clopenable" and len(args) == 1:
        return [Violation(atom, f"{name}: door open")]
    if predicate == "safe-device" and len(args) == 1:
        found = []
        if ("turned-on", args[0]) in basic:
            found.append(Violation(atom, f"{name}: device on"))
        if ("opened", args[0]) in basic or ("ajar", args[0]) in basic:
            found.append(Violation(atom, f"{name}: door open"))
        return found or [Violation(atom, f"{name}: device not safe")]
    if predicate == "hands-empty":
        held = sorted(
            (a[0].removeprefix("holding-"), a[1]) for a in basic if a[0].startswith("holding-")
        )
        found = [Violation(atom, f"{hand} hand holds {rename(item)}") for hand, item in held]
        return found or [Violation(atom, "hands not empty")]
    shown = (predicate, *(rename(x) for x in args))
    return [Violation(atom, f"{atom_str(shown)} does not hold")]


def violations(
    problem: MappedProblem,
    facts: Iterable[Atom] | None = None,
    *,
    domain_path: Path | str = DOMAIN_PATH,
    rename: Callable[[str], str] = str,
) -> list[Violation]:
    """Every unmet goal atom of `problem`, in goal order, with readable messages;
    and every unclassified item, even where its goal holds (`standing`).

    `facts` are the basic facts to judge (default: the problem's init, i.e.
    the snapshot it was mapped from); pass `apply_plan`'s result to judge a
    plan's outcome. An empty list means safe. `rename` gives each object's name
    as the messages show it (the scene's own, where PDDL names differ).
    """
    ev = evaluator(domain_path)
    basic = ev.basic_facts(problem.init if facts is None else facts)
    objects, judged = _goal_part(problem, basic)
    state = ev.closure(judged, objects, only={a[0] for a in problem.goal})
    found: list[Violation] = []
    for atom in problem.goal:
        if atom not in state:
            found += _explain(atom, basic, rename)
        elif atom[0] == "safe-unknown":
            place = where(atom[1], basic, rename)
            message = f"{rename(atom[1])}: {UNCLASSIFIED} {place.removeprefix('at ')}"
            found.append(Violation(atom, message, place, standing=True))
        elif atom[0] in _HOME_ROLES and not _put_away(atom, basic, state):
            if ("hot", atom[1]) in basic:
                found.append(_left_to_cool(atom, basic, problem.temperatures, rename))
            else:
                found.append(_second_best(atom, basic | problem.unfit, state, rename,
                                          {a[2] for a in problem.unfit if a[1] == atom[1]}))
    return found


def _left_to_cool(atom: Atom, basic: frozenset[Atom], temperatures: dict[str, float],
                  rename: Callable[[str], str]) -> Violation:
    """A hot item the cleanup could only set down to cool: it may not go into a closed
    storage, the fridge or the trash while hot, so it is not put away yet. Standing:
    no plan mends it now; a look once it has cooled plans it away."""
    item = atom[1]
    place = where(item, basic, rename)
    shown = place.replace("at ", "on ", 1) if place.startswith("at ") else place
    degrees = temperatures.get(item)
    heat = "hot" if degrees is None else f"hot ({degrees:.0f} C)"
    return Violation(atom, f"{rename(item)}: {atom[0].removeprefix('safe-')}, {heat} -> left "
                     f"{shown} to cool", place, standing=True)


def _put_away(atom: Atom, basic: frozenset[Atom], state: frozenset[Atom]) -> bool:
    """In a storage its rules allow (the scene's own place, its category's, a next
    best, or cookware in or on an oven), not merely on the counter: the paper's
    "put away". The planner's goal (`stowed`) also takes the counter when every
    storage is full or missing, or the item is hot; the verdict does not call that
    safe. A nonperishable in a bowl of perishables in
    the fridge is put away (the paper's exception, as the domain states it)."""
    item = atom[1]
    storages = {a[2] for a in basic if a[0] in ("rank0", "rank1", "rank2") and a[1] == item}
    storages |= {a[2] for a in state if a[0] == "cold-vessel" and a[1] == item}
    if any(("transitive-at", item, f) in state for f in storages):
        return True
    if ("in-its-oven", item) in state:  # cookware where it is used
        return True
    return atom[0] == "safe-nonperishable" and any(
        a[0] == "cold-vessel" and ("transitive-at", item, a[1]) in state
        and ("transitive-at", a[1], a[2]) in state for a in state)


def _second_best(atom: Atom, basic: frozenset[Atom], state: frozenset[Atom],
                 rename: Callable[[str], str], no_room: set[str]) -> Violation:
    """An item the cleanup could only leave in a next-best place, and why.
    `no_room`: its places the simulation found no room for it in (full for it,
    whatever the count; their rank facts are in `basic` again for the words)."""
    item = atom[1]
    roles = _HOME_ROLES[atom[0]]
    homes = sorted(a[2] for a in basic if a[0] in ("rank0", "rank1") and a[1] == item)
    others = sorted(a[2] for a in basic if a[0] == "rank2" and a[1] == item)
    full = [f for f in (*homes, *others) if ("room", f) not in state or f in no_room]
    reasons = [] if homes else [f"no {' or '.join(roles)}"]
    reasons += [f"{rename(f)} full" for f in full]
    why = ", ".join(reasons) or "no room it could reach"
    place = where(item, basic, rename)
    kind = atom[0].removeprefix("safe-")
    return Violation(atom, f"{rename(item)}: {kind}, {why} -> left "
                     f"{place.replace('at ', 'on ', 1) if place.startswith('at ') else place}",
                     place, standing=True)


def unmet(
    problem: MappedProblem,
    facts: Iterable[Atom] | None = None,
    *,
    domain_path: Path | str = DOMAIN_PATH,
) -> list[Violation]:
    """The violations a plan can mend: `violations` without the standing ones.
    What plan checks and batches judge (a plan reached its goals or not)."""
    return [v for v in violations(problem, facts, domain_path=domain_path) if not v.standing]


def _goal_part(problem: MappedProblem, basic: frozenset[Atom]
               ) -> tuple[dict[str, str], frozenset[Atom]]:
    """The objects and facts the goal atoms depend on: the objects they name, what
    those rest in and hold (transitively), the places their ranks name, where
    the robot stands, the slot levels and the floor. Exact for the domain's
    safety rules: whether an item is put away reads its own chain of
    containers, its contents (a vessel with perishables), its places and their
    room; nothing of an unrelated item or fixture. A batch of a large cleanup
    is judged without closing the rules over the whole kitchen. A door's or a
    device's goal reads only its own facts (pddl/kitchen.pddl: closed, off), not
    what is inside it: a scope of a few items in a kitchen of 160 open-able
    fixtures was judged over all 400 items it held (measured)."""
    named = {x for a in problem.goal for x in a[1:]}
    for_items = {x for a in problem.goal if a[0] not in FIXTURE_GOALS for x in a[1:]}
    keep = set(named)
    facts = index_of(basic)
    parent, children = what_rests_where(facts.of("at"))
    keep.update(a[2] for a in facts.naming_first(named) if a[0] in RANK_PREDICATES)
    keep.update(a[1] for a in facts.of("robot-at"))
    for x in for_items:
        at, seen = parent.get(x), {x}
        while at is not None and at not in seen:
            seen.add(at)
            keep.add(at)
            at = parent.get(at)
    keep |= with_contents(for_items, children)
    keep |= {o for o, t in problem.objects.items() if t in ("level", "floor")}
    if len(keep) >= len(problem.objects):
        return problem.objects, basic
    objects = {o: t for o, t in problem.objects.items() if o in keep}
    # (the facts of the objects kept, from the index: most of a big kitchen's
    # facts name another item first)
    return objects, frozenset(
        [*facts.bare, *(a for a in facts.naming_first(keep)
                        if len(a) < 3 or (a[2] in keep and all(x in keep for x in a[3:])))])


def apply_plan(
    problem: MappedProblem,
    actions: Iterable[PlanAction],
    *,
    domain_path: Path | str = DOMAIN_PATH,
) -> frozenset[Atom]:
    """The basic facts after running `actions` from the problem's init.

    Each step's precondition is checked with the domain's own formulas; the
    first failing step raises PlanExecutionError (1-based step, the action,
    the unmet preconditions).
    """
    ev = evaluator(domain_path)
    state = frozenset(problem.init)
    for step, action in enumerate(actions, start=1):
        try:
            state = ev.apply(action.name, tuple(action.args), state, problem.objects)
        except ValueError as err:
            raise PlanExecutionError(step, str(action), str(err)) from err
    return state
