"""What one run shares between its behaviours: the simulation, the planner built
at load time, what the cleanup covers, the requests that landed and the record
that becomes the run report.

The context is handed to behaviours in `setup(context=...)`; behaviours stay
cheap to construct, so a tree can be built and drawn without a simulation.
"""

from __future__ import annotations

import enum
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from behaviours.interruptions import RequestInbox, RequestKind, RequestSource
from behaviours.lifecycle import Lifecycle, LifecycleState
from planning.planner import CleanupOutcome, CleanupPlanner, PlanSource, Verdict
from sim.room import look, measure_room

if TYPE_CHECKING:
    from sim.kitchen import Kitchen
    from sim.skill import Skill
    from world.state import WorldState


class StepStatus(enum.StrEnum):
    RUNNING = "running"
    COMPLETED = "completed"
    FAILED = "failed"
    PREEMPTED = "preempted"


@dataclass
class StepRecord:
    index: int
    describe: str
    started_tick: int
    ended_tick: int | None = None
    status: StepStatus = StepStatus.RUNNING
    failure: str | None = None  # why it failed, in words
    failed_phase: str | None = None  # the phase whose skill failed (grasp, carry, open...)


@dataclass
class AbortRecord:
    """One request as it landed on the tree: when, during which step, and when it
    preempted the task."""

    kind: RequestKind
    source: RequestSource
    requested_tick: int
    requested_wall: float
    during_step: int | None
    requested_sim: float = 0.0
    preempted_tick: int | None = None
    preempted_wall: float | None = None


@dataclass
class PauseRecord:
    source: RequestSource
    requested_tick: int
    requested_sim: float
    resumed_tick: int | None = None
    resumed_by: RequestSource | None = None


@dataclass
class Interruptions:
    """The request that stopped the task, those that came during its cleanup, and
    the pauses."""

    landed: AbortRecord | None = None
    nested: list[AbortRecord] = field(default_factory=list)
    escalation_window_s: float = 2.0  # a second abort this soon (clock and sim) escalates
    escalated: bool = False
    dropped: bool = False  # a drop came during the cleanup: stop it where it is
    generation: int = 0  # bumped by each nested request: the cleanup restarts
    pauses: list[PauseRecord] = field(default_factory=list)
    pause_timeout_s: float | None = None  # a longer pause becomes an abort
    pause_timed_out: bool = False
    stopped_at_once: bool = False  # `q`, a second Ctrl-C, SIGTERM: no cleanup at all

    @property
    def paused(self) -> bool:
        return bool(self.pauses) and self.pauses[-1].resumed_tick is None

    @property
    def latest(self) -> AbortRecord | None:
        return self.nested[-1] if self.nested else self.landed


@dataclass
class CleanupScope:
    """What the cleanup must make safe (`relevant`: the items the steps begun name,
    those the robot touched, and whatever earlier cleanups covered; `all`: every
    item). The planner adds held items and everything inside (planning.planner)."""

    mode: str  # "relevant" or "all"
    step_items: dict[int, list[str]]  # the items each step names
    touched: set[str] = field(default_factory=set)
    covered: set[str] = field(default_factory=set)  # every item a cleanup or verdict covered

    def named(self, steps_begun: Any) -> set[str] | None:
        """The items to ask the planner for; None means every item."""
        if self.mode == "all":
            return None
        named = self.touched | self.covered
        for index in steps_begun:
            named.update(self.step_items.get(index, []))
        return named


