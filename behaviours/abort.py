"""Abort as a tree concept: requests are drained onto the blackboard once per
tick, and a decorator preempts the task subtree when one has landed.

Sources (keyboard, socket, Ctrl-C) only fill a queue; a scripted trigger is
itself a behaviour so that it sees the step and phase the tree is in.
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Access, Status

from behaviours import keys
from behaviours.context import AbortRecord, RunContext, now


class _Request:
    """What the scripted trigger puts on the queue (same shape as AbortRequest)."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.source = "script"
        self.wall_time = now()


class ScriptedAbort(py_trees.behaviour.Behaviour):
    """Fires a recipe's `abort:` trigger once, then stays quiet. Always SUCCESS."""

    def __init__(self, trigger: Any, queue: Any) -> None:
        super().__init__(name=f"script: {trigger.describe()}")
        self.trigger = trigger
        self.queue = queue
        self.fired = False
        self.context: RunContext | None = None

    def setup(self, **kwargs: Any) -> None:
        self.context = kwargs.get("context")

    def _due(self) -> bool:
        t, ctx = self.trigger, self.context
        assert ctx is not None
        if t.at_tick is not None:
            return ctx.tick >= t.at_tick
        if t.at_seconds is not None:
            return ctx.kitchen.sim_time >= t.at_seconds
        if t.after_step is not None:
            record = ctx.steps.get(t.after_step)
            return record is not None and record.status == "completed"
        # Entered at any moment, even a phase that had nothing to do and ended
        # within the tick it began (the door was already open).
        return any(step == t.in_step and phase == t.phase for _, step, phase in ctx.phase_log)

    def update(self) -> Status:
        if not self.fired and self._due():
            self.fired = True
            self.queue.put(_Request(self.trigger.kind))
            self.feedback_message = "fired"
        return Status.SUCCESS


class DrainAbortRequests(py_trees.behaviour.Behaviour):
    """The one place abort requests reach the blackboard. Always SUCCESS.

    The first request preempts the task. Requests that arrive while the
    cleanup runs are nested (README, "Abort rules"): a drop stops the cleanup;
    an abort within the escalation window of the previous one escalates to
    the safe stop; a later abort replans from the current state, keeping the
    union of the scopes.
    """

    def __init__(self) -> None:
        super().__init__(name="abort requests")
        self.context: RunContext | None = None
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.WRITE)

    def setup(self, **kwargs: Any) -> None:
        self.context = kwargs.get("context")
        self.blackboard.set(keys.ABORT_REQUEST, None)

    def update(self) -> Status:
        ctx = self.context
        assert ctx is not None
        for request in ctx.inbox.drain():
            record = AbortRecord(kind=request.kind, source=request.source,
                                 requested_tick=ctx.tick, requested_wall=request.wall_time,
                                 during_step=ctx.current_step(),
                                 requested_sim=ctx.kitchen.sim_time)
            if ctx.abort is None:
                ctx.abort = record
                self.blackboard.set(keys.ABORT_REQUEST, ctx.abort)
                ctx.say(f"{request.kind} requested by {request.source}")
                ctx.note("abort landed")
                if ctx.cleanup_attempts > 0:  # the task had failed: its cleanup is running
                    self._nested(ctx, record, None)
            else:
                self._nested(ctx, record, ctx.nested[-1] if ctx.nested else ctx.abort)
        if ctx.abort is not None:
            self.feedback_message = f"{ctx.abort.kind} from {ctx.abort.source}"
            if ctx.nested:
                self.feedback_message += f", then {len(ctx.nested)} more"
        return Status.SUCCESS

    @staticmethod
    def _nested(ctx: RunContext, record: AbortRecord, previous: AbortRecord | None) -> None:
        if previous is not None:
            ctx.nested.append(record)
        if record.kind == "drop":
            ctx.drop_requested = True
            ctx.say(f"drop from {record.source} during the cleanup: stopping where it is")
        elif ctx.drop_requested:
            ctx.say(f"abort from {record.source} ignored: the run was dropped")
            return
        elif previous is not None and (
                record.requested_wall - previous.requested_wall <= ctx.escalation_window_s
                and record.requested_sim - previous.requested_sim <= ctx.escalation_window_s):
            ctx.escalated = True
            ctx.say(f"second abort from {record.source} within {ctx.escalation_window_s:g} s: "
                    "escalating to the safe stop")
        else:
            ctx.say(f"abort from {record.source} during the cleanup: replanning from the "
                    "current state, keeping the scope so far")
        ctx.cleanup_generation += 1
        ctx.note("nested abort")


