"""What one run shares between its behaviours: the simulation, the knowledge
decided at load time, and the record that becomes the run report.

The context is handed to behaviours in `setup(context=...)`; behaviours stay
cheap to construct, so a tree can be built and drawn without a simulation.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    from planning.fast_downward import PlanAction
    from sim.kitchen import Kitchen
    from world.scene import Scene
    from world.state import WorldState


class RequestInbox(Protocol):
    """The abort queue as seen from the tree (executive.requests.abort_sources.AbortQueue)."""

    def drain(self) -> list[Any]: ...


@dataclass
class AbortRecord:
    kind: str
    source: str
    requested_tick: int
    requested_wall: float
    during_step: int | None
    requested_sim: float = 0.0
    preempted_tick: int | None = None
    preempted_wall: float | None = None


@dataclass
class StepRecord:
    index: int
    describe: str
    started_tick: int
    ended_tick: int | None = None
    status: str = "running"


@dataclass
class RunContext:
    kitchen: Kitchen
    scene: Scene
    inbox: RequestInbox
    types: dict[str, str]  # PDDL type of every item and fixture
    step_items: dict[int, list[str]]  # the items each step names (cleanup scope)
    cleanup_scope: str = "relevant"  # or "all"
    planner_timeout: float = 10.0
    improve_s: float | None = 0.5  # cost-aware improvement after the first plan
    planner_configs: Any = None  # None: the planning ladder's defaults (tests force faults)
    store_in: dict[str, str] = field(default_factory=dict)  # the scene's per-item overrides
    evidence: dict[str, str] = field(default_factory=dict)  # classification evidence per item
    max_cleanup_attempts: int = 3
    tick: int = 0
    abort: AbortRecord | None = None
    nested: list[AbortRecord] = field(default_factory=list)  # requests during the cleanup
    escalation_window_s: float = 2.0  # a second abort this soon (clock and sim) escalates
    escalated: bool = False
    drop_requested: bool = False
    cleanup_generation: int = 0  # bumped by each nested request: the cleanup restarts
    scope_union: set[str] = field(default_factory=set)
    steps: dict[int, StepRecord] = field(default_factory=dict)
    touched: set[str] = field(default_factory=set)
    events: list[tuple[int, str]] = field(default_factory=list)
    timings_ms: dict[str, float] = field(default_factory=dict)
    problem_pddl: str | None = None
    plan: list[PlanAction] | None = None
    plan_cost: float | None = None
    plan_source: str | None = None  # "fast-downward", "safe-stop" or "none"
    planner_status: str | None = None
    planner_config: str | None = None
    planner_attempts: list[str] = field(default_factory=list)
    plan_explanations: list[str] = field(default_factory=list)
    planning_notes: list[str] = field(default_factory=list)
    scope: list[str] = field(default_factory=list)
    violations: list[str] = field(default_factory=list)
    cleanup_attempts: int = 0
    cleanup_started_wall: float | None = None
    cleanup_ended_wall: float | None = None
    log: list[str] = field(default_factory=list)
    phase_log: list[tuple[int, int | None, str]] = field(default_factory=list)  # tick, step, phase
    # True while a worker (the planner) runs: the tick loop then paces itself to
    # real time instead of spinning, so it does not starve the planner of a core.
    background_busy: bool = False
    wake: threading.Event = field(default_factory=threading.Event)  # set when a worker finishes

    def note(self, event: str) -> None:
        """Mark a moment worth a tree snapshot (the runner takes it after the tick)."""
        self.events.append((self.tick, event))

    def say(self, message: str) -> None:
        self.log.append(f"[tick {self.tick}] {message}")

    def current_step(self) -> int | None:
        running = [s.index for s in self.steps.values() if s.status == "running"]
        return running[-1] if running else None

    def scope_items(self, world: WorldState) -> set[str] | None:
        """The items the cleanup must make safe (CONTRACT: Cleanup scope); None means all."""
        if self.cleanup_scope == "all":
            return None
        scope = set(self.touched)
        for index in self.steps:
            scope.update(self.step_items.get(index, []))
        for hand_item in (world.robot.left, world.robot.right):
            if hand_item:
                scope.add(hand_item)
        scope |= self.scope_union
        expanded = set(scope)
        for name in scope:
            expanded |= world.inside_transitively(name)
        result = {n for n in expanded if n in world.items}
        self.scope_union |= result
        return result


def now() -> float:
    return time.perf_counter()
