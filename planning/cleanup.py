"""The cleanup planner for one mapped problem: one problem or batches.

    result = plan_cleanup(problem, deadline_s=5.0, improve_s=1.0, evidence=evidence)
    if result.solved:            # checked (planning.check) against `result.problem`
        insert(result.actions)   # result.explanation: one line per action

A scope of more than BATCH_ABOVE items, or with more doors and devices to close
than a batch takes, is planned in batches of the items still to move, then of
the doors (planning.batches); anything smaller is one problem on the fallback ladder
(planning.ladder). Callers with a world state use planning.planner instead,
which maps, plans, falls back to the safe stop and judges.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

from planning.batches import (
    BATCH_ABOVE,
    BATCH_ITEMS,
    FIRST_BATCH_ITEMS,
    OnBatch,
    doors_to_close,
    first_pending,
    plan_in_batches,
)
from planning.domain import DOMAIN_PATH
from planning.goals import unmet_goals
from planning.ladder import (
    COSTED,
    COSTED_LAMA,
    DEFAULT_LADDER,
    UNIT_FF,
    Attempt,
    CleanupPlan,
    PlannerConfig,
    plan_problem,
)
from planning.problem import MappedProblem

NOTHING_TO_DO = "nothing to do"  # the `config` of a cleanup that needed no planner

__all__ = [
    "COSTED", "COSTED_LAMA", "DEFAULT_LADDER", "NOTHING_TO_DO", "UNIT_FF", "Attempt", "CleanupPlan",
    "PlannerConfig", "batched", "plan_cleanup",
]


def plan_cleanup(
    problem: MappedProblem,
    deadline_s: float,
    *,
    improve_s: float | None = None,
    configs: Sequence[PlannerConfig] | None = None,
    evidence: Mapping[str, str] | None = None,
    domain_path: Path | str = DOMAIN_PATH,
    use_val: bool = False,
    use_worker: bool | None = None,
    batch_items: int | None = None,
    on_batch: OnBatch | None = None,
    cancelled: Callable[[], bool] | None = None,
) -> CleanupPlan:
    """Plan the cleanup of `problem` within `deadline_s` seconds (wall, all of it).

    `batch_items`: plan a scope of more items than that in batches of that many,
    of the items still to move only; None: batches of BATCH_ITEMS above
    BATCH_ABOVE items; 0: one problem whatever its size. `on_batch` and
    `cancelled` stream the batches (planning.batches.plan_in_batches); one
    problem is never streamed, but `cancelled` stops its planner call too. The
    other arguments go to planning.ladder.plan_problem (and to every batch).
    """
    if deadline_s <= 0:
        raise ValueError(f"deadline_s must be positive, got {deadline_s}")
    start = time.perf_counter()
    if batched(problem, batch_items):
        # The first batch is found without judging the whole kitchen (the rest are
        # found from the state it leaves), so that the robot starts on it sooner;
        # when every unit was judged on the way, that was the whole judgement.
        size = _batch_sizes(batch_items)[1]
        first, more = first_pending(problem, min(size, FIRST_BATCH_ITEMS), domain_path)
        scope = set(problem.scope)
        if not more and not first and not unmet_goals(replace(problem, goal=[
                g for g in problem.goal if not (len(g) > 1 and g[1] in scope)]),
                domain_path=domain_path):
            return _nothing_to_do(problem)
        return _since(start, plan_in_batches(
            problem, _left(start, deadline_s), batch_items=size,
            improve_s=improve_s, configs=configs, evidence=evidence,
            domain_path=domain_path, use_val=use_val, use_worker=use_worker,
            first=first if more else None, items=None if more else set(first),
            on_batch=on_batch, cancelled=cancelled))
    if not unmet_goals(problem, domain_path=domain_path):
        return _nothing_to_do(problem)
    return _since(start, plan_problem(
        problem, _left(start, deadline_s), improve_s=improve_s,
        configs=configs, evidence=evidence, domain_path=domain_path, use_val=use_val,
        use_worker=use_worker, cancel=cancelled))


def _nothing_to_do(problem: MappedProblem) -> CleanupPlan:
    # Nothing to mend: the empty plan is the best there is; no planner call, and no
    # anytime search left improving a plan of cost 0.
    return CleanupPlan(True, [], 0, NOTHING_TO_DO, problem,
                       notes=[*problem.notes, "nothing to clean: every goal holds"])


def batched(problem: MappedProblem, batch_items: int | None = None) -> bool:
    """Whether plan_cleanup may plan `problem` in batches: its scope is large, or
    it has more doors and devices to close than one batch takes (one problem
    closing 29 doors found a walk twice as long first, and improved it for
    longer than four door batches took to plan, measured)."""
    above, size = _batch_sizes(batch_items)
    return size > 0 and (len(problem.scope) > above or len(doors_to_close(problem)) > size)


def _batch_sizes(batch_items: int | None) -> tuple[int, int]:
    """(scopes above this are batched, items per batch): see plan_cleanup."""
    if batch_items is None:
        return BATCH_ABOVE, BATCH_ITEMS
    return batch_items, batch_items


def _left(start: float, deadline_s: float) -> float:
    # (what judging the kitchen took is the planner's no more; a deadline it ate up
    # leaves the rungs no time: they record that, see planning.ladder)
    return max(1e-3, deadline_s - (time.perf_counter() - start))


def _since(start: float, result: CleanupPlan) -> CleanupPlan:
    """`result` timed from `start` (this call's), not from the planner's own start:
    what came before (judging the kitchen, choosing the items) delays the first
    motion too."""
    before = (time.perf_counter() - start) * 1000 - result.total_ms
    first = None if result.first_plan_ms is None else result.first_plan_ms + before
    return replace(result, total_ms=result.total_ms + before, first_plan_ms=first)
