"""The run report (docs/CONTRACT.md, docs/schema/run-report.schema.json).

`final_state` comes from a snapshot taken after the run, read from the
simulation's geometry, joints and grasps, never from the plan.
"""

from __future__ import annotations

from typing import Any

from behaviours.context import RunContext
from executive.inputs.recipe import Recipe
from executive.outcome import Outcome, Reason
from world.state import ROOM_C, ItemState, WorldState

# An item at least this much above room temperature has its temperature reported.
WARM_MARGIN_C = 1.0


def _item(state: ItemState, typ: str) -> dict[str, Any]:
    out: dict[str, Any] = {"at": state.at, "held_by": state.held_by, "type": typ,
                           "position": [round(v, 3) for v in state.position]}
    if state.temperature >= ROOM_C + WARM_MARGIN_C:  # where it matters: warmed up
        out["temperature"] = round(state.temperature, 1)
    return out


def final_state(world: WorldState, types: dict[str, str],
                penetrations: list[str] | None = None) -> dict[str, Any]:
    return {
        "robot": {"at": world.robot.at, "left": world.robot.left, "right": world.robot.right},
        "items": {name: _item(state, types.get(name, "unknown"))
                  for name, state in sorted(world.items.items())},
        "fixtures": {
            name: {"open": state.open, "on": state.on}
            for name, state in sorted(world.fixtures.items())
        },
        "penetrations": list(penetrations or []),
    }


def build_report(recipe: Recipe, ctx: RunContext, classification: dict[str, dict[str, str]],
                 world: WorldState, violations: list[str], outcome: Outcome, domain: str,
                 reasons: list[Reason]) -> dict[str, Any]:
    abort = None
    a = ctx.requests.landed
    record = ctx.cleanup
    if a is not None:
        abort = {"source": a.source.value, "requested_tick": a.requested_tick,
                 "preempted_tick": a.preempted_tick if a.preempted_tick is not None
                 else a.requested_tick,
                 "during_step": a.during_step, "kind": a.kind.value,
                 "reaction_ticks": (a.preempted_tick - a.requested_tick)
                 if a.preempted_tick is not None else None}
    nested = [{"source": r.source.value, "kind": r.kind.value, "requested_tick": r.requested_tick}
              for r in ctx.requests.nested]
    timings = {k: round(v, 2) for k, v in ctx.timings_ms.items()}
    if a is not None and a.preempted_wall is not None:
        timings["reaction"] = round((a.preempted_wall - a.requested_wall) * 1000, 3)
    if record.started_wall is not None and record.ended_wall is not None:
        timings["cleanup"] = round((record.ended_wall - record.started_wall) * 1000, 2)
    return {
        "recipe": recipe.name,
        "outcome": outcome.value,
        "reason": reasons[0].as_dict(),
        "reasons": [r.as_dict() for r in reasons],
        "safe": not violations,
        "violations": violations,
        "abort": abort,
        "nested_requests": nested,
        "escalated_to_safe_stop": ctx.requests.escalated,
        "classification": classification,
        "scope": sorted(record.scope),
        "domain": domain,
        "problem_pddl": record.problem_pddl,
        "plan": [[x.name, list(x.args)] for x in record.plan] if record.plan is not None
        else None,
        "plan_cost": record.plan_cost,
        "plan_explanations": record.plan_explanations,
        "plan_source": None if record.plan_source is None else record.plan_source.value,
        "planner_config": record.planner_config,
        "planner_status": record.planner_status,
        "planner_attempts": record.planner_attempts,
        "planning_notes": record.notes,
        "cleanup_attempts": record.attempts,
        "timings_ms": timings,
        "final_state": final_state(world, ctx.planner.types),
        "steps": [{"index": s.index, "step": s.describe, "status": s.status.value,
                   "started_tick": s.started_tick, "ended_tick": s.ended_tick}
                  for s in sorted(ctx.steps.values(), key=lambda s: s.index)],
        "events": [[tick, event] for tick, event in ctx.events],
        "lifecycle": [{"tick": t.tick, "state": t.state.value,
                       "request": None if t.request is None else t.request.value,
                       "ms": round((t.wall - ctx.lifecycle.history[0].wall) * 1000, 2)}
                      for t in ctx.lifecycle.history],
        "pauses": [{"source": p.source.value, "requested_tick": p.requested_tick,
                    "resumed_tick": p.resumed_tick,
                    "resumed_by": None if p.resumed_by is None else p.resumed_by.value}
                   for p in ctx.requests.pauses],
        "phases": [[tick, step, phase] for tick, step, phase in ctx.phase_log],
        "ticks": ctx.tick,
        "sim_time": round(world.sim_time, 3),
        "scene": recipe.scene.name,
        "log": ctx.log,
    }
