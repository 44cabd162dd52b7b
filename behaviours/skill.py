"""A py_trees behaviour that runs one simulated robot skill over many ticks.

The skill is started in `initialise` (so the decision of what to do uses the
world as it is when the phase begins, not when the tree was built), stepped
once per tick in `update`, and cancelled in `terminate` only when the
behaviour is interrupted while running: the sim's cancel leaves held items
held and doors where they are.
"""

from __future__ import annotations

from collections.abc import Callable

import py_trees
from py_trees.common import Status

from behaviours import keys
from behaviours.context import RunContext, UsesRunContext, now
from sim.skill import Skill, SkillStatus

# Given the run context, start a skill, or return None when the phase has
# nothing to do (the door is already open, the tool already held).
SkillStarter = Callable[[RunContext], Skill | None]


class SkillBehaviour(UsesRunContext, py_trees.behaviour.Behaviour):
    """One phase of a step (or of a cleanup action) as a multi-tick skill."""

    def __init__(self, name: str, phase: str, start: SkillStarter, step: int | None = None,
                 on_success: Callable[[RunContext], None] | None = None,
                 resume: SkillStarter | None = None) -> None:
        super().__init__(name=name)
        if not callable(start):
            raise TypeError("start must be a callable taking the run context")
        self.phase = phase
        self.step_index = step
        self._start = start
        self._resume = resume or start  # after a pause: decide again from the world as it is
        self._on_success = on_success
        self.skill: Skill | None = None
        self.held = False  # stopped by a pause: a fresh skill starts on the resume
        self.blackboard = self.attach_blackboard_client(name=f"{name} ({phase})",
                                                        namespace=keys.NAMESPACE)
        self.blackboard.register_key(keys.PHASE, access=py_trees.common.Access.WRITE)



    def initialise(self) -> None:
        """When the phase begins: decides from the world as it is now and starts the
        skill (not while paused: then on the resume)."""
        ctx = self.ctx
        self.blackboard.set(keys.PHASE, self.phase)
        ctx.phase_log.append((ctx.tick, self.step_index, self.phase))
        self.held = ctx.requests.paused
        self.skill = None if self.held else self._start(ctx)
        if self.step_index is not None:  # what an abort in or after this phase needs
            ctx.anticipate(self.skill)
        self.feedback_message = ("paused" if self.held else
                                 self.skill.phase if self.skill else "nothing to do")

    def update(self) -> Status:
        """Every tick: one step of the skill; its end is the phase's end. Never blocks.
        A pause stops the skill where it stands (RUNNING, nothing moves); the resume
        decides again from where things are and re-approaches from there."""
        ctx = self.ctx
        if ctx.requests.paused:
            if not self.held:
                self.held = True
                if self.skill is not None:
                    self.skill.cancel()
                    self.skill = None
            self.feedback_message = "paused"
            return Status.RUNNING
        if self.held:
            self.held = False
            self.skill = self._resume(ctx)
        if self.skill is None:
            return self._succeed()
        landed = ctx.requests.landed
        if (landed is not None and ctx.cleanup.started_wall is not None
                and "abort_to_first_motion" not in ctx.timings_ms):
            # the first step of a skill after the recipe was preempted: a cleanup motion
            ctx.timings_ms["abort_to_first_motion"] = (now() - landed.requested_wall) * 1000
        state = self.skill.step()
        self.feedback_message = self.skill.phase
        if state is SkillStatus.RUNNING:
            return Status.RUNNING
        if state is SkillStatus.SUCCEEDED:
            return self._succeed()
        self.feedback_message = f"failed: {self.skill.failure}"
        ctx.say(f"{self.name}: {self.skill.name} failed: {self.skill.failure}")
        if self.skill.no_room is not None:  # the plans to come must take the next best place
            ctx.found_no_room(*self.skill.no_room)
        record = ctx.steps.get(self.step_index) if self.step_index is not None else None
        if record is not None:
            record.failure = f"{self.skill.name}: {self.skill.failure}"
            record.failed_phase = self.phase
        return Status.FAILURE

    def _succeed(self) -> Status:
        if self._on_success is not None and self.context is not None:
            self._on_success(self.context)
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        """Cancel only an interrupted, running skill; safe to call any number of times."""
        if new_status == Status.INVALID and self.status == Status.RUNNING and self.skill:
            self.skill.cancel()
            self.feedback_message = f"preempted in {self.skill.phase}"
