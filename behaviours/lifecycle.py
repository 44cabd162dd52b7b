"""The lifecycle of an interruption, in named states the report, the status
reply and the views all show:

    abort  requested -> stopping -> stopped -> planning -> cleaning -> verified | unsafe
    pause  requested -> stopping -> stopped -> paused -> resuming -> running
    drop   requested -> stopping -> stopped -> dropped

`stopped` is entered only when the simulation shows the robot at rest (base and
hands slower than REST_SPEED for REST_TICKS ticks in a row), never because a
flag was set: a stop is confirmed by the world.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field

from behaviours.interruptions import RequestKind

REST_SPEED = 0.01  # m/s: below this the robot counts as still
REST_TICKS = 3  # ticks in a row at rest that confirm a stop


class LifecycleState(enum.StrEnum):
    RUNNING = "running"  # the recipe goes on (before any request, and after a resume)
    REQUESTED = "requested"
    STOPPING = "stopping"
    STOPPED = "stopped"
    PAUSED = "paused"
    RESUMING = "resuming"
    PLANNING = "planning"
    CLEANING = "cleaning"
    VERIFIED = "verified"
    UNSAFE = "unsafe"
    DROPPED = "dropped"
    COMPLETED = "completed"  # the recipe ran to its end with nothing to clean


@dataclass(frozen=True)
class Transition:
    tick: int
    state: LifecycleState
    request: RequestKind | None  # whose lifecycle; None for the task's own (a failed step)
    wall: float


@dataclass
class Lifecycle:
    state: LifecycleState = LifecycleState.RUNNING
    request: RequestKind | None = None
    history: list[Transition] = field(default_factory=list)
    rest_ticks: int = 0  # ticks in a row the robot has been at rest while stopping
    stopping_since: float | None = None  # wall clock when the stop was commanded
    resume_to: LifecycleState = LifecycleState.RUNNING  # where a resume goes back to

    def enter(self, state: LifecycleState, tick: int,
              request: RequestKind | None = None) -> Transition | None:
        """Move to `state` (a no-op when already there); the transition, if any."""
        if request is not None:
            self.request = request
        elif state is LifecycleState.COMPLETED:
            self.request = None
        if state is self.state and self.history:
            return None
        self.state = state
        if state is LifecycleState.STOPPING:
            self.rest_ticks = 0
            self.stopping_since = time.perf_counter()
        moved = Transition(tick, state, self.request, time.perf_counter())
        self.history.append(moved)
        return moved

    @property
    def stopping(self) -> bool:
        return self.state in (LifecycleState.REQUESTED, LifecycleState.STOPPING)

    def at_rest(self, robot_speed: float) -> bool:
        """Count one tick of the robot's speed while stopping; True once it is confirmed
        at rest."""
        self.rest_ticks = self.rest_ticks + 1 if robot_speed < REST_SPEED else 0
        return self.rest_ticks >= REST_TICKS