@dataclass
class CleanupRecord:
    """What the cleanups planned and found, for the report and the views. Fields
    keep their last known value across attempts (a safe stop after an escalation
    still reports the problem the planner was given before)."""

    attempts: int = 0
    started_wall: float | None = None
    ended_wall: float | None = None
    planning_since: float | None = None  # when the running planner call started
    scope: list[str] = field(default_factory=list)
    violations: list[str] = field(default_factory=list)
    problem_pddl: str | None = None
    plan: list[Any] | None = None  # PlanAction, scene names
    plan_cost: float | None = None
    plan_source: PlanSource | None = None
    planner_status: str | None = None
    planner_config: str | None = None
    planner_attempts: list[str] = field(default_factory=list)
    plan_explanations: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def take(self, outcome: CleanupOutcome) -> None:
        """Record the cleanup about to run."""
        if outcome.problem_pddl is not None:
            self.problem_pddl = outcome.problem_pddl
        if outcome.planner_status is not None:
            self.planner_status = outcome.planner_status
            self.planner_attempts = list(outcome.attempts)
        if outcome.config is not None:
            self.planner_config = outcome.config
        if outcome.scope:
            self.scope = list(outcome.scope)
        self.notes.extend(outcome.notes)
        self.plan = list(outcome.actions)
        self.plan_cost = outcome.cost
        self.plan_source = outcome.source
        self.plan_explanations = list(outcome.explanation)


_CLEANUP_STATES = (LifecycleState.PLANNING, LifecycleState.CLEANING, LifecycleState.VERIFIED,
                   LifecycleState.UNSAFE, LifecycleState.DROPPED)


@dataclass
class RunContext:
    kitchen: Kitchen
    inbox: RequestInbox
    planner: CleanupPlanner
    scope: CleanupScope
    # Told of every moment worth a tree snapshot (tick, event); the runner's seam.
    on_event: Callable[[int, str], None] | None = None
    tick: int = 0
    steps: dict[int, StepRecord] = field(default_factory=dict)
    requests: Interruptions = field(default_factory=Interruptions)
    lifecycle: Lifecycle = field(default_factory=Lifecycle)
    cleanup: CleanupRecord = field(default_factory=CleanupRecord)
    events: list[tuple[int, str]] = field(default_factory=list)
    timings_ms: dict[str, float] = field(default_factory=dict)
    log: list[str] = field(default_factory=list)
    phase_log: list[tuple[int, int | None, str]] = field(default_factory=list)  # tick, step, phase
    # True while a worker (the planner) runs: the tick loop then paces itself to
    # real time instead of spinning, so it does not starve the planner of a core.
    background_busy: bool = False
    # True while the robot waits for its cleanup's first plan (or first batch): the
    # tick loop then leaves the planner more of the interpreter (executive/runner.py).
    awaiting_plan: bool = False
    wake: threading.Event = field(default_factory=threading.Event)  # set when a worker finishes
    # Where setting an item down found no free spot: fixture -> {item: what the fixture
    # held then}. While it holds the same, the looks say it is full for that item.
    no_room: dict[str, dict[str, frozenset[str]]] = field(default_factory=dict)

    def note(self, event: str) -> None:
        """Mark a moment worth a tree snapshot."""
        self.events.append((self.tick, event))
        if self.on_event is not None:
            self.on_event(self.tick, event)

    def enter(self, state: LifecycleState, request: RequestKind | None = None) -> None:
        """Move the interruption's lifecycle on; the report's events show each move.
        While paused, the cleanup's own moves wait for the resume."""
        if self.requests.paused and state in _CLEANUP_STATES and request is None:
            self.lifecycle.resume_to = state
            return
        moved = self.lifecycle.enter(state, self.tick, request)
        if moved is not None:
            label = f"{moved.request}: {state}" if moved.request is not None else str(state)
            self.events.append((self.tick, label))

    def say(self, message: str) -> None:
        self.log.append(f"[tick {self.tick}] {message}")

    def current_step(self) -> int | None:
        running = [s.index for s in self.steps.values() if s.status is StepStatus.RUNNING]
        return running[-1] if running else None

    def scope_request(self) -> set[str] | None:
        """The items this cleanup is asked to cover (see CleanupScope)."""
        return self.scope.named(self.steps)

    def covered(self, items: list[str]) -> None:
        """What a plan or verdict covered stays in scope for every later one."""
        self.scope.covered |= set(items)

    def look(self) -> WorldState:
        """A snapshot with each storage's room measured for what this cleanup may
        bring (tick thread: it reads pybullet); what Replan plans from and
        every verdict judges, so "full" means the simulation found no room, or
        the robot, setting the item down there, found no spot."""
        scope = self.scope_request()
        world = look(self.kitchen, lambda world: self.planner.room_wanted(world, scope))
        return self._with_no_room(world) if self.no_room else world

    def found_no_room(self, item: str, fixture: str) -> None:
        """A place failed for want of a free spot: the packing was wrong for this
        item here (its grip, its tilt), and a plan that tries it again fails
        again. Until what the fixture holds changes, the looks call it full for
        this item and for any at least as large; a smaller one (the knife, after
        the bowl found no spot) may still go in."""
        inside = frozenset(self.kitchen.snapshot().inside_transitively(fixture))
        self.no_room.setdefault(fixture, {})[item] = inside
        self.say(f"{fixture} has no room for {item}: the next plans leave it out")

    def _with_no_room(self, world: WorldState) -> WorldState:
        fixtures = dict(world.fixtures)
        for fixture, items in self.no_room.items():
            state = fixtures.get(fixture)
            if state is None:
                continue
            inside = frozenset(world.inside_transitively(fixture))
            failed = [i for i, then in items.items() if then == inside and i in world.items]
            full_for = {other for other in world.items if other not in inside and any(
                _as_large(world.items[other].aabb, world.items[i].aabb) for i in failed)}
            if full_for:
                fixtures[fixture] = replace(state, unfit=tuple(sorted({*state.unfit, *full_for})),
                                            room_for_all=False)
        return replace(world, fixtures=fixtures)

    def anticipate(self, skill: Skill | None) -> None:
        """A recipe phase begins: hand the planner this state, and the one `skill`
        will leave, to plan ahead for (planning.forecast), so that an abort landing
        in either finds its plan made. Only before the first request: a cleanup
        plans from its own looks."""
        if (self.requests.landed is not None or self.cleanup.attempts
                or not self.planner.settings.anticipate):
            return
        scope = self.scope_request()
        world = self.look()
        after = skill.expected(world) if skill is not None else None
        if after is not None:  # its room as the look after the skill will measure it
            after = measure_room(self.kitchen, after, self.planner.room_wanted(after, scope))
        # the state it will leave first: the one it is in was, as a rule, the previous
        # phase's expected outcome, planned then
        self.planner.anticipate([world] if after is None else [after, world], scope)

    def judge(self, world: WorldState) -> Verdict:
        """The safety verdict on `world` over the run's scope, recorded."""
        verdict = self.planner.judge(world, self.scope_request())
        self.covered(verdict.scope)
        self.cleanup.scope = list(verdict.scope)
        return verdict