class AbortHandler(py_trees.decorators.Decorator):
    """Runs the task until an abort request lands, then preempts it.

    Preemption stops the task subtree (every running behaviour's terminate()
    cancels its skill where it stands) and from then on the decorator reports
    FAILURE, so the selector above falls through to the cleanup branch. The
    task's own failure falls through the same way: a failed recipe is also
    cleaned up.
    """

    def __init__(self, child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name="abort handler", child=child)
        self.context: RunContext | None = None
        self.preempted = False
        self.task_failed = False
        self.task_done = False
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.READ)

    def setup(self, **kwargs: Any) -> None:
        self.context = kwargs.get("context")

    def tick(self):
        request = self.blackboard.get(keys.ABORT_REQUEST)
        if self.task_failed:
            # A failed task is never restarted: the cleanup below owns the robot now.
            self.feedback_message = "task failed"
            self.status = Status.FAILURE
            yield self
            return
        if self.task_done and request is None:
            self.status = Status.SUCCESS  # never restart a finished recipe
            yield self
            return
        if self.task_done and not self.preempted:
            # An abort after the recipe completed: clean up what it left.
            self.preempted = True
            if self.context is not None:
                request.preempted_tick = self.context.tick
                request.preempted_wall = now()
                self.context.say(f"{request.kind} after the recipe completed: cleaning up "
                                 "what it left")
                self.context.note("preempted")
        if request is None and not self.preempted:
            yield from super().tick()  # update() latches the task's end
            return
        if not self.preempted:
            self.preempted = True
            if self.decorated.status == Status.RUNNING:
                self.decorated.stop(Status.INVALID)
            if self.context is not None and request is not None:
                request.preempted_tick = self.context.tick
                request.preempted_wall = now()
                self.context.say(f"task preempted by {request.kind} ({request.source})")
                self.context.note("preempted")
        self.feedback_message = "preempted: " + (
            f"{request.kind} from {request.source}" if request is not None else "")
        self.status = Status.FAILURE
        yield self

    def update(self) -> Status:
        # Latched here, inside Decorator.tick: a parent selector stops iterating this
        # generator as soon as it sees SUCCESS, so code after `yield from` never runs.
        status = self.decorated.status
        self.task_done = status == Status.SUCCESS
        self.task_failed = status == Status.FAILURE
        return status


class RestartOnNestedAbort(py_trees.decorators.Decorator):
    """Restarts the cleanup when a nested request lands, and ends it on a drop.

    The running cleanup skill is cancelled (a held item stays held), then the
    cleanup starts again from a fresh look: Replan sees whether the request
    escalated to the safe stop.
    """

    def __init__(self, child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name="cleanup (restarts on a nested abort)", child=child)
        self.context: RunContext | None = None
        self.generation = 0

    def setup(self, **kwargs: Any) -> None:
        self.context = kwargs.get("context")

    def tick(self):
        ctx = self.context
        assert ctx is not None
        if ctx.cleanup_generation != self.generation:
            self.generation = ctx.cleanup_generation
            if self.decorated.status == Status.RUNNING:
                self.decorated.stop(Status.INVALID)
            if ctx.drop_requested:
                ctx.say("cleanup stopped by the drop")
        if ctx.drop_requested:
            self.feedback_message = "dropped: no more cleanup"
            self.status = Status.SUCCESS
            yield self
            return
        yield from super().tick()

    def update(self) -> Status:
        return self.decorated.status
