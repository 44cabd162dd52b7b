"""Why each step of a cleanup plan is there, in the words of the safety rule it serves.

    move-like steps:  "put-right cooking_knife drawer: cooking_knife is a utensil
                       and belongs in the drawer"
    fallbacks:        "put-left onion kitchen_counter: fridge full (8/8): onion goes
                       to the kitchen_counter"
    doors, devices:   "open fridge: needed to put onion in", "close fridge: fridge
                       must end closed", "turn-off oven: oven must end switched off"

The facts come from the problem (roles, categories, capacities, store_in) and
from replaying the plan with the domain's own formulas (planning.check), so
a "full" in an explanation is the count the planner saw at that step.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from planning.check import states
from planning.domain import DOMAIN_PATH
from planning.mapper import direct_contents
from planning.places import article
from planning.plan import PlanAction
from planning.problem import Atom, MappedProblem

_CATEGORY_WORDS = {
    "perishable": "perishable",
    "nonperishable": "a pantry good (nonperishable)",
    "utensil": "a utensil",
    "cookware": "cookware",
    "vessel": "a vessel",
    "disposable": "disposable",
    "unknown": "not classified",
}
_PICKS = ("pick-left", "pick-right")
_PUTS = ("put-left", "put-right")


_RANK_INDEX: dict[int, tuple[frozenset[Atom], dict[str, list[list[str]]]]] = {}


def _ranks(problem: MappedProblem, item: str) -> list[list[str]]:
    """The item's places by rank; indexed once per problem (explaining a plan of
    700 steps asked 1600 times, each a scan of every fact)."""
    hit = _RANK_INDEX.get(id(problem.init))
    if hit is None or hit[0] is not problem.init:
        index: dict[str, list[list[str]]] = {}
        for a in problem.init | problem.unfit:  # a place it did not fit is still a better one
            if a[0] in ("rank0", "rank1", "rank2", "rank3"):
                index.setdefault(a[1], [[], [], [], []])[int(a[0][-1])].append(a[2])
        for ranks in index.values():
            for places in ranks:
                places.sort()
        if len(_RANK_INDEX) > 8:
            _RANK_INDEX.clear()
        hit = _RANK_INDEX[id(problem.init)] = (problem.init, index)
    return [list(r) for r in hit[1].get(item, [[], [], [], []])]


def _rank_of(problem: MappedProblem, item: str, fixture: str) -> int | None:
    for r, places in enumerate(_ranks(problem, item)):
        if fixture in places:
            return r
    return None


def _what(problem: MappedProblem, item: str, evidence: Mapping[str, str] | None) -> str:
    category = problem.categories.get(item) or problem.objects.get(item, "thing")
    words = _CATEGORY_WORDS.get(category, category)
    why = (evidence or {}).get(item)
    return f"{item} is {words}" + (f" ({why})" if why else "")


def _place_words(problem: MappedProblem, places: Sequence[str]) -> str:
    roles = []
    for f in places:
        role = problem.roles.get(f)
        words = article(role) if role else f
        if role and f != role:
            words += f" ({f})"
        if words not in roles:
            roles.append(words)
    return " or ".join(roles) if roles else "nowhere in this kitchen"


def _fullness(problem: MappedProblem, fixture: str, state: frozenset[Atom],
              item: str | None = None) -> str:
    if item is not None and any(a[1:] == (item, fixture) for a in problem.unfit):
        return f"{fixture} full (no room for {item})"
    count = direct_contents([fixture], state)[fixture]
    cap = problem.capacity.get(fixture)
    return f"{fixture} full ({count}/{cap})" if cap is not None else f"{fixture} full"


def placement_reason(
    problem: MappedProblem,
    item: str,
    fixture: str,
    state: frozenset[Atom],
    evidence: Mapping[str, str] | None = None,
) -> str:
    """Why `item` goes into `fixture` (to stay), judged in `state` (before the put)."""
    ranks = _ranks(problem, item)
    rank = _rank_of(problem, item, fixture)
    hot = _hot(problem, item)
    if hot and rank == 1:
        return f"{item} is {hot} cookware and goes back into {fixture}, where it is used"
    if hot and rank == 3:
        return (f"{item} is {hot}: no closed storage, fridge or trash while hot; "
                f"{_cools(item, fixture)}")
    if rank == 0:
        return f"{item} goes to {fixture}, as the scene's store_in says"
    if rank is None:
        if problem.objects.get(item) == "vessel" and problem.roles.get(fixture) == "fridge":
            return f"{item} holds perishables and goes into the fridge with them"
        return f"{item} goes to {fixture}"
    better = [f for r in range(rank) for f in ranks[r]]
    if better:
        reasons = [_fullness(problem, f, state, item) for f in better]
        return f"{'; '.join(reasons)}: {item} goes to {fixture}"
    what = _what(problem, item, evidence)
    if rank == 1:
        return f"{what} and belongs in {_place_words(problem, ranks[1])}"
    fallback = "the next best place" if rank == 2 else "the fallback"
    return (f"{what}; this kitchen has no {_category_home(problem, item)}: "
            f"it goes to {fixture}, {fallback}")


def _hot(problem: MappedProblem, item: str) -> str:
    """`hot (91 C)` for an item the mapper stated hot; empty otherwise."""
    if ("hot", item) not in problem.init:
        return ""
    degrees = problem.temperatures.get(item)
    return "hot" if degrees is None else f"hot ({degrees:.0f} C)"


def _cools(item: str, fixture: str) -> str:
    return f"{item} goes to {fixture} to cool"


def _category_home(problem: MappedProblem, item: str) -> str:
    category = problem.categories.get(item)
    return {
        "perishable": "fridge",
        "utensil": "drawer",
        "cookware": "cabinet",
        "vessel": "cabinet",
        "nonperishable": "cabinet or pantry",
        "disposable": "trash can",
        "unknown": "counter",
    }.get(category or "", "place")


def explain(
    problem: MappedProblem,
    actions: Sequence[PlanAction],
    evidence: Mapping[str, str] | None = None,
    *,
    domain_path: Path | str = DOMAIN_PATH,
    trace: Sequence[frozenset[Atom]] | None = None,
) -> list[str]:
    """One line per action: the action, a colon, and the rule it serves.

    `evidence` is the classification evidence per item (the executive's
    records: "dbc:Root_vegetables", "canCut"), shown next to the category.
    Raises PlanExecutionError when the plan is not applicable (check it first).
    `trace`: the states along the plan when known (only where things rest is
    read from them); else the plan is replayed.
    """
    actions = list(actions)
    if trace is None:
        trace = states(problem, actions, domain_path=domain_path)
    return [
        f"{_action_text(action)}: {_reason(problem, actions, i, trace, evidence)}"
        for i, action in enumerate(actions)
    ]


def placement_notes(
    problem: MappedProblem,
    actions: Sequence[PlanAction],
    *,
    domain_path: Path | str = DOMAIN_PATH,
    trace: Sequence[frozenset[Atom]] | None = None,
) -> list[str]:
    """The fallbacks a plan takes, one note each: "fridge full (8/8): onion goes to
    the kitchen_counter", "no drawer: cooking_knife goes to the kitchen_cabinet"."""
    actions = list(actions)
    if trace is None:
        trace = states(problem, actions, domain_path=domain_path)
    notes: list[str] = []
    for i, action in enumerate(actions):
        if action.name not in _PUTS or _picked_again(actions, i):
            continue
        item, fixture = action.args[0], action.args[-1]
        rank = _rank_of(problem, item, fixture)
        ranks = _ranks(problem, item)
        if rank is None or rank == 0 or (rank == 1 and not ranks[0]):
            continue
        better = [f for r in range(rank) for f in ranks[r]]
        hot = _hot(problem, item)
        if hot and not better:
            notes.append(f"{item} {hot}: {_cools(item, fixture)}")
        elif better:
            full = "; ".join(_fullness(problem, f, trace[i], item) for f in better)
            notes.append(f"{full}: {item} goes to {fixture}")
        else:
            notes.append(f"no {_category_home(problem, item)}: {item} goes to {fixture}")
    return notes


