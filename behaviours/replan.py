"""Replan: look at the world, then plan the cleanup off the tick thread.

The snapshot is taken on the tick thread (pybullet is not thread-safe); the
planner (planning.planner: mapping, Fast Downward, the plan check) runs in a
worker thread while the tree keeps ticking and the robot holds still. When the
plan arrives, the cleanup subtree is built from it and put into the `execute`
Sequence that follows. If the planner fails or runs past its bound, the
rule-based safe stop takes its place: put down what is held, close doors,
switch devices off.
"""

from __future__ import annotations

import concurrent.futures

import py_trees
from py_trees.common import Access, Status

from behaviours import keys
from behaviours.cleanup import action_subtree
from behaviours.context import RunContext, UsesRunContext, now
from behaviours.interruptions import RequestKind
from behaviours.lifecycle import LifecycleState
from planning.planner import CleanupOutcome, PlanSource
from world.state import WorldState

_EXECUTOR = concurrent.futures.ThreadPoolExecutor(max_workers=2, thread_name_prefix="planner")
_ANSWER_GRACE_S = 2.0  # past the planner's own bound, the future is given up


class Replan(UsesRunContext, py_trees.behaviour.Behaviour):
    """RUNNING while the planner works; SUCCESS once a cleanup subtree is in place."""

    def __init__(self, execute: py_trees.composites.Sequence) -> None:
        super().__init__(name="replan")
        self.execute = execute
        self.future: concurrent.futures.Future[CleanupOutcome] | None = None
        self.world: WorldState | None = None
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.READ)


    def initialise(self) -> None:
        """Each attempt: look now, and hand the planner its job unless this is a drop
        or an escalation (those need no planner)."""
        ctx = self.ctx
        record = ctx.cleanup
        record.attempts += 1
        if record.started_wall is None:
            record.started_wall = now()
        self.future = None
        record.planning_since = None
        request = self.blackboard.get(keys.ABORT_REQUEST)
        if request is not None and request.kind is RequestKind.DROP:
            self.feedback_message = "drop: no cleanup"
            return
        ctx.enter(LifecycleState.PLANNING)
        t0 = now()
        self.world = ctx.kitchen.snapshot()
        ctx.timings_ms["snapshot"] = (now() - t0) * 1000
        if ctx.requests.escalated:
            self.feedback_message = "escalated: safe stop"
            return
        scope = ctx.scope_request()
        self.future = _EXECUTOR.submit(ctx.planner.plan, self.world, scope)
        ctx.wake.clear()
        self.future.add_done_callback(lambda _future: ctx.wake.set())
        record.planning_since = now()
        self.feedback_message = "planning"
        ctx.background_busy = True
        size = len(scope) if scope is not None else len(self.world.items)
        ctx.say(f"planning cleanup (attempt {record.attempts}) over {size} items")

    def update(self) -> Status:
        """Every tick: RUNNING until the plan (or the safe stop) is inserted; never blocks."""
        ctx = self.ctx
        if self.future is None and ctx.requests.escalated:
            return self._safe_stop("a second abort came within the escalation window")
        if self.future is None:  # drop
            ctx.cleanup.take(CleanupOutcome(PlanSource.NONE, [], 0, [], None))
            return self._install(ctx)
        started = ctx.cleanup.planning_since or now()
        elapsed = now() - started
        ctx.background_busy = not self.future.done()
        if not self.future.done():
            self.feedback_message = f"planning {elapsed:.2f} s"
            if elapsed <= ctx.planner.settings.timeout_s + _ANSWER_GRACE_S:
                return Status.RUNNING
            self.future.cancel()
            return self._safe_stop("planner did not answer within its bound")
        try:
            outcome = self.future.result()
        except Exception as err:
            return self._safe_stop(f"planning raised {type(err).__name__}: {err}")
        ctx.timings_ms["mapping"] = outcome.mapping_ms
        ctx.timings_ms["planning"] = outcome.planning_ms
        if outcome.first_plan_ms is not None:
            ctx.timings_ms["first_plan"] = outcome.first_plan_ms
        self._taken(ctx, outcome)
        if outcome.solved:
            ctx.say(f"plan of {len(outcome.actions)} actions, cost {outcome.cost}, by "
                    f"{outcome.config} in {outcome.planning_ms:.0f} ms")
        else:
            ctx.say("no configuration of the planner found a checked plan: safe stop")
        return self._install(ctx)

    def terminate(self, new_status: Status) -> None:
        """On any end: the tick loop stops pacing for the planner; an interrupted
        attempt gives up its future (a running planner call ends on its own bound)."""
        if self.context is not None:
            self.context.background_busy = False
            self.context.cleanup.planning_since = None
        if new_status == Status.INVALID and self.future is not None and not self.future.done():
            self.future.cancel()


    def _taken(self, ctx: RunContext, outcome: CleanupOutcome) -> None:
        ctx.cleanup.take(outcome)
        ctx.covered(outcome.scope)
        first = ctx.requests.landed
        if first is not None and ctx.cleanup.attempts == 1:
            ctx.timings_ms["abort_to_plan"] = (now() - first.requested_wall) * 1000

    def _safe_stop(self, reason: str) -> Status:
        ctx = self.ctx
        ctx.say(f"{reason}: safe stop")
        world = self.world if self.world is not None else ctx.kitchen.snapshot()
        self._taken(ctx, ctx.planner.safe_stop(world, reason, ctx.scope_request()))
        return self._install(ctx)

    def _install(self, ctx: RunContext) -> Status:
        actions = ctx.cleanup.plan or []
        subtrees = [action_subtree(a.name, a.args) for a in actions]
        self.execute.remove_all_children()
        self.execute.add_children(subtrees)
        for subtree in subtrees:
            for node in subtree.iterate():
                node.setup(context=ctx)
        self.feedback_message = f"{len(actions)} action{'' if len(actions) == 1 else 's'} inserted"
        ctx.note("cleanup inserted")
        if ctx.cleanup.plan_source is not PlanSource.NONE:
            ctx.enter(LifecycleState.CLEANING)
        return Status.SUCCESS
