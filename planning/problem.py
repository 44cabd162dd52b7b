"""A cleanup problem as both PDDL text and plain facts.

The planner needs text; the verifier, tests and reports need the facts. Keeping
both in one value means the text sent to Fast Downward is exactly the facts the
Python evaluator reasons about.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from pddl.logic.base import And
from pddl.logic.predicates import Predicate
from pddl.parser.problem import ProblemParser

from planning.errors import MappingError

Atom = tuple[str, ...]  # ("at", "onion", "kitchen_counter"), ("hands-empty",)

# Order of the init section: fixtures first, then where things are, then the rest.
_INIT_ORDER = ("immobile", "opened", "turned-on", "at", "holding-left", "holding-right", "in-scope")


@dataclass(frozen=True)
class MappedProblem:
    """A PDDL problem for the kitchen domain and the facts it states."""

    text: str
    objects: dict[str, str]  # name -> PDDL type
    init: frozenset[Atom]
    goal: list[Atom]
    scope: list[str]  # sorted names of the items the cleanup may move and must make safe
    name: str = "cleanup"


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
) -> str:
    """PDDL text, deterministic: objects grouped by type, init and goal in a fixed order."""
    by_type: dict[str, list[str]] = {}
    for obj, typ in objects.items():
        by_type.setdefault(typ, []).append(obj)
    lines = [f"(define (problem {name})", f"  (:domain {domain_name})", "  (:objects"]
    lines += [f"    {' '.join(sorted(names))} - {typ}" for typ, names in sorted(by_type.items())]
    lines[-1] += ")"
    lines.append("  (:init")
    lines += [f"    {atom_str(a)}" for a in sorted(init, key=_init_key)]
    lines[-1] += ")"
    lines.append("  (:goal (and")
    lines += [f"    {atom_str(a)}" for a in goal]
    lines[-1] += ")))"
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
    parsed = ProblemParser()(text)
    objects: dict[str, str] = {}
    for const in parsed.objects:
        tags = sorted(str(t) for t in const.type_tags) or ["object"]
        if len(tags) != 1:
            raise MappingError(f"object {const.name} has several types {tags}")
        objects[str(const.name)] = tags[0]
    init = frozenset(_atom(f) for f in parsed.init)
    goal_f = parsed.goal
    operands = goal_f.operands if isinstance(goal_f, And) else (goal_f,)
    goal = [_atom(f) for f in operands]
    scope = sorted(a[1] for a in init if a[0] == "in-scope")
    return MappedProblem(
        text=text, objects=objects, init=init, goal=goal, scope=scope, name=str(parsed.name)
    )
