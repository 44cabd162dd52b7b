"""Replan: look at the world, then plan the cleanup off the tick thread.

The snapshot is taken on the tick thread (pybullet is not thread-safe); the
planner (planning.planner: mapping, Fast Downward, the plan check) runs in a
worker thread while the tree keeps ticking and the robot holds still. When the
plan arrives, the cleanup subtree is built from it and put into the `execute`
Sequence that follows. If the planner fails or runs past its bound, the
rule-based safe stop takes its place: put down what is held, close doors,
switch devices off.

A large scope is planned in batches and streamed: the first checked batch
goes into `execute` at once, followed by a `NextBatches` node that inserts
each later batch behind itself as it arrives, so the robot works while the
planner plans from the state the earlier batches leave. Stopping the
attempt (a nested abort) cancels the batches not yet planned; a stream whose
joined plan fails in the end fails the attempt, and the retry looks again.
"""

from __future__ import annotations

import concurrent.futures
import os
import queue
import threading

import py_trees
from py_trees.common import Access, Status

from behaviours import keys
from behaviours.cleanup import action_subtree
from behaviours.context import RunContext, UsesRunContext, now
from behaviours.interruptions import RequestKind
from behaviours.lifecycle import LifecycleState
from planning.plan import PlanAction
from planning.planner import CleanupOutcome, PlanSource
from world.state import WorldState

_EXECUTOR = concurrent.futures.ThreadPoolExecutor(max_workers=2, thread_name_prefix="planner")


def _fresh_executor() -> None:
    # A forked process (the sweep's cases, executive/tools/sweep_fork.py) has none of
    # its parent's threads, but the executor it inherits counts them as idle and
    # would queue the plan for no one: the child gets an executor of its own.
    global _EXECUTOR
    _EXECUTOR = concurrent.futures.ThreadPoolExecutor(max_workers=2,
                                                      thread_name_prefix="planner")


os.register_at_fork(after_in_child=_fresh_executor)
_ANSWER_GRACE_S = 2.0  # past the planner's own bound, the future is given up


class PlanStream:
    """One planner call whose batches arrive while it runs: the planner's thread
    puts each checked batch here, the tick thread takes them; `cancel` stops
    the batches not yet planned."""

    def __init__(self, ctx: RunContext) -> None:
        self.ctx = ctx
        self.batches: queue.SimpleQueue[list[PlanAction]] = queue.SimpleQueue()
        self.cancel = threading.Event()
        self.future: concurrent.futures.Future[CleanupOutcome] | None = None
        self.inserted = 0  # batches put into the tree so far

    def submit(self, world: WorldState, scope: set[str] | None) -> None:
        ctx = self.ctx
        self.future = _EXECUTOR.submit(ctx.planner.plan, world, scope,
                                       on_batch=self._arrived, cancelled=self.cancel.is_set)
        self.future.add_done_callback(self._finished)

    def _arrived(self, actions: list[PlanAction]) -> None:  # the planner's thread
        self.batches.put(actions)
        self.ctx.wake.set()

    def _finished(self, _future: object) -> None:  # the planner's thread
        self.ctx.background_busy = False
        self.ctx.wake.set()

    def stop(self) -> None:
        """Idempotent: no more batches are planned; a running call ends on its own."""
        self.cancel.set()
        if self.future is not None and not self.future.done():
            self.future.cancel()

    def take(self) -> list[list[PlanAction]]:
        """The batches that arrived since the last call (tick thread)."""
        out = []
        while True:
            try:
                out.append(self.batches.get_nowait())
            except queue.Empty:
                return out

    def insert(self, execute: py_trees.composites.Sequence,
               batches: list[list[PlanAction]], more: bool) -> None:
        """Append `batches` to `execute`, and a NextBatches node when `more` will come."""
        ctx = self.ctx
        landed = ctx.requests.landed
        for actions in batches:
            subtrees = [action_subtree(a.name, a.args) for a in actions]
            execute.add_children(subtrees)
            for subtree in subtrees:
                for node in subtree.iterate():
                    node.setup(context=ctx)
            self.inserted += 1
            if landed is not None and ctx.cleanup.attempts == 1:
                ctx.timings_ms[f"batch_{self.inserted}_inserted"] = (
                    (now() - landed.requested_wall) * 1000)
        if more:
            node = NextBatches(self, execute)
            execute.add_child(node)
            node.setup(context=ctx)

    def overdue(self) -> bool:
        started = self.ctx.cleanup.planning_since
        return started is not None and (
            now() - started > self.ctx.planner.settings.timeout_s + _ANSWER_GRACE_S)


