"""A cleanup problem as both PDDL text and plain facts.

The planner needs text; the verifier, tests and reports need the facts. Keeping
both in one value means the text sent to Fast Downward is exactly the facts the
Python evaluator reasons about.
"""

from __future__ import annotations

from collections.abc import Container, Iterable, Mapping
from dataclasses import dataclass, field

from pddl.logic.base import And
from pddl.logic.functions import EqualTo as FunctionEqualTo
from pddl.logic.functions import NumericFunction, NumericValue
from pddl.logic.predicates import Predicate

from planning.errors import MappingError

Atom = tuple[str, ...]  # ("at", "onion", "kitchen_counter"), ("hands-empty",)
Term = tuple[str, ...]  # a ground function term: ("travel-cost", "fridge", "drawer")

# Order of the init section: fixtures first, then where things are, then the rest.
_INIT_ORDER = (
    "immobile", "role-fridge", "role-drawer", "role-cabinet", "role-pantry", "role-counter",
    "role-trash", "opened", "ajar", "turned-on", "robot-at", "at", "holding-left", "holding-right",
    "left-free", "right-free", "dropped-near", "in-scope", "cookware", "store-in",
    "rank0", "rank1", "rank2", "rank3", "hot", "bakes",
    "uncapped", "cap-level", "filled", "first-level", "top-level", "next",
)  # fmt: skip
ROLE_PREFIX = "role-"
# The predicates that several readers of a problem pick out by name (the domain,
# pddl/kitchen.pddl, declares them).
RANK_PREDICATES = ("rank0", "rank1", "rank2", "rank3")
BETTER_RANKS = RANK_PREDICATES[:3]  # free0..free2 read whether these places have room
SLOT_PREDICATES = ("uncapped", "filled", "cap-level", "first-level", "top-level", "next")
ITEM_GOALS = ("safe-perishable", "safe-nonperishable", "safe-utensil", "safe-vessel",
              "safe-disposable", "safe-unknown")
FIXTURE_GOALS = ("safe-clopenable", "safe-device")  # they read only their fixture's facts


@dataclass(frozen=True)
class MappedProblem:
    """A PDDL problem for the kitchen domain and the facts it states.

    Beside the PDDL (`text`, and the same as facts: `objects`, `init`, `goal`,
    `functions`), what the mapper read off the world to state it, for
    explanations and reports: each fixture's role, each container's capacity
    and initial direct count, each item's category, the scene's `store_in`.
    """

    text: str
    objects: dict[str, str]  # name -> PDDL type
    init: frozenset[Atom]
    goal: list[Atom]
    scope: list[str]  # sorted names of the items the cleanup may move and must make safe
    name: str = "cleanup"
    functions: dict[Term, int] = field(default_factory=dict)  # static costs (no total-cost)
    roles: dict[str, str] = field(default_factory=dict)  # fixture -> fridge, drawer, ...
    capacity: dict[str, int] = field(default_factory=dict)  # container -> capacity
    contents: dict[str, int] = field(default_factory=dict)  # container -> things directly in it
    categories: dict[str, str] = field(default_factory=dict)  # item -> perishable, cookware, ...
    store_in: dict[str, str] = field(default_factory=dict)  # item -> fixture (the scene's choice)
    notes: list[str] = field(default_factory=list)  # what the mapper noticed ("fridge full (8/8)")
    # Objects stated in `objects`/`init` but left out of `text` (the mapper's
    # pruning): no plan for this cleanup needs them; check_plan replays on all.
    hidden: frozenset[str] = frozenset()
    # Places (rank0..rank2 facts) left out of `init` because the simulation found
    # no room for the item there: kept for the verdict's and explanations' words.
    unfit: frozenset[Atom] = frozenset()
    # Degrees Celsius of the items stated (hot ...), for the verdict's words.
    temperatures: dict[str, float] = field(default_factory=dict)

    @property
    def costed(self) -> bool:
        """The problem states action costs (the domain's cost functions)."""
        return bool(self.functions)


def with_contents(names: Iterable[str], children: Mapping[str, Iterable[str]]) -> set[str]:
    """`names` and everything inside them, through nested containers (`children`:
    container -> what rests directly in it)."""
    out = set(names)
    todo = list(out)
    while todo:
        for child in children.get(todo.pop(), ()):
            if child not in out:
                out.add(child)
                todo.append(child)
    return out


def what_rests_where(facts: Iterable[Atom]) -> tuple[dict[str, str], dict[str, list[str]]]:
    """From the `at` facts among `facts`: what each thing rests directly in, and
    what rests directly in each container."""
    parent: dict[str, str] = {}
    children: dict[str, list[str]] = {}
    for a in facts:
        if a[0] == "at":
            parent[a[1]] = a[2]
            children.setdefault(a[2], []).append(a[1])
    return parent, children


def outermost_below(name: str, parent: Mapping[str, str], stops: Container[str]) -> str:
    """`name`'s outermost container (or itself) below the first of `stops` (its
    fixture, the floor) along `parent` (what rests directly in what): what moves
    when it moves."""
    root, seen = name, {name}
    while (up := parent.get(root)) is not None and up not in stops and up not in seen:
        seen.add(up)
        root = up
    return root


def better_places(ranks: Iterable[Atom], at: str | None) -> list[str]:
    """Of an item's rank facts, the places of a better rank than `at`, the fixture
    it rests in: only their room decides whether it is put away there (stowed,
    pddl/kitchen.pddl: in a place of rank r, and no place of a rank below r with
    room). All its places of rank 0-2 when it rests in none of its own."""
    ranks = list(ranks)
    here = min((RANK_PREDICATES.index(a[0]) for a in ranks if a[2] == at),
               default=len(BETTER_RANKS))
    return [a[2] for a in ranks if a[0] in BETTER_RANKS[:here]]


