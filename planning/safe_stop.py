"""The last rung of the fallback ladder: a safe stop that needs no planner.

When Fast Downward crashes, times out or finds no plan, the robot must
still not freeze holding a knife: put down what is held on the nearest
open surface, close every door, switch every device off. The result is a
plan in the same action vocabulary, so the same executor carries it out.
"""

from __future__ import annotations

import math

from planning.fast_downward import PlanAction
from sim.world_state import WorldState

SURFACE_TYPES = ("notclopenablestorage",)
CLOSABLE_STORAGE_TYPES = ("clopenablestorage",)


def _distance(world: WorldState, fixture: str) -> float:
    x, y, _ = world.robot.position
    fx, fy, _ = world.fixtures[fixture].position
    return math.hypot(fx - x, fy - y)


def safe_stop_plan(world: WorldState, types: dict[str, str]) -> list[PlanAction]:
    actions: list[PlanAction] = []
    surfaces = sorted((f for f in world.fixtures if types.get(f) in SURFACE_TYPES),
                      key=lambda f: _distance(world, f))
    storages = sorted((f for f in world.fixtures if types.get(f) in CLOSABLE_STORAGE_TYPES),
                      key=lambda f: _distance(world, f))
    opened: list[str] = []
    for hand in ("left", "right"):
        item = getattr(world.robot, hand)
        if item is None:
            continue
        if surfaces:
            actions.append(PlanAction(f"put-{hand}", (item, surfaces[0])))
        elif storages:
            target = storages[0]
            if not world.fixtures[target].open and target not in opened:
                actions.append(PlanAction("open", (target,)))
                opened.append(target)
            actions.append(PlanAction(f"put-{hand}", (item, target)))
    for name, state in sorted(world.fixtures.items()):
        if state.on:
            actions.append(PlanAction("turn-off", (name,)))
    for name, state in sorted(world.fixtures.items()):
        if state.open or name in opened:
            actions.append(PlanAction("close", (name,)))
    return actions
