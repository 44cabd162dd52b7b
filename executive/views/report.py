"""The run report (CONTRACT.md, schema/run-report.schema.json).

`final_state` comes from a snapshot taken after the run, read from the
simulation's geometry, joints and grasps, never from the plan.
"""

from __future__ import annotations

from typing import Any

from behaviours.context import RunContext
from executive.inputs.recipe import Recipe
from world.state import WorldState


def final_state(world: WorldState, types: dict[str, str]) -> dict[str, Any]:
    return {
        "robot": {"at": world.robot.at, "left": world.robot.left, "right": world.robot.right},
        "items": {
            name: {"at": state.at, "held_by": state.held_by, "type": types.get(name, "unknown"),
                   "position": [round(v, 3) for v in state.position]}
            for name, state in sorted(world.items.items())
        },
        "fixtures": {
            name: {"open": state.open, "on": state.on}
            for name, state in sorted(world.fixtures.items())
        },
    }


def build_report(recipe: Recipe, ctx: RunContext, classification: dict[str, dict[str, str]],
                 world: WorldState, violations: list[str], outcome: str, domain: str
                 ) -> dict[str, Any]:
    abort = None
    if ctx.abort is not None:
        a = ctx.abort
        abort = {"source": a.source, "requested_tick": a.requested_tick,
                 "preempted_tick": a.preempted_tick if a.preempted_tick is not None
                 else a.requested_tick,
                 "during_step": a.during_step, "kind": a.kind,
                 "reaction_ticks": (a.preempted_tick - a.requested_tick)
                 if a.preempted_tick is not None else None}
    nested = [{"source": r.source, "kind": r.kind, "requested_tick": r.requested_tick}
              for r in ctx.nested]
    timings = {k: round(v, 2) for k, v in ctx.timings_ms.items()}
    if ctx.abort is not None and ctx.abort.preempted_wall is not None:
        timings["reaction"] = round((ctx.abort.preempted_wall - ctx.abort.requested_wall) * 1000,
                                    3)
    if ctx.cleanup_started_wall is not None and ctx.cleanup_ended_wall is not None:
        timings["cleanup"] = round((ctx.cleanup_ended_wall - ctx.cleanup_started_wall) * 1000, 2)
    return {
        "recipe": recipe.name,
        "outcome": outcome,
        "safe": not violations,
        "violations": violations,
        "abort": abort,
        "nested_requests": nested,
        "escalated_to_safe_stop": ctx.escalated,
        "classification": classification,
        "scope": sorted(ctx.scope) if ctx.scope else sorted(
            ctx.scope_items(world) or world.items),
        "domain": domain,
        "problem_pddl": ctx.problem_pddl,
        "plan": [[a.name, list(a.args)] for a in ctx.plan] if ctx.plan is not None else None,
        "plan_cost": ctx.plan_cost,
        "plan_explanations": ctx.plan_explanations,
        "plan_source": ctx.plan_source,
        "planner_config": ctx.planner_config,
        "planner_status": ctx.planner_status,
        "planner_attempts": ctx.planner_attempts,
        "planning_notes": ctx.planning_notes,
        "cleanup_attempts": ctx.cleanup_attempts,
        "timings_ms": timings,
        "final_state": final_state(world, ctx.types),
        "steps": [{"index": s.index, "step": s.describe, "status": s.status,
                   "started_tick": s.started_tick, "ended_tick": s.ended_tick}
                  for s in sorted(ctx.steps.values(), key=lambda s: s.index)],
        "events": [[tick, event] for tick, event in ctx.events],
        "phases": [[tick, step, phase] for tick, step, phase in ctx.phase_log],
        "ticks": ctx.tick,
        "sim_time": round(world.sim_time, 3),
        "scene": recipe.scene.name,
        "log": ctx.log,
    }