def atom_str(atom: Atom) -> str:
    """`("at", "onion", "fridge")` as PDDL: `(at onion fridge)`."""
    return "(" + " ".join(atom) + ")"


def _init_key(atom: Atom) -> tuple[int, Atom]:
    rank = _INIT_ORDER.index(atom[0]) if atom[0] in _INIT_ORDER else len(_INIT_ORDER)
    return rank, atom


def render_problem(
    objects: dict[str, str],
    init: Iterable[Atom],
    goal: Iterable[Atom],
    *,
    name: str = "cleanup",
    domain_name: str = "kitchen",
    functions: Mapping[Term, int] | None = None,
) -> str:
    """PDDL text, deterministic: objects grouped by type, init and goal in a fixed order.

    With `functions` (the static cost terms), the init also sets `(total-cost)`
    to 0 and the problem asks to minimize it.
    """
    by_type: dict[str, list[str]] = {}
    for obj, typ in objects.items():
        by_type.setdefault(typ, []).append(obj)
    lines = [f"(define (problem {name})", f"  (:domain {domain_name})", "  (:objects"]
    lines += [f"    {' '.join(sorted(names))} - {typ}" for typ, names in sorted(by_type.items())]
    lines[-1] += ")"
    lines.append("  (:init")
    lines += [f"    {atom_str(a)}" for a in sorted(init, key=_init_key)]
    if functions is not None:
        lines.append("    (= (total-cost) 0)")
        lines += [f"    (= {atom_str(t)} {v})" for t, v in sorted(functions.items())]
    lines[-1] += ")"
    lines.append("  (:goal (and")
    lines += [f"    {atom_str(a)}" for a in goal]
    lines[-1] += "))"
    if functions is not None:
        lines.append("  (:metric minimize (total-cost))")
    lines[-1] += ")"
    return "\n".join(lines) + "\n"


def _atom(formula: object) -> Atom:
    if not isinstance(formula, Predicate):
        raise MappingError(f"expected a ground atom, found {formula}")
    return (str(formula.name), *(str(t.name) for t in formula.terms))


def problem_from_pddl(text: str) -> MappedProblem:
    """Read a hand-written problem (e.g. pddl/problems/*.pddl) into a MappedProblem.

    Only what the mapper itself produces is accepted: typed objects, ground
    init atoms and a goal that is a conjunction of ground atoms.
    """
    from pddl.parser.problem import ProblemParser  # (its grammar: ~20 ms, rarely needed)

    parsed = ProblemParser()(text)
    objects: dict[str, str] = {}
    for const in parsed.objects:
        tags = sorted(str(t) for t in const.type_tags) or ["object"]
        if len(tags) != 1:
            raise MappingError(f"object {const.name} has several types {tags}")
        objects[str(const.name)] = tags[0]
    atoms: set[Atom] = set()
    functions: dict[Term, int] = {}
    for f in parsed.init:
        if isinstance(f, FunctionEqualTo):
            term, value = _function_value(f)
            if term != ("total-cost",):
                functions[term] = value
        else:
            atoms.add(_atom(f))
    init = frozenset(atoms)
    goal_f = parsed.goal
    operands = goal_f.operands if isinstance(goal_f, And) else (goal_f,)
    goal = [_atom(f) for f in operands]
    scope = sorted(a[1] for a in init if a[0] == "in-scope")
    return MappedProblem(
        text=text,
        objects=objects,
        init=init,
        goal=goal,
        scope=scope,
        name=str(parsed.name),
        functions=functions,
        **facts_metadata(objects, init),
    )


def _function_value(f: FunctionEqualTo) -> tuple[Term, int]:
    left, right = f.operands
    if isinstance(left, NumericValue):
        left, right = right, left
    if not isinstance(left, NumericFunction) or not isinstance(right, NumericValue):
        raise MappingError(f"expected (= (function ...) number), found {f}")
    value = float(right.value)
    if value != int(value) or value < 0:
        raise MappingError(f"costs must be whole non-negative numbers, found {f}")
    return (str(left.name), *(str(t.name) for t in left.terms)), int(value)


def facts_metadata(objects: Mapping[str, str], init: Iterable[Atom]) -> dict[str, dict]:
    """Roles, capacities, contents, categories and store_in as far as the facts state
    them (for a problem read from a file; the mapper knows them first-hand)."""
    init = set(init)
    roles = {a[1]: a[0].removeprefix(ROLE_PREFIX) for a in init if a[0].startswith(ROLE_PREFIX)}
    contents: dict[str, int] = {}
    for a in init:
        if a[0] == "at":
            contents[a[2]] = contents.get(a[2], 0) + 1
    capacity = {a[1]: int(a[2].rsplit("-", 1)[-1]) for a in init if a[0] == "cap-level"}
    cookware = {a[1] for a in init if a[0] == "cookware"}
    categories = {
        n: "cookware" if n in cookware else t
        for n, t in objects.items()
        if t in ("perishable", "nonperishable", "utensil", "vessel", "disposable", "unknown")
    }
    store_in = {a[1]: a[2] for a in init if a[0] == "store-in"}
    return {
        "roles": roles,
        "capacity": capacity,
        "contents": contents,
        "categories": categories,
        "store_in": store_in,
    }
