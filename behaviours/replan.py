"""Replan: look at the world, map it to PDDL and plan the cleanup off the tick thread.

The snapshot is taken on the tick thread (pybullet is not thread-safe);
mapping and Fast Downward run in a worker thread while the tree keeps
ticking and the robot holds still. When the plan arrives, the cleanup
subtree is built from it and put into the `execute` Sequence that follows.
If the planner fails or runs past its bound, a rule-based safe stop takes
its place: put down what is held, close doors, switch devices off.
"""

from __future__ import annotations

import concurrent.futures
from typing import Any

import py_trees
from py_trees.common import Access, Status

from behaviours import keys
from behaviours.cleanup import action_subtree
from behaviours.context import RunContext, now
from planning import mapper
from planning.cleanup import CleanupPlan, plan_cleanup
from planning.plan import PlanAction
from planning.safe_stop import safe_stop_plan

_EXECUTOR = concurrent.futures.ThreadPoolExecutor(max_workers=2, thread_name_prefix="planner")


def _plan_in_worker(world: Any, ctx: RunContext, scope: set[str] | None
                    ) -> tuple[Any, CleanupPlan, float, float]:
    t0 = now()
    # The planner sees only what this cleanup can touch or needs (issue 6: 400
    # items, 5 in scope, 4.6 s -> 0.4 s); every plan is still checked on the
    # whole world (planning.check).
    problem = mapper.map_world(world, ctx.types, scope, store_in=ctx.store_in,
                               prune_ranks=True, prune_objects=True)
    t1 = now()
    result = plan_cleanup(problem, deadline_s=ctx.planner_timeout, improve_s=ctx.improve_s,
                          configs=ctx.planner_configs, evidence=ctx.evidence)
    return problem, result, (t1 - t0) * 1000, (now() - t1) * 1000


class Replan(py_trees.behaviour.Behaviour):
    """RUNNING while the planner works; SUCCESS once a cleanup subtree is in place."""

    def __init__(self, execute: py_trees.composites.Sequence) -> None:
        super().__init__(name="replan")
        self.execute = execute
        self.context: RunContext | None = None
        self.future: concurrent.futures.Future | None = None
        self.started = 0.0
        self.world: Any = None
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.READ)

    def setup(self, **kwargs: Any) -> None:
        self.context = kwargs.get("context")

    def initialise(self) -> None:
        ctx = self.context
        assert ctx is not None
        ctx.cleanup_attempts += 1
        if ctx.cleanup_started_wall is None:
            ctx.cleanup_started_wall = now()
        self.started = now()
        self.future = None
        request = self.blackboard.get(keys.ABORT_REQUEST)
        if request is not None and request.kind == "drop":
            self.feedback_message = "drop: no cleanup"
            return
        t0 = now()
        self.world = ctx.kitchen.snapshot()
        ctx.timings_ms["snapshot"] = (now() - t0) * 1000
        scope = ctx.scope_items(self.world)
        ctx.scope = sorted(scope) if scope is not None else sorted(self.world.items)
        if ctx.escalated:
            self.feedback_message = "escalated: safe stop"
            return
        self.future = _EXECUTOR.submit(_plan_in_worker, self.world, ctx, scope)
        ctx.wake.clear()
        self.future.add_done_callback(lambda _future: ctx.wake.set())
        self.feedback_message = "planning"
        ctx.background_busy = True
        ctx.say(f"planning cleanup (attempt {ctx.cleanup_attempts}) over {len(ctx.scope)} items")

    def update(self) -> Status:
        ctx = self.context
        assert ctx is not None
        if self.future is None and ctx.escalated:
            return self._fallback("a second abort came within the escalation window")
        if self.future is None:  # drop
            ctx.plan, ctx.plan_source, ctx.plan_cost = [], "none", 0
            self._install([])
            return Status.SUCCESS
        elapsed = now() - self.started
        ctx.background_busy = not self.future.done()
        if not self.future.done():
            self.feedback_message = f"planning {elapsed:.2f} s"
            if elapsed <= ctx.planner_timeout + 2.0:
                return Status.RUNNING
            self.future.cancel()
            return self._fallback("planner did not answer within its bound")
        try:
            problem, result, mapping_ms, planning_ms = self.future.result()
        except Exception as err:
            return self._fallback(f"planning raised {type(err).__name__}: {err}")
        ctx.problem_pddl = result.problem.text
        ctx.scope = list(problem.scope)
        ctx.timings_ms["mapping"] = mapping_ms
        ctx.timings_ms["planning"] = planning_ms
        if result.first_plan_ms is not None:
            ctx.timings_ms["first_plan"] = result.first_plan_ms
        ctx.planner_status = result.status
        ctx.planner_attempts = [str(a) for a in result.attempts]
        ctx.planning_notes.extend(result.notes)
        self._record_abort_to_plan()
        if not result.solved:
            return self._fallback("no configuration of the planner found a checked plan")
        ctx.plan, ctx.plan_cost = list(result.actions), result.cost
        ctx.plan_source, ctx.planner_config = "fast-downward", result.config
        ctx.plan_explanations = list(result.explanation)
        ctx.say(f"plan of {len(result.actions)} actions, cost {result.cost}, by {result.config} "
                f"in {planning_ms:.0f} ms")
        return self._install(result.actions)

    def _record_abort_to_plan(self) -> None:
        ctx = self.context
        assert ctx is not None
        if ctx.abort is not None and ctx.cleanup_attempts == 1:
            ctx.timings_ms["abort_to_plan"] = (now() - ctx.abort.requested_wall) * 1000

    def _fallback(self, reason: str) -> Status:
        ctx = self.context
        assert ctx is not None
        ctx.planning_notes.append(f"{reason}; falling back to the safe stop")
        ctx.say(f"{reason}: safe stop")
        self._record_abort_to_plan()
        world = self.world if self.world is not None else ctx.kitchen.snapshot()
        actions = safe_stop_plan(world, ctx.types, store_in=ctx.store_in)
        ctx.plan, ctx.plan_cost, ctx.plan_source = actions, None, "safe-stop"
        ctx.plan_explanations = [f"{a}: safe stop" for a in actions]
        return self._install(actions)

    def _install(self, actions: list[PlanAction]) -> Status:
        ctx = self.context
        assert ctx is not None
        subtrees = [action_subtree(a.name, a.args) for a in actions]
        self.execute.remove_all_children()
        self.execute.add_children(subtrees)
        for subtree in subtrees:
            for node in subtree.iterate():
                node.setup(context=ctx)
        self.feedback_message = f"{len(actions)} action{'' if len(actions) == 1 else 's'} inserted"
        ctx.note("cleanup inserted")
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if self.context is not None:
            self.context.background_busy = False
        if new_status == Status.INVALID and self.future is not None and not self.future.done():
            self.future.cancel()
