"""The look a skill's success will leave, said before it runs: what the planner
plans ahead for (planning/forecast.py) while the skill is still under way.

Only the facts a plan can see change (what is held and where, doors, knobs,
where the robot stands); positions, room and temperatures stay as they were
read. A forecast that is wrong costs nothing but its planning: an abort uses
a plan made ahead only when its own fresh look maps to that very problem.
"""

from __future__ import annotations

from dataclasses import replace

from world.state import WorldState

HANDS = ("right", "left")  # the order a skill takes a free hand in (sim/skills.py)


def free_hand(world: WorldState, wanted: str | None) -> str | None:
    """The hand a grasp will use: the one asked for if free, else the first free one."""
    holding = {"left": world.robot.left, "right": world.robot.right}
    if wanted is not None:
        return wanted if holding.get(wanted, "?") is None else None
    return next((h for h in HANDS if holding[h] is None), None)


def after_grasp(world: WorldState, item: str, hand: str | None) -> WorldState | None:
    hand = free_hand(world, hand)
    if hand is None or item not in world.items:
        return None
    items = {**world.items, item: replace(world.items[item], at=None, held_by=hand)}
    return replace(world, items=items, robot=replace(world.robot, **{hand: item}))


def after_place(world: WorldState, item: str, destination: str) -> WorldState | None:
    hand = world.holder_of(item)
    if hand is None or item not in world.items or (
            destination not in world.fixtures and destination not in world.items):
        return None
    items = {**world.items, item: replace(world.items[item], at=destination, held_by=None)}
    return replace(world, items=items, robot=replace(world.robot, **{hand: None}))


def after_door(world: WorldState, fixture: str, opening: bool) -> WorldState | None:
    state = world.fixtures.get(fixture)
    if state is None or state.open is None:
        return None
    moved = replace(state, open=opening, door_fraction=1.0 if opening else 0.0)
    return replace(world, fixtures={**world.fixtures, fixture: moved})


def after_knob(world: WorldState, device: str, on: bool) -> WorldState | None:
    state = world.fixtures.get(device)
    if state is None or state.on is None:
        return None
    return replace(world, fixtures={**world.fixtures, device: replace(state, on=on)})


def after_move(world: WorldState, fixture: str) -> WorldState | None:
    if fixture not in world.fixtures:
        return None
    return replace(world, robot=replace(world.robot, at=fixture))
