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
from behaviours.context import (
    AbortRecord,
    PauseRecord,
    RunContext,
    StepStatus,
    UsesRunContext,
    now,
)
from behaviours.interruptions import RequestKind, RequestSource, StopRequest
from behaviours.lifecycle import LifecycleState


class ScriptedAbort(UsesRunContext, py_trees.behaviour.Behaviour):
    """Fires a recipe's `abort:` (or `pause:`) trigger once, then stays quiet; a
    pause with `for_s` resumes that many simulated seconds later. Always SUCCESS."""

    def __init__(self, trigger: Any, queue: Any) -> None:
        super().__init__(name=f"script: {trigger.describe()}")
        self.trigger = trigger
        self.queue = queue
        self.fired = False
        self.resume_at: float | None = None


    def _due(self, ctx: RunContext) -> bool:
        t = self.trigger
        if t.at_tick is not None:
            return ctx.tick >= t.at_tick
        if t.at_seconds is not None:
            return ctx.kitchen.sim_time >= t.at_seconds
        if t.after_step is not None:
            record = ctx.steps.get(t.after_step)
            return record is not None and record.status is StepStatus.COMPLETED
        # Entered at any moment, even a phase that had nothing to do and ended
        # within the tick it began (the door was already open).
        return any(step == t.in_step and phase == t.phase for _, step, phase in ctx.phase_log)

    def update(self) -> Status:
        """Every tick: puts the request on the queue the tick the trigger is due."""
        ctx = self.ctx
        if not self.fired and self._due(ctx):
            self.fired = True
            kind = RequestKind(self.trigger.kind)
            self.queue.put(StopRequest(kind, RequestSource.SCRIPT))
            self.feedback_message = "fired"
            for_s = getattr(self.trigger, "for_s", None)
            if kind is RequestKind.PAUSE and for_s is not None:
                self.resume_at = ctx.kitchen.sim_time + for_s
        elif self.resume_at is not None and ctx.kitchen.sim_time >= self.resume_at:
            self.resume_at = None
            self.queue.put(StopRequest(RequestKind.RESUME, RequestSource.SCRIPT))
            self.feedback_message = "fired, resumed"
        return Status.SUCCESS


class DrainAbortRequests(UsesRunContext, py_trees.behaviour.Behaviour):
    """The one place abort requests reach the blackboard. Always SUCCESS.

    The first request preempts the task. Requests that arrive while the
    cleanup runs are nested (README, "Abort rules"): a drop stops the cleanup;
    an abort within the escalation window of the previous one escalates to
    the safe stop; a later abort replans from the current state, keeping the
    union of the scopes.
    """

    def __init__(self) -> None:
        super().__init__(name="abort requests")
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.WRITE)

    def setup(self, **kwargs: Any) -> None:
        """Once, before the first tick: takes the run context; no request has landed."""
        super().setup(**kwargs)
        self.blackboard.set(keys.ABORT_REQUEST, None)

    def update(self) -> Status:
        """Every tick: records each queued request; the first one goes on the blackboard."""
        ctx = self.ctx
        requests = ctx.requests
        self._pause_timeout(ctx)
        for request in ctx.inbox.drain():
            if request.kind in (RequestKind.PAUSE, RequestKind.RESUME):
                self._pause(ctx, RequestKind(request.kind), RequestSource(request.source))
                continue
            if requests.paused:  # an abort or drop ends the pause: it acts from here
                requests.pauses[-1].resumed_tick = ctx.tick
                requests.pauses[-1].resumed_by = RequestSource(request.source)
            ctx.enter(LifecycleState.REQUESTED, RequestKind(request.kind))
            ctx.enter(LifecycleState.STOPPING)  # commanded this tick, by the decorators below
            record = AbortRecord(kind=RequestKind(request.kind),
                                 source=RequestSource(request.source),
                                 requested_tick=ctx.tick, requested_wall=request.wall_time,
                                 during_step=ctx.current_step(),
                                 requested_sim=ctx.kitchen.sim_time)
            if requests.landed is None:
                requests.landed = record
                self.blackboard.set(keys.ABORT_REQUEST, record)
                ctx.say(f"{request.kind} requested by {request.source}")
                ctx.note("abort landed")
                if ctx.cleanup.attempts > 0:  # the task had failed: its cleanup is running
                    self._nested(ctx, record, None)
            else:
                self._nested(ctx, record, requests.latest)
        if requests.landed is not None:
            self.feedback_message = f"{requests.landed.kind} from {requests.landed.source}"
            if requests.nested:
                self.feedback_message += f", then {len(requests.nested)} more"
        return Status.SUCCESS

    @staticmethod
    def _pause(ctx: RunContext, kind: RequestKind, source: RequestSource) -> None:
        """A pause stops the robot where it is (the skills hold still while paused); a
        resume lets them go on. Neither means anything once the run is stopping for good."""
        requests = ctx.requests
        finishing = requests.landed is not None and not requests.paused
        if kind is RequestKind.PAUSE:
            if requests.paused or finishing or requests.dropped:
                ctx.say(f"pause from {source} ignored: "
                        + ("already paused" if requests.paused else "the run is ending"))
                return
            requests.pauses.append(PauseRecord(source, ctx.tick, ctx.kitchen.sim_time))
            ctx.lifecycle.resume_to = (ctx.lifecycle.state if not ctx.lifecycle.stopping
                                       else LifecycleState.RUNNING)
            ctx.enter(LifecycleState.REQUESTED, kind)
            ctx.enter(LifecycleState.STOPPING, kind)
            ctx.say(f"pause requested by {source}: holding still")
            ctx.note("paused")
            return
        if not requests.paused:
            ctx.say(f"resume from {source} ignored: not paused")
            return
        requests.pauses[-1].resumed_tick = ctx.tick
        requests.pauses[-1].resumed_by = source
        ctx.enter(LifecycleState.RESUMING, RequestKind.PAUSE)
        ctx.say(f"resume requested by {source}: going on from where it stopped")

    @staticmethod
    def _pause_timeout(ctx: RunContext) -> None:
        requests = ctx.requests
        limit = requests.pause_timeout_s
        if limit is None or not requests.paused or requests.pause_timed_out:
            return
        if ctx.kitchen.sim_time - requests.pauses[-1].requested_sim > limit:
            ctx.say(f"paused for longer than {limit:g} s: aborting")
            ctx.inbox.put(StopRequest(RequestKind.ABORT, RequestSource.PAUSE_TIMEOUT))
            requests.pause_timed_out = True  # once

    @staticmethod
    def _nested(ctx: RunContext, record: AbortRecord, previous: AbortRecord | None) -> None:
        requests = ctx.requests
        if previous is not None:
            requests.nested.append(record)
        window = requests.escalation_window_s
        if record.kind is RequestKind.DROP:
            requests.dropped = True
            ctx.say(f"drop from {record.source} during the cleanup: stopping where it is")
        elif requests.dropped:
            ctx.say(f"abort from {record.source} ignored: the run was dropped")
            return
        elif previous is not None and (
                record.requested_wall - previous.requested_wall <= window
                and record.requested_sim - previous.requested_sim <= window):
            requests.escalated = True
            ctx.say(f"second abort from {record.source} within {window:g} s: "
                    "escalating to the safe stop")
        else:
            ctx.say(f"abort from {record.source} during the cleanup: replanning from the "
                    "current state, keeping the scope so far")
        requests.generation += 1
        ctx.note("nested abort")


