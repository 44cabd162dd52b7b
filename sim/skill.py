"""The contract between the executive's behaviours and the simulated robot.

A Skill is a small state machine: `step()` is called once per tick, moves the
robot a little and reports progress; physics then advances by one tick in
`Kitchen.tick()`. `cancel()` stops where the robot is and leaves the world
consistent: a held item stays held, a half-open door stays where it is,
nothing teleports.
"""

from __future__ import annotations

import enum
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from world.state import WorldState


class SkillStatus(enum.Enum):
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"


class Skill(Protocol):
    name: str  # e.g. "grasp medium_bowl3"
    phase: str  # the skill's current motion phase, e.g. "reach", "grasp", "lift"
    failure: str | None  # why it failed, when step() returned FAILED
    # (item, fixture) when it failed for want of a free spot for the item there
    no_room: tuple[str, str] | None

    def step(self) -> SkillStatus: ...

    def cancel(self) -> None: ...

    def expected(self, world: WorldState) -> WorldState | None:
        """The look the skill leaves when it succeeds (None: not said)."""
        ...
