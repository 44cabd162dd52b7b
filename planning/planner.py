"""The planning face: what the executive asks of planning, in two calls (and a third
that says what room the simulation should measure first).

    planner = CleanupPlanner(types, store_in=..., evidence=..., settings=...)
    outcome = planner.plan(world, scope)     # map, plan (one problem or batches), check,
                                             # else the safe stop
    outcome = planner.plan(world, scope, on_batch=run, cancelled=stop.is_set)
                                             # the same, each batch handed over once checked
    verdict = planner.judge(world, scope)    # is this kitchen safe, and if not, why
    wanted = planner.room_wanted(world, scope)  # what may go where: the sim measures room

It is built once per run from what was decided at load time, so the replanning
behaviour, the verifier, the `plan` command and the bench all plan and judge
the same way. Scope expansion (held items, everything inside) happens here
only; names come in and go out as the scene writes them (planning.pddl_names).
"""

from __future__ import annotations

import contextlib
import enum
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from planning import mapper, safety
from planning.cleanup import batched, plan_cleanup
from planning.domain import DOMAIN_PATH
from planning.errors import MappingError
from planning.forecast import Forecast
from planning.goals import unmet_goals
from planning.ladder import CleanupPlan, PlannerConfig
from planning.pddl_names import PddlNames
from planning.plan import PlanAction
from planning.problem import MappedProblem
from planning.safe_stop import safe_stop_actions
from world.state import WorldState

# The note of a cleanup whose plan was made before the abort, for the state it found.
PLANNED_AHEAD = "planned ahead: the run had planned this very state before the abort"


class PlanSource(enum.StrEnum):
    """Where the cleanup that runs came from (the report's `plan_source`)."""

    FAST_DOWNWARD = "fast-downward"
    SAFE_STOP = "safe-stop"
    NONE = "none"  # a drop: nothing planned


@dataclass(frozen=True)
class PlannerSettings:
    timeout_s: float = 10.0  # wall bound on one plan() call, all rungs and batches
    improve_s: float | None = 0.5  # cost-aware improvement after the first plan
    configs: Sequence[PlannerConfig] | None = None  # None: the ladder's defaults
    use_worker: bool | None = None  # None: the warm worker when it can take the call
    use_val: bool = False  # VAL on every plan as well (slower: tests and the bench)
    batch_items: int | None = None  # see planning.cleanup.plan_cleanup
    prune: bool = True  # leave out of the planner's problem what no plan needs
    anticipate: bool = True  # plan ahead for the states the run passes (planning.forecast)


@dataclass
class CleanupOutcome:
    """One plan() call: the actions to run (scene names) and how they were found."""

    source: PlanSource
    actions: list[PlanAction]
    cost: int | None
    scope: list[str]  # the items the cleanup covers, expanded (scene names)
    problem_pddl: str | None  # what the planner was given (PDDL names)
    planner_status: str | None = None  # "solved" / "failed"; None when no planner ran
    config: str | None = None  # the rung (or "batches of N") that produced the plan
    attempts: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    explanation: list[str] = field(default_factory=list)  # one line per action
    mapping_ms: float = 0.0
    planning_ms: float = 0.0
    first_plan_ms: float | None = None
    plan: CleanupPlan | None = None  # the planner's own record, PDDL names (bench, tests)

    @property
    def solved(self) -> bool:
        return self.source is PlanSource.FAST_DOWNWARD


@dataclass(frozen=True)
class Verdict:
    """The safety rules judged on one world state, over a scope."""

    violations: list[str]  # "onion: perishable not in fridge" (scene names); empty: safe
    scope: list[str]  # the items judged, expanded (scene names)
    mendable: bool = True  # False when no plan can mend what is left (unclassified items)

    @property
    def safe(self) -> bool:
        return not self.violations