LAST_RESORT = ("the cleanup's attempts ran out: the last resort puts down what is held, "
               "switches devices off and closes doors")


class Replan(UsesRunContext, py_trees.behaviour.Behaviour):
    """RUNNING while the planner works; SUCCESS once a cleanup subtree is in place.
    With `last_resort`, no planner: the safe stop from the state the failed
    attempts left (hands empty, devices off, doors closed), not counted as an
    attempt."""

    def __init__(self, execute: py_trees.composites.Sequence, last_resort: bool = False) -> None:
        super().__init__(name="last resort" if last_resort else "replan")
        self.execute = execute
        self.last_resort = last_resort
        self.stream: PlanStream | None = None
        self.world: WorldState | None = None
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.READ)

    def initialise(self) -> None:
        """Each attempt: look now, and hand the planner its job unless this is a drop
        or an escalation (those need no planner)."""
        ctx = self.ctx
        record = ctx.cleanup
        if not self.last_resort:
            record.attempts += 1
        if record.started_wall is None:
            record.started_wall = now()
        previous, self.stream = self.stream, None
        if previous is not None and previous.future is not None and not previous.future.done():
            previous.stop()
            ctx.say("the previous cleanup's batches not yet planned are cancelled")
        record.planning_since = None
        request = self.blackboard.get(keys.ABORT_REQUEST)
        if request is not None and request.kind is RequestKind.DROP:
            self.feedback_message = "drop: no cleanup"
            return
        ctx.enter(LifecycleState.PLANNING)
        t0 = now()
        self.world = ctx.look()
        ctx.timings_ms["snapshot"] = (now() - t0) * 1000
        if ctx.requests.escalated or self.last_resort:
            self.feedback_message = "last resort" if self.last_resort else "escalated: safe stop"
            return
        scope = ctx.scope_request()
        ctx.wake.clear()
        self.stream = PlanStream(ctx)
        self.stream.submit(self.world, scope)
        record.planning_since = now()
        self.feedback_message = "planning"
        ctx.background_busy = True
        ctx.awaiting_plan = True
        size = len(scope) if scope is not None else len(self.world.items)
        ctx.say(f"planning cleanup (attempt {record.attempts}) over {size} items")

    def update(self) -> Status:
        """Every tick: RUNNING until the plan (or the safe stop), or its first batch,
        is inserted; never blocks."""
        ctx = self.ctx
        stream = self.stream
        if stream is None and self.last_resort and self.world is not None:
            return self._safe_stop(LAST_RESORT)
        if stream is None and ctx.requests.escalated:
            return self._safe_stop("a second abort came within the escalation window")
        if stream is None or stream.future is None:  # drop
            ctx.cleanup.take(CleanupOutcome(PlanSource.NONE, [], 0, [], None))
            return self._install(ctx)
        future = stream.future
        ctx.background_busy = not future.done()
        if not future.done():
            arrived = stream.take()
            if arrived:  # a batched scope: the robot starts on the first batch now
                self._first_in_hand(ctx)
                self.execute.remove_all_children()
                stream.insert(self.execute, arrived, more=True)
                ctx.say(f"first batch of {sum(map(len, arrived))} actions inserted; "
                        "the next batches are being planned")
                ctx.note("cleanup inserted")
                ctx.enter(LifecycleState.CLEANING)
                self.feedback_message = "first batch inserted"
                return Status.SUCCESS
            elapsed = now() - (ctx.cleanup.planning_since or now())
            self.feedback_message = f"planning {elapsed:.2f} s"
            if not stream.overdue():
                return Status.RUNNING
            stream.stop()
            return self._safe_stop("planner did not answer within its bound")
        try:
            outcome = future.result()
        except Exception as err:
            return self._safe_stop(f"planning raised {type(err).__name__}: {err}")
        stream.take()  # (all in the outcome)
        record_outcome(ctx, outcome)
        self._taken(ctx, outcome)
        if not outcome.solved:
            ctx.say("no configuration of the planner found a checked plan: safe stop")
        return self._install(ctx)

    def terminate(self, new_status: Status) -> None:
        """On any end: the tick loop stops pacing for the planner unless a stream
        still plans; an interrupted attempt cancels its batches not yet planned
        (a running planner call ends on its own bound)."""
        streaming = self.stream is not None and self.stream.future is not None and (
            not self.stream.future.done())
        if self.context is not None:
            self.context.awaiting_plan = False
            self.context.background_busy = streaming and new_status != Status.INVALID
            if not streaming:
                self.context.cleanup.planning_since = None
        if new_status == Status.INVALID and self.stream is not None:
            self.stream.stop()

    def _taken(self, ctx: RunContext, outcome: CleanupOutcome) -> None:
        ctx.cleanup.take(outcome)
        ctx.covered(outcome.scope)
        self._first_in_hand(ctx)

    @staticmethod
    def _first_in_hand(ctx: RunContext) -> None:
        first = ctx.requests.landed
        if first is not None and ctx.cleanup.attempts == 1:
            ctx.timings_ms["abort_to_plan"] = (now() - first.requested_wall) * 1000

    def _safe_stop(self, reason: str) -> Status:
        ctx = self.ctx
        ctx.say(f"{reason}: safe stop")
        world = self.world if self.world is not None else ctx.look()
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


