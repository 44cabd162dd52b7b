"""The cleanup subtree built from a plan: one Sequence per plan action, its
children the same multi-tick skills the recipe steps use.

Each action starts by walking to the place it needs (a no-op when the plan's
own `navigate` already brought the robot there), so a plan that skips a
walk (the safe stop, the paper's domain) is still carried out correctly.
"""

from __future__ import annotations

from collections.abc import Sequence

import py_trees

from behaviours.context import RunContext
from behaviours.interruptions import RequestKind
from behaviours.skill import SkillBehaviour
from behaviours.steps import fetch_phases, place_phase, touch
from sim.skill import Skill
from sim.skills import Retract, hand_inside


def _navigate(target: str, phase: str = "navigate") -> SkillBehaviour:
    return SkillBehaviour(f"go to {target}", phase, lambda ctx, t=target: ctx.kitchen.navigate(t))


def retract_from_storage() -> SkillBehaviour:
    """The cleanup's move before its look: a hand the abort caught inside a storage
    (reaching into the fridge, placing on a cabinet's shelf) backs out the way it
    came, so the plan starts from hands in the open. A drop leaves the hand where
    it is and says so."""

    started: list[Retract] = []  # the skill of the current attempt, for its events

    def start(ctx: RunContext) -> Skill | None:
        started.clear()
        landed = ctx.requests.landed
        if landed is not None and landed.kind is RequestKind.DROP:
            for hand in ctx.kitchen.hands:
                inside = hand_inside(ctx.kitchen, hand)
                if inside is not None:
                    ctx.note(f"drop: the {hand} hand is left inside {inside}")
            return None
        started.append(ctx.kitchen.retract())
        return started[0]

    def said(ctx: RunContext) -> None:
        for skill in started:
            for moved in skill.moved:
                ctx.note(f"retract: {moved}")

    return SkillBehaviour("back out of storage", "retract", start, on_success=said)


def action_subtree(name: str, args: Sequence[str]) -> py_trees.behaviour.Behaviour:
    """Skills for one ground plan action of the kitchen domain."""
    label = f"({name} {' '.join(args)})"
    children: list[py_trees.behaviour.Behaviour]
    if name == "navigate" and len(args) == 2:
        children = [_navigate(args[1])]
    elif name in ("pick-left", "pick-right") and len(args) == 2:
        item, hand = args[0], name.removeprefix("pick-")
        children = [
            # to the item itself: from a fixture this is where the plan stands; from
            # the floor it is next to the item
            SkillBehaviour(f"approach {item}", "approach",
                           lambda ctx, i=item: ctx.kitchen.navigate(i)),
            SkillBehaviour(f"grasp {item} ({hand})", "grasp",
                           lambda ctx, i=item, h=hand: ctx.kitchen.grasp(i, h),
                           on_success=touch(item)),
        ]
    elif name == "move" and len(args) == 3:  # the paper's domain, and older plans
        item, source, to = args
        approach = None if source == "floor" else source
        children = [c for c in fetch_phases(None, item, to, source=approach)
                    if c.phase not in ("open", "close")]
    elif name in ("put-left", "put-right", "put") and len(args) >= 2:
        item, to = args[0], args[-1]
        children = [
            _navigate(to),
            place_phase(f"place {item} at {to}", item, to, None),
        ]
    elif name in ("open", "close") and len(args) == 1:
        fixture = args[0]
        skill = (lambda ctx, f=fixture: ctx.kitchen.open(f)) if name == "open" else (
            lambda ctx, f=fixture: ctx.kitchen.close(f))
        children = [_navigate(fixture), SkillBehaviour(f"{name} {fixture}", name, skill)]
    elif name == "turn-off" and len(args) == 1:
        device = args[0]
        children = [_navigate(device), SkillBehaviour(
            f"turn off {device}", "turn_off", lambda ctx, d=device: ctx.kitchen.turn_off(d))]
    else:
        raise ValueError(f"the executive cannot carry out plan action {label}")
    return py_trees.composites.Sequence(name=label, memory=True, children=children)