class CleanupPlanner:
    """Plans and judges cleanups for one run's kitchen (see the module docstring)."""

    def __init__(self, types: Mapping[str, str], *, store_in: Mapping[str, str] | None = None,
                 evidence: Mapping[str, str] | None = None,
                 settings: PlannerSettings | None = None,
                 domain_path: Path | str = DOMAIN_PATH) -> None:
        self.types = dict(types)
        self.store_in = dict(store_in or {})
        self.evidence = dict(evidence or {})
        self.settings = settings or PlannerSettings()
        self.domain_path = domain_path
        self.forecast = Forecast()

    def anticipate(self, worlds: Sequence[WorldState], scope: Iterable[str] | None) -> None:
        """Plan, in the background and in this order, the cleanups an abort in each
        of `worlds` would need (planning.forecast): mapped and planned as plan()
        would, so that an abort that lands in one of them finds it made. Returns
        at once."""
        if not self.settings.anticipate or not worlds:
            return
        chosen = None if scope is None else list(scope)
        names = PddlNames.of_world(worlds[0])

        def problem_of(world: WorldState) -> Callable[[], MappedProblem | None]:
            def mapped() -> MappedProblem | None:
                try:
                    problem = self._map(world, chosen, PddlNames.of_world(world),
                                        prune=self.settings.prune)
                except MappingError:
                    return None
                # A large scope is streamed batch by batch when the abort comes (its
                # first batch sooner than a whole plan made ahead): not planned ahead.
                return None if batched(problem, self.settings.batch_items) else problem
            return mapped

        evidence = names.keys(self.evidence)
        self.forecast.ahead([problem_of(w) for w in worlds],
                            lambda problem, cancelled: self._plan_problem(
                                problem, evidence, cancelled))

    def _plan_problem(self, problem: MappedProblem, evidence: Mapping[str, str] | None,
                      cancelled: Callable[[], bool] | None,
                      on_batch: Callable[[list[PlanAction]], None] | None = None
                      ) -> CleanupPlan:
        """plan_cleanup with this planner's settings: the abort's call and the call
        made ahead are one call."""
        s = self.settings
        return plan_cleanup(problem, deadline_s=s.timeout_s, improve_s=s.improve_s,
                            configs=s.configs, evidence=evidence,
                            domain_path=self.domain_path, use_val=s.use_val,
                            use_worker=s.use_worker, batch_items=s.batch_items,
                            on_batch=on_batch, cancelled=cancelled)

    def plan(self, world: WorldState, scope: Iterable[str] | None, *,
             on_batch: Callable[[list[PlanAction]], None] | None = None,
             cancelled: Callable[[], bool] | None = None) -> CleanupOutcome:
        """The checked cleanup for `world` over `scope` (None: every item), or the
        safe stop when no planner configuration finds one within the bound.

        A scope planned in batches can be streamed: `on_batch` gets each batch's
        actions (scene names) once checked, from the planner's thread, and
        `cancelled` is asked before each batch. The outcome still holds the
        joined plan; when it is not solved, the batches already handed over are
        no longer a checked cleanup, and the caller looks again."""
        names = PddlNames.of_world(world)
        t0 = time.perf_counter()
        problem = self._map(world, scope, names, prune=self.settings.prune, render=False)
        if not batched(problem, self.settings.batch_items):
            problem = mapper.with_text(problem)
        # (a batched scope's whole text is written once it is planned: the report's)
        t1 = time.perf_counter()
        handed = None if on_batch is None else (lambda acts: on_batch(names.actions(acts)))
        ahead = self.forecast.take(problem.text)
        if ahead is not None:
            result = replace(ahead, notes=[*ahead.notes, PLANNED_AHEAD],
                             first_plan_ms=(time.perf_counter() - t1) * 1000)
        else:
            result = self._plan_problem(problem, names.keys(self.evidence), cancelled, handed)
        planning_ms = (time.perf_counter() - t1) * 1000
        if not result.problem.text:
            whole = mapper.with_text(result.problem)
            result = replace(result, problem=whole)
        common = {
            "scope": sorted(names.scene(n) for n in problem.scope),
            "problem_pddl": result.problem.text,
            "planner_status": result.status,
            "attempts": [names.text(str(a)) for a in result.attempts],
            "mapping_ms": (t1 - t0) * 1000,
            "planning_ms": planning_ms,
            "first_plan_ms": result.first_plan_ms,
            "plan": result,
        }
        notes = [names.text(n) for n in result.notes]
        if not result.solved:
            stop = self.safe_stop(world, "no configuration of the planner found a checked plan")
            stop.notes[:0] = notes
            for key, value in common.items():
                setattr(stop, key, value)
            return stop
        return CleanupOutcome(
            source=PlanSource.FAST_DOWNWARD, actions=names.actions(result.actions),
            cost=result.cost, config=result.config, notes=notes,
            explanation=[names.text(line) for line in result.explanation], **common)

    def safe_stop(self, world: WorldState, reason: str,
                  scope: Iterable[str] | None = None) -> CleanupOutcome:
        """The rule-based last rung: put down what is held, devices off, doors closed
        (planning.safe_stop); `reason` says why no planned cleanup runs. `scope`
        only names what the verdict will judge."""
        names = PddlNames.of_world(world)
        seen = names.world(world)
        try:
            problem = self._map(world, None, names, prune=False)
            covered = mapper.expand_scope(seen, None if scope is None else
                                          {names.pddl(n) for n in scope if n in world.items})
        except MappingError:
            actions: list[PlanAction] = []  # nothing is known to be safe to do
            covered = set(seen.items)
        else:
            actions = safe_stop_actions(problem)
        shown = names.actions(actions)
        return CleanupOutcome(
            source=PlanSource.SAFE_STOP, actions=shown, cost=None,
            scope=sorted(names.scene(n) for n in covered), problem_pddl=None,
            notes=[f"{reason}; falling back to the safe stop"],
            explanation=[f"{a}: safe stop" for a in shown])

    def warm(self, world: WorldState) -> None:
        """Map `world` once, every item in scope, for nothing but what mapping
        and judging keep (each kind of item's places, planning.mapper.rank_facts;
        each item's verdict, planning.judged): the abort's mapping and the
        judgements of a large cleanup then find them. Cold, a 400-item kitchen's first
        mapping took 430 ms beside the ticking simulation, a later one 150 ms
        alone (measured); a kitchen that cannot be mapped is left for the
        abort's mapping to say why."""
        with contextlib.suppress(MappingError):
            problem = self._map(world, None, PddlNames.of_world(world),
                                prune=self.settings.prune, render=False)
            # and judged once: a large cleanup judges its kitchen after the first
            # batch, and then reads the verdicts of every item that batch left as
            # it was (planning.judged)
            unmet_goals(problem, domain_path=self.domain_path)

    def judge(self, world: WorldState, scope: Iterable[str] | None) -> Verdict:
        """The safety rules on `world` over `scope` (None: every item)."""
        names = PddlNames.of_world(world)
        problem = self._map(world, scope, names, prune=False)
        found = safety.violations(problem, domain_path=self.domain_path, rename=names.scene)
        return Verdict([v.message for v in found],
                       sorted(names.scene(n) for n in problem.scope),
                       mendable=any(not v.standing for v in found))

    def room_wanted(self, world: WorldState, scope: Iterable[str] | None) -> dict[str, list[str]]:
        """For each fixture, the items a cleanup of `scope` may put there (scene
        names): what the simulation measures room for before planning or judging
        (sim/room.py). Empty when the world cannot be mapped (the mapping that
        follows says why)."""
        names = PddlNames.of_world(world)
        try:
            wanted = mapper.room_wanted(
                names.world(world), names.keys(self.types) or {},
                None if scope is None else {names.pddl(n) for n in scope if n in world.items},
                store_in=names.keys(self.store_in, values=True))
        except MappingError:
            return {}
        if names.identity:  # (a 400-item kitchen's 38,000 names, at every look)
            return wanted
        return {names.scene(f): [names.scene(x) for x in xs] for f, xs in wanted.items()}

    def _map(self, world: WorldState, scope: Iterable[str] | None, names: PddlNames, *,
             prune: bool, render: bool = True) -> MappedProblem:
        return mapper.map_world(
            names.world(world), names.keys(self.types) or {},
            None if scope is None else {names.pddl(n) for n in scope if n in world.items},
            store_in=names.keys(self.store_in, values=True),
            prune_ranks=prune, prune_objects=prune, render=render)
