"""Verify: a fresh look at the world after the cleanup, judged by the domain's
own derived predicates (planning.safety), never by what the plan claimed."""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Access, Status

from behaviours import keys
from behaviours.context import RunContext, now
from planning import mapper, safety


def judge(ctx: RunContext) -> list[str]:
    """Violations of the safety rules on a fresh snapshot, over the run's scope."""
    return [v.message for v in judge_all(ctx)]


def judge_all(ctx: RunContext) -> list[safety.Violation]:
    """`judge`, with each violation's kind (a standing one no replan can mend)."""
    world = ctx.kitchen.snapshot()
    scope = ctx.scope_items(world)
    problem = mapper.map_world(world, ctx.types, scope, store_in=ctx.store_in)
    ctx.scope = list(problem.scope)
    return safety.violations(problem)


class Verify(py_trees.behaviour.Behaviour):
    """SUCCESS when the kitchen is safe. When it is not, FAILURE lets the retry
    above replan from this state, until the attempts run out. A drop, and
    the safe stop (the last rung of the fallback ladder), are judged but
    never retried."""

    def __init__(self) -> None:
        super().__init__(name="verify safe")
        self.context: RunContext | None = None
        self.blackboard = self.attach_blackboard_client(name=self.name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.ABORT_REQUEST, access=Access.READ)

    def setup(self, **kwargs: Any) -> None:
        self.context = kwargs.get("context")

    def update(self) -> Status:
        ctx = self.context
        assert ctx is not None
        found = judge_all(ctx)
        ctx.violations = [v.message for v in found]
        ctx.cleanup_ended_wall = now()
        request = self.blackboard.get(keys.ABORT_REQUEST)
        if not ctx.violations:
            self.feedback_message = "safe"
            ctx.say("verified safe")
            return Status.SUCCESS
        self.feedback_message = "; ".join(ctx.violations)
        ctx.say(f"not safe: {self.feedback_message}")
        if ctx.drop_requested or (request is not None and request.kind == "drop"):
            return Status.SUCCESS
        if ctx.plan_source == "safe-stop":
            return Status.SUCCESS  # the last rung of the ladder: report, don't loop
        if all(v.standing for v in found):
            return Status.SUCCESS  # only unclassified items: a replan cannot help
        return Status.FAILURE