def _action_text(action: PlanAction) -> str:
    return " ".join((action.name, *action.args))


def _picked_again(actions: Sequence[PlanAction], i: int) -> bool:
    item = actions[i].args[0]
    return any(a.name in _PICKS and a.args[0] == item for a in actions[i + 1 :])


def _final_put(actions: Sequence[PlanAction], i: int, item: str) -> str | None:
    """Where `item`, picked at step i, is put down last."""
    dest = None
    for a in actions[i + 1 :]:
        if a.name in _PUTS and a.args[0] == item:
            dest = a.args[-1]
    return dest


def _next_use(actions: Sequence[PlanAction], i: int) -> PlanAction | None:
    for a in actions[i + 1 :]:
        if a.name != "navigate":
            return a
    return None


def _reason(
    problem: MappedProblem,
    actions: Sequence[PlanAction],
    i: int,
    trace: Sequence[frozenset[Atom]],
    evidence: Mapping[str, str] | None,
) -> str:
    action = actions[i]
    name, args = action.name, action.args
    if name == "navigate":
        nxt = _next_use(actions, i)
        return f"to {_action_text(nxt)}" if nxt is not None else "to end near the work"
    if name == "open":
        for a in actions[i + 1 :]:
            if a.name in _PUTS and a.args[-1] == args[0]:
                return f"needed to put {a.args[0]} in"
            if a.name in _PICKS and a.args[-1] == args[0]:
                return f"needed to take {a.args[0]} out"
        return f"{args[0]} was to be opened"
    if name == "close":
        return f"{args[0]} must end closed"
    if name == "turn-off":
        taken = any(a.name in _PICKS and a.args[-1] == args[0] for a in actions[i + 1 :])
        tail = "; before anything is taken out of it" if taken else ""
        return f"{args[0]} must end switched off{tail}"
    if name in _PICKS:
        item = args[0]
        dest = _final_put(actions, i, item)
        if dest is None:
            return f"{item} must be put away"
        j = max(k for k, a in enumerate(actions) if a.name in _PUTS and a.args[0] == item)
        return placement_reason(problem, item, dest, trace[j], evidence)
    if name in _PUTS:
        item, fixture = args[0], args[-1]
        if _picked_again(actions, i):
            return f"frees a hand; {item} is taken on later"
        return placement_reason(problem, item, fixture, trace[i], evidence)
    return "a step of the plan"