def record_outcome(ctx: RunContext, outcome: CleanupOutcome) -> None:
    """The planner call's timings and its one-line summary, for the report."""
    ctx.timings_ms["mapping"] = outcome.mapping_ms
    ctx.timings_ms["planning"] = outcome.planning_ms
    if outcome.first_plan_ms is not None:
        ctx.timings_ms["first_plan"] = outcome.first_plan_ms
    if outcome.solved:
        ctx.say(f"plan of {len(outcome.actions)} actions, cost {outcome.cost}, by "
                f"{outcome.config} in {outcome.planning_ms:.0f} ms")


class NextBatches(py_trees.behaviour.Behaviour):
    """The end of a streamed cleanup so far: RUNNING (the robot waits) until the
    next batch arrives, which it puts behind itself; when the planner is done,
    the joined plan goes into the report, and a plan that failed in the end
    fails the attempt (the retry looks again)."""

    def __init__(self, stream: PlanStream, execute: py_trees.composites.Sequence) -> None:
        super().__init__(name="next batches")
        self.stream = stream
        self.execute = execute

    def update(self) -> Status:
        """Every tick while reached: never blocks."""
        stream, ctx = self.stream, self.stream.ctx
        future = stream.future
        done = future is None or future.done()
        arrived = stream.take()
        if not done:
            ctx.background_busy = True
            if arrived:
                stream.insert(self.execute, arrived, more=True)
                self.feedback_message = f"batch {stream.inserted} inserted"
                return Status.SUCCESS
            if stream.overdue():
                stream.stop()
                ctx.say("planner did not answer within its bound: looking again")
                return Status.FAILURE
            self.feedback_message = "planning the next batch"
            return Status.RUNNING
        ctx.background_busy = False
        ctx.cleanup.planning_since = None
        try:
            outcome = future.result() if future is not None else None
        except Exception as err:
            ctx.say(f"planning raised {type(err).__name__}: {err}: looking again")
            return Status.FAILURE
        if outcome is None or not outcome.solved:
            ctx.say("the streamed cleanup found no checked plan for its later batches: "
                    "looking again")
            if outcome is not None:
                ctx.cleanup.notes.extend(outcome.notes)
            return Status.FAILURE
        stream.insert(self.execute, arrived, more=False)
        record_outcome(ctx, outcome)
        ctx.cleanup.take(outcome)
        ctx.covered(outcome.scope)
        self.feedback_message = f"all {stream.inserted} batches inserted"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        """Stopped from above (a nested abort): no more batches are planned."""
        if new_status == Status.INVALID:
            self.stream.stop()
