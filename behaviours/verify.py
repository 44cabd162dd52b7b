"""Verify: a fresh look at the world after the cleanup, judged by the domain's
own derived predicates (through the run's planner), never by what the plan claimed."""

from __future__ import annotations

import py_trees
from py_trees.common import Access, Status

from behaviours import keys
from behaviours.context import UsesRunContext, now
from behaviours.interruptions import RequestKind
from behaviours.lifecycle import LifecycleState
from planning.planner import PlanSource


class Verify(UsesRunContext, py_trees.behaviour.Behaviour):
    """SUCCESS when the kitchen is safe. When it is not, FAILURE lets the retry
    above replan from this state, until the attempts run out. A drop, and
    the safe stop (the last rung of the fallback ladder), are judged but
    never retried."""

    def __init__(self) -> None:
        super().__init__(name="verify safe")
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.READ)


    def update(self) -> Status:
        """Once per attempt, after the cleanup ran: judge a fresh look (room measured)."""
        ctx = self.ctx
        verdict = ctx.judge(ctx.look())
        violations = ctx.cleanup.violations = verdict.violations
        ctx.cleanup.ended_wall = now()
        request = self.blackboard.get(keys.ABORT_REQUEST)
        dropped = ctx.requests.dropped or (request is not None
                                           and request.kind is RequestKind.DROP)
        ctx.enter(LifecycleState.DROPPED if dropped else LifecycleState.VERIFIED
                  if not violations else LifecycleState.UNSAFE)
        if not violations:
            self.feedback_message = "safe"
            ctx.say("verified safe")
            return Status.SUCCESS
        self.feedback_message = "; ".join(violations)
        ctx.say(f"not safe: {self.feedback_message}")
        if dropped:
            return Status.SUCCESS
        if ctx.cleanup.plan_source is PlanSource.SAFE_STOP:
            return Status.SUCCESS  # the last rung of the ladder: report, don't loop
        if not verdict.mendable:
            return Status.SUCCESS  # only unclassified items: a replan cannot help
        return Status.FAILURE