class UsesRunContext:
    """For the tree's nodes that work on the run: the context arrives in setup(), so
    a tree can be built and drawn without a simulation."""

    context: RunContext | None = None
    name: str

    def setup(self, **kwargs: Any) -> None:
        """Once, before the first tick (or when a cleanup is inserted): takes the run
        context; TypeError without one."""
        self.context = context_from(kwargs, self.name)

    @property
    def ctx(self) -> RunContext:
        if self.context is None:
            raise TypeError(f"{self.name}: ticked before setup(context=...)")
        return self.context


def context_from(kwargs: dict[str, Any], who: str) -> RunContext:
    """The context a behaviour's setup() must be given: a clear TypeError otherwise."""
    context = kwargs.get("context")
    if not isinstance(context, RunContext):
        found = type(context).__name__ if context is not None else "nothing"
        raise TypeError(f"{who}: setup() needs context=RunContext, got {found}")
    return context


def now() -> float:
    return time.perf_counter()


def _as_large(aabb: tuple[Any, Any], than: tuple[Any, Any]) -> bool:
    """Whether a box is at least as large as another along each of its sorted
    extents (an item that big finds no spot where the smaller one found none)."""
    size = sorted(hi - lo for lo, hi in zip(*aabb, strict=True))
    other = sorted(hi - lo for lo, hi in zip(*than, strict=True))
    return all(a >= b - 1e-6 for a, b in zip(size, other, strict=True))