class WatchStops(UsesRunContext, py_trees.behaviour.Behaviour):
    """Confirms a commanded stop from the world: `stopped` once the simulation shows
    the robot at rest for a few ticks, then `paused` for a pause; and a resume goes
    back to where the pause came from. Always SUCCESS."""

    def __init__(self) -> None:
        super().__init__(name="stop watch")


    def update(self) -> Status:
        """Every tick: reads the robot's speed over the last tick while a stop is due."""
        ctx = self.ctx
        life = ctx.lifecycle
        if life.stopping and life.at_rest(ctx.kitchen.robot_speed):
            if "request_to_stopped" not in ctx.timings_ms and life.stopping_since is not None:
                ctx.timings_ms["request_to_stopped"] = (now() - life.stopping_since) * 1000
            ctx.enter(LifecycleState.STOPPED)
            if life.request is RequestKind.PAUSE and ctx.requests.paused:
                ctx.enter(LifecycleState.PAUSED)
        elif life.state is LifecycleState.RESUMING:
            ctx.enter(life.resume_to)
        self.feedback_message = str(life.state)
        return Status.SUCCESS


class WaitUntilStopped(UsesRunContext, py_trees.behaviour.Behaviour):
    """The cleanup's first step: RUNNING until the robot is confirmed at rest, so the
    look that plans the cleanup sees the world as it will stay."""

    def __init__(self) -> None:
        super().__init__(name="wait until stopped")


    def update(self) -> Status:
        """Every tick of a cleanup attempt's start: SUCCESS once stopped."""
        ctx = self.ctx
        if ctx.lifecycle.state is LifecycleState.RUNNING:  # the task failed: stop first
            ctx.enter(LifecycleState.STOPPING)
        if ctx.lifecycle.stopping:
            self.feedback_message = f"stopping ({ctx.lifecycle.rest_ticks} ticks at rest)"
            return Status.RUNNING
        self.feedback_message = "stopped"
        return Status.SUCCESS


class AbortHandler(UsesRunContext, py_trees.decorators.Decorator):
    """Runs the task until an abort request lands, then preempts it.

    Preemption stops the task subtree (every running behaviour's terminate()
    cancels its skill where it stands) and from then on the decorator reports
    FAILURE, so the selector above falls through to the cleanup branch. The
    task's own failure falls through the same way: a failed recipe is also
    cleaned up.
    """

    def __init__(self, child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name="abort handler", child=child)
        self.preempted = False
        self.task_failed = False
        self.task_done = False
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.READ)


    def tick(self):
        """Every tick: runs the task until a request lands, then preempts it for good."""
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
        """After the task's tick: latches its end (a selector above stops iterating this
        generator as soon as it sees SUCCESS, so code after `yield from` never runs)."""
        status = self.decorated.status
        self.task_done = status == Status.SUCCESS
        self.task_failed = status == Status.FAILURE
        return status


class RestartOnNestedAbort(UsesRunContext, py_trees.decorators.Decorator):
    """Restarts the cleanup when a nested request lands, and ends it on a drop.

    The running cleanup skill is cancelled (a held item stays held), then the
    cleanup starts again from a fresh look: Replan sees whether the request
    escalated to the safe stop.
    """

    def __init__(self, child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name="cleanup (restarts on a nested abort)", child=child)
        self.generation = 0


    def tick(self):
        """Every tick of the cleanup: restarts it on a nested request, ends it on a drop."""
        ctx = self.ctx
        requests = ctx.requests
        if requests.generation != self.generation:
            self.generation = requests.generation
            if self.decorated.status == Status.RUNNING:
                self.decorated.stop(Status.INVALID)
            if requests.dropped:
                ctx.say("cleanup stopped by the drop")
        if requests.dropped:
            self.feedback_message = "dropped: no more cleanup"
            self.status = Status.SUCCESS
            yield self
            return
        yield from super().tick()

    def update(self) -> Status:
        """After the cleanup's tick: its status is ours."""
        return self.decorated.status
