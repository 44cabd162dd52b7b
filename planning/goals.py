"""Which goal atoms of a cleanup problem do not hold: planning.safety.unmet's
atoms, without the words.

The planner asks this of the whole kitchen before a large cleanup (is there
anything to do; which items are still to move), after its item batches
(did a later batch undo an earlier one) and at the end (is the joined plan
safe). `safety.unmet` also writes each violation's message, and finding where
each item is reads every fact once per violation: at 400 items out of place
that took 10-30 s a call (measured), of a 1-2 s judgement. The messages are
only read when a joined plan fails its check.

A judgement of many items keeps each item's verdict under what it read
(planning.judged) and judges again only the items whose inputs changed.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace
from pathlib import Path

from planning.domain import DOMAIN_PATH
from planning.evaluator import evaluator
from planning.judged import item_inputs, keep_verdict, kept_verdict
from planning.problem import ITEM_GOALS, Atom, MappedProblem
from planning.safety import _goal_part as goal_part  # (the same objects and facts)

KEEP_ABOVE = 24  # item goals: fewer are judged at once, without keeping verdicts


def unmet_goals(problem: MappedProblem, facts: Iterable[Atom] | None = None, *,
                domain_path: Path | str = DOMAIN_PATH) -> list[Atom]:
    """The goal atoms of `problem` (in goal order) that do not hold in `facts` (basic
    facts; default: its init): exactly the atoms of `safety.unmet`'s violations."""
    ev = evaluator(domain_path)
    basic = ev.basic_facts(problem.init if facts is None else facts)
    items = [g for g in problem.goal if g[0] in ITEM_GOALS and len(g) == 2]
    if len(items) <= KEEP_ABOVE:
        return _unmet(problem, basic, problem.goal, domain_path)
    inputs = item_inputs(problem.objects, problem.roles, basic, [g[1] for g in items])
    domain = str(domain_path)
    known: dict[Atom, bool] = {}
    todo: list[Atom] = []
    for g in items:
        holds = kept_verdict((domain, g, inputs[g[1]]))
        if holds is None:
            todo.append(g)
        else:
            known[g] = holds
    item_set = set(items)
    asked = todo + [g for g in problem.goal if g not in item_set]
    unmet = set(_unmet(problem, basic, asked, domain_path))
    for g in todo:
        keep_verdict((domain, g, inputs[g[1]]), g not in unmet)
    return [g for g in problem.goal if g in unmet or known.get(g) is False]


def _unmet(problem: MappedProblem, basic: frozenset[Atom], goal: Sequence[Atom],
           domain_path: Path | str) -> list[Atom]:
    if not goal:
        return []
    part = problem if goal is problem.goal else replace(problem, goal=list(goal))
    objects, judged = goal_part(part, basic)
    state = evaluator(domain_path).closure(judged, objects, only={a[0] for a in goal})
    return [g for g in goal if g not in state]

