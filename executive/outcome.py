"""How a run ended, and why: the report's `outcome`, its `reason` (a stable code
and a sentence) and the exit code. The codes are listed in docs/CONTRACT.md;
they never change meaning once shipped."""

from __future__ import annotations

import enum
from dataclasses import dataclass

from behaviours.context import RunContext, StepStatus
from behaviours.interruptions import RequestKind, RequestSource
from planning.planner import PlanSource


class Outcome(enum.StrEnum):
    COMPLETED = "completed"  # the recipe ran to its end
    ABORTED = "aborted"  # an abort stopped it; the cleanup ran
    DROPPED = "dropped"  # a drop (or a stop at once) left the kitchen as it was
    FAILED = "failed"  # a step failed, or the run hit its tick limit


class ReasonCode(enum.StrEnum):
    COMPLETED = "completed"  # nothing went wrong
    ABORT_REQUESTED = "abort_requested"  # someone asked for an abort (who: the sentence)
    PAUSE_TIMEOUT = "pause_timeout"  # a pause lasted longer than --pause-timeout
    DROP_REQUESTED = "drop_requested"
    STOPPED_AT_ONCE = "stopped_at_once"  # q, a second Ctrl-C, SIGTERM: no cleanup
    ESCALATED = "escalated"  # a second abort soon after the first: the safe stop
    GRASP_FAILED = "grasp_failed"  # a step could not take hold of an item
    PATH_BLOCKED = "path_blocked"  # a step could not get where it had to go
    DOOR_JAMMED = "door_jammed"  # a door or knob would not move as asked
    STEP_FAILED = "step_failed"  # any other step failure
    TICK_LIMIT = "tick_limit"  # the run was stopped after --max-ticks
    PLANNER_TIMEOUT = "planner_timeout"  # no plan within the bound: the safe stop ran
    PLANNER_CRASHED = "planner_crashed"  # the planner failed: the safe stop ran
    NO_PLAN = "no_plan"  # the planner found no plan: the safe stop ran
    UNSAFE = "unsafe"  # the kitchen is not safe at the end (the violations say how)


@dataclass(frozen=True)
class Reason:
    code: ReasonCode
    message: str

    def as_dict(self) -> dict[str, str]:
        return {"code": self.code.value, "message": self.message}


_PHASE_CODES = {
    "grasp": ReasonCode.GRASP_FAILED,
    "approach": ReasonCode.PATH_BLOCKED, "carry": ReasonCode.PATH_BLOCKED,
    "navigate": ReasonCode.PATH_BLOCKED,
    "open": ReasonCode.DOOR_JAMMED, "close": ReasonCode.DOOR_JAMMED,
    "turn_on": ReasonCode.DOOR_JAMMED, "turn_off": ReasonCode.DOOR_JAMMED,
}  # fmt: skip


def reasons(ctx: RunContext, outcome: Outcome | None, stopped: str | None,
            violations: list[str]) -> list[Reason]:
    """Why the run ended as it did, the deciding reason first. `outcome` None: the run
    is still going (the status reply's "last reason")."""
    found: list[Reason] = []
    if outcome is Outcome.COMPLETED:
        found.append(Reason(ReasonCode.COMPLETED, "the recipe ran to its end"))
    landed = ctx.requests.landed
    if stopped == "tick limit":
        found.append(Reason(ReasonCode.TICK_LIMIT, "the run reached its tick limit"))
    elif landed is not None:
        by = f"by {landed.source} at tick {landed.requested_tick}" + (
            f", during step {landed.during_step}" if landed.during_step is not None else "")
        if landed.source is RequestSource.PAUSE_TIMEOUT:
            found.append(Reason(ReasonCode.PAUSE_TIMEOUT, "paused for longer than "
                                f"{ctx.requests.pause_timeout_s:g} s: aborted {by}"))
        elif landed.kind is RequestKind.DROP:
            found.append(Reason(ReasonCode.DROP_REQUESTED, f"dropped {by}"))
        else:
            found.append(Reason(ReasonCode.ABORT_REQUESTED, f"aborted {by}"))
    elif stopped == "stopped":
        found.append(Reason(ReasonCode.STOPPED_AT_ONCE, "stopped at once, without cleanup"))
    for record in sorted(ctx.steps.values(), key=lambda r: r.index):
        if record.status is StepStatus.FAILED:
            code = _PHASE_CODES.get(record.failed_phase or "", ReasonCode.STEP_FAILED)
            found.append(Reason(code, f"step {record.index} ({record.describe}) failed"
                                + (f": {record.failure}" if record.failure else "")))
    if ctx.requests.dropped and not (landed is not None and landed.kind is RequestKind.DROP):
        found.append(Reason(ReasonCode.DROP_REQUESTED, "dropped during the cleanup"))
    if ctx.requests.escalated:
        found.append(Reason(ReasonCode.ESCALATED,
                            "a second abort came within the escalation window: safe stop"))
    elif ctx.cleanup.plan_source is PlanSource.SAFE_STOP:
        found.append(_planner_reason(ctx))
    if violations:
        found.append(Reason(ReasonCode.UNSAFE, "not safe: " + "; ".join(violations)))
    return found


def _planner_reason(ctx: RunContext) -> Reason:
    attempts = " ".join(ctx.cleanup.planner_attempts)
    crashed = any("planning raised" in note for note in ctx.cleanup.notes)
    if not crashed and ("TIMEOUT" in attempts or "SKIPPED" in attempts or not attempts):
        code, what = ReasonCode.PLANNER_TIMEOUT, "the planner did not answer in time"
    elif crashed or "CRASHED" in attempts or "INPUT_ERROR" in attempts:
        code, what = ReasonCode.PLANNER_CRASHED, "the planner failed"
    else:
        code, what = ReasonCode.NO_PLAN, "the planner found no plan"
    return Reason(code, f"{what}: the safe stop ran instead")
