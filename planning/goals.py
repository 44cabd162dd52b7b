"""Which goal atoms of a cleanup problem do not hold: planning.safety.unmet's
atoms, without the words.

The planner asks this of the whole kitchen before a large cleanup (is there
anything to do; which items are still to move), after its item batches
(did a later batch undo an earlier one) and at the end (is the joined plan
safe). `safety.unmet` also writes each violation's message, and finding where
each item is reads every fact once per violation: at 400 items out of place
that took 10-30 s a call (measured), of a 1-2 s judgement. The messages are
only read when a joined plan fails its check.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from planning.domain import DOMAIN_PATH
from planning.evaluator import evaluator
from planning.problem import Atom, MappedProblem
from planning.safety import _goal_part as goal_part  # (the same objects and facts)


def unmet_goals(problem: MappedProblem, facts: Iterable[Atom] | None = None, *,
                domain_path: Path | str = DOMAIN_PATH) -> list[Atom]:
    """The goal atoms of `problem` (in goal order) that do not hold in `facts` (basic
    facts; default: its init): exactly the atoms of `safety.unmet`'s violations."""
    ev = evaluator(domain_path)
    basic = ev.basic_facts(problem.init if facts is None else facts)
    objects, judged = goal_part(problem, basic)
    state = ev.closure(judged, objects, only={a[0] for a in problem.goal})
    return [g for g in problem.goal if g not in state]
