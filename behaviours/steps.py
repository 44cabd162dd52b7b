"""Recipe steps as py_trees subtrees: one Sequence per step, one child per phase.

Every phase decides what to do when it starts, from a fresh look at the
world: `open` opens the fixture the object is in only if it is closed, and
`close` closes only what this step opened.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import py_trees
from py_trees.common import Status

from behaviours import keys
from behaviours.context import RunContext, StepRecord, StepStatus, UsesRunContext
from behaviours.skill import SkillBehaviour, SkillStarter
from sim.skill import Skill
from world.state import WorldState


def enclosing_fixture(world: WorldState, name: str) -> str | None:
    """The fixture an item (or a fixture itself) sits in, through nested vessels."""
    seen: set[str] = set()
    while name not in world.fixtures:
        item = world.items.get(name)
        if item is None or item.at is None or name in seen:
            return None
        seen.add(name)
        name = item.at
    return name


_FULLY_OPEN = 0.95  # door fraction a resumed `open` phase finishes to


class StepSequence(UsesRunContext, py_trees.composites.Sequence):
    """A recipe step: records when it begins and ends, for scope and triggers."""

    def __init__(self, name: str, index: int, children: list[py_trees.behaviour.Behaviour]):
        super().__init__(name=name, memory=True, children=children)
        self.index = index
        self.blackboard = self.attach_blackboard_client(name=name, namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.STEP, access=py_trees.common.Access.WRITE)


    def initialise(self) -> None:
        """When the step begins: records it (its items join the cleanup scope)."""
        ctx = self.ctx
        self.blackboard.set(keys.STEP, self.index)
        ctx.steps[self.index] = StepRecord(self.index, self.name, ctx.tick)
        ctx.say(f"step {self.index} begins: {self.name}")

    def terminate(self, new_status: Status) -> None:
        """When the step ends or is preempted: records how (idempotent)."""
        if self.context is None or self.index not in self.context.steps:
            return
        record = self.context.steps[self.index]
        if record.status is not StepStatus.RUNNING:
            return
        if new_status == Status.SUCCESS:
            record.status = StepStatus.COMPLETED
        elif new_status == Status.FAILURE:
            record.status = StepStatus.FAILED
        elif self.status == Status.RUNNING:
            record.status = StepStatus.PREEMPTED
        else:
            return
        record.ended_tick = self.context.tick
        self.context.say(f"step {self.index} {record.status}: {self.name}")


class _DoorMemory:
    """Which fixture a step opened, so that it closes that one and only that one
    (and, after a pause, finishes opening or closing the one it was moving)."""

    def __init__(self) -> None:
        self.opened: list[str] = []
        self.closing: str | None = None


def _navigate(target: str) -> SkillStarter:
    return lambda ctx: ctx.kitchen.navigate(target)


def _open_around(target: str, memory: _DoorMemory) -> SkillStarter:
    def start(ctx: RunContext) -> Skill | None:
        world = ctx.kitchen.snapshot()
        if world.holder_of(target):
            return None
        fixture = enclosing_fixture(world, target)
        state = world.fixtures.get(fixture) if fixture else None
        if state is None or not state.opens:
            return None
        if fixture in memory.opened:  # resumed: open it the rest of the way
            return None if (state.door_fraction or 0.0) >= _FULLY_OPEN else ctx.kitchen.open(
                fixture)
        if state.open:
            return None
        memory.opened.append(fixture)  # type: ignore[arg-type]
        return ctx.kitchen.open(fixture)

    return start


def _close_opened(memory: _DoorMemory) -> SkillStarter:
    def start(ctx: RunContext) -> Skill | None:
        if memory.closing is None and memory.opened:
            memory.closing = memory.opened.pop()
        fixture = memory.closing
        if fixture is None:
            return None
        world = ctx.kitchen.snapshot()
        state = world.fixtures.get(fixture)
        if state is None or not state.open:
            memory.closing = None
            return None
        return ctx.kitchen.close(fixture)

    return start


def _grasp(item: str, hand: str | None = None) -> SkillStarter:
    def start(ctx: RunContext) -> Skill | None:
        if ctx.kitchen.snapshot().holder_of(item):
            return None
        return ctx.kitchen.grasp(item, hand)

    return start


def touch(item: str) -> Callable[[RunContext], None]:
    """Remember that the robot handled `item`: it joins the cleanup scope."""
    return lambda ctx: ctx.scope.touched.add(item)


def place_phase(name: str, item: str, to: str, step: int | None) -> SkillBehaviour:
    """Place a held item at `to`; resumed after a pause, nothing to do when the item
    was already let go there."""
    return SkillBehaviour(name, "place", lambda ctx: ctx.kitchen.place(item, to), step,
                          resume=_place_unless_there(item, to))


def _place_unless_there(item: str, to: str) -> SkillStarter:
    def start(ctx: RunContext) -> Skill | None:
        world = ctx.kitchen.snapshot()
        state = world.items.get(item)
        if state is not None and state.held_by is None and to in (state.at,
                                                                  world.fixture_of(item)):
            return None
        return ctx.kitchen.place(item, to)

    return start


def fetch_phases(index: int | None, item: str, to: str, hand: str | None = None,
                 source: str | None = None) -> list[py_trees.behaviour.Behaviour]:
    """approach, open, grasp, close, carry, open, place, close."""
    src_doors, dst_doors = _DoorMemory(), _DoorMemory()
    return [
        SkillBehaviour(f"approach {source or item}", "approach", _navigate(source or item), index),
        SkillBehaviour("open", "open", _open_around(item, src_doors), index),
        SkillBehaviour(f"grasp {item}", "grasp", _grasp(item, hand), index,
                       on_success=touch(item)),
        SkillBehaviour("close", "close", _close_opened(src_doors), index),
        SkillBehaviour(f"carry to {to}", "carry", _navigate(to), index),
        SkillBehaviour("open", "open", _open_around(to, dst_doors), index),
        place_phase(f"place {item} at {to}", item, to, index),
        SkillBehaviour("close", "close", _close_opened(dst_doors), index),
    ]


def build_step(step: Any) -> py_trees.behaviour.Behaviour:
    """The subtree for one recipe step (an executive.inputs.recipe.Step)."""
    f, i, verb = step.fields, step.index, step.verb
    obj = f.get("object")
    children: list[py_trees.behaviour.Behaviour]
    if verb in ("fetch", "move", "transfer"):
        # an item an earlier step cut: each of its pieces, one after the other
        children = [phase for item in (step.pieces or (obj,))
                    for phase in fetch_phases(i, item, f["to"], source=f.get("from"))]
    elif verb == "pick":
        doors = _DoorMemory()
        children = [
            SkillBehaviour(f"approach {obj}", "approach", _navigate(obj), i),
            SkillBehaviour("open", "open", _open_around(obj, doors), i),
            SkillBehaviour(f"grasp {obj}", "grasp", _grasp(obj, f.get("hand")), i,
                           on_success=touch(obj)),
            SkillBehaviour("close", "close", _close_opened(doors), i),
        ]
    elif verb == "put":
        doors = _DoorMemory()
        children = [
            SkillBehaviour(f"carry to {f['to']}", "carry", _navigate(f["to"]), i),
            SkillBehaviour("open", "open", _open_around(f["to"], doors), i),
            place_phase(f"place {obj} at {f['to']}", obj, f["to"], i),
            SkillBehaviour("close", "close", _close_opened(doors), i),
        ]
    elif verb in ("open", "close", "turn_on", "turn_off"):
        # the verb names the Kitchen's skill factory (kitchen.open(fixture), ...)
        action = lambda ctx, o=obj, v=verb: getattr(ctx.kitchen, v)(o)  # noqa: E731
        children = [
            SkillBehaviour(f"approach {obj}", "approach", _navigate(obj), i),
            SkillBehaviour(f"{verb} {obj}", verb, action, i),
        ]
    elif verb in ("cut", "peel"):
        tool, strokes = f["with"], int(f.get("strokes", 4))
        made = [m.name for m in step.makes]  # the pieces, or the peel (world.pieces)
        if verb == "cut":
            work: SkillStarter = lambda ctx, o=obj, t=tool, n=strokes, m=made: (  # noqa: E731
                ctx.kitchen.cut(o, t, n, pieces=m or None))
        else:
            work = lambda ctx, o=obj, t=tool, n=strokes, m=made: ctx.kitchen.peel(  # noqa: E731
                o, t, n, peel=m[0] if m else None)
        doors = _DoorMemory()
        children = [
            SkillBehaviour(f"approach {tool}", "approach", _navigate(tool), i),
            SkillBehaviour("open", "open", _open_around(tool, doors), i),
            SkillBehaviour(f"grasp {tool}", "grasp", _grasp(tool), i, on_success=touch(tool)),
            SkillBehaviour("close", "close", _close_opened(doors), i),
            SkillBehaviour(f"carry to {obj}", "carry", _navigate(obj), i),
            SkillBehaviour(f"{verb} {obj} ({strokes} strokes)", verb, work, i,
                           on_success=touch(obj)),
        ]
    elif verb == "bake":
        oven = step.fields.get("oven") or "oven"
        seconds = float(f.get("seconds", 10))
        children = [
            *fetch_phases(i, obj, oven),
            SkillBehaviour(f"turn_on {oven}", "turn_on",
                           lambda ctx, o=oven: ctx.kitchen.turn_on(o), i),
            SkillBehaviour(f"bake {seconds:g} s", "bake",
                           lambda ctx, s=seconds: ctx.kitchen.wait(s), i),
            SkillBehaviour(f"turn_off {oven}", "turn_off",
                           lambda ctx, o=oven: ctx.kitchen.turn_off(o), i),
        ]
    elif verb == "wait":
        seconds = float(f["seconds"])
        children = [SkillBehaviour(f"wait {seconds:g} s", "wait",
                                   lambda ctx, s=seconds: ctx.kitchen.wait(s), i)]
    else:
        raise ValueError(f"no behaviour for verb {verb!r}")
    return StepSequence(f"{i}. {step.describe()}", i, children)
