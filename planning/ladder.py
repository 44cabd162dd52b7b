"""The planner's fallback ladder over one cleanup problem.

Rungs, each run by Fast Downward within what is left of the deadline:

1. `costed`: lazy weighted A* (w=3, then 2, then 1 repeated) with LAMA's
   heuristics on the actions' costs, improving its first plan for at most
   `improve_s`. Its first plan already reads how far the robot walks: on the
   54 batches of a 400-item kitchen it cost 15,500 against 25,200 for LAMA's
   unit-cost greedy first plan, at a few milliseconds more a batch. On some
   batch that search may be slow to find any plan (once 12 s), so it gets
   `first_plan_s` for one;
2. `costed-lama`: LAMA 2011 (the driver's seq-sat-lama-2011: a unit-cost greedy
   first plan, then the same cost-aware iterations), when the first rung
   found none in its time (not after it proved there is none, or crashed);
3. `unit-ff`: lazy greedy search with the FF heuristic alone, unit costs: no
   landmark set-up, the cheapest configuration that still plans well.

A rung that times out, crashes, reports "unsolvable" or returns a plan that
fails the check hands over to the next. A plan that overfills a fixture the
mapper left uncapped is planned once more with that fixture counted. Every
attempt is recorded (config, status, ms, cost). Tests force failures with
`configs=` (a config whose `driver` is a script that crashes or hangs).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from planning import fast_downward
from planning.bound import lower_bound
from planning.check import PlanCheck, check_plan, plan_cost
from planning.domain import DOMAIN_PATH
from planning.explain import explain, placement_notes
from planning.goals import unmet_goals
from planning.mapper import SLOT_PREDICATES, recount
from planning.plan import PlanAction
from planning.planner_result import PlanResult, PlanStatus
from planning.problem import Atom, MappedProblem


@dataclass(frozen=True)
class PlannerConfig:
    """One rung: how Fast Downward is run."""

    name: str
    alias: str | None = "lama-first"
    search: tuple[str, ...] | None = None  # replaces the alias: ("--search", "...")
    translate_options: tuple[str, ...] = ()
    driver: Path | str | None = None  # another fast-downward.py (or a test's stand-in)
    anytime: bool = False  # improves its first plan: stop it improve_s after that plan
    share: float = 0.6  # of the time left, when more rungs follow
    first_plan_s: float | None = None  # no plan that long into the search: the next rung
    when_slow: bool = False  # only after a rung that ran out of time (not one that failed)


# LAMA's heuristics on the actions' costs + 1 (as seq-sat-lama-2011 improves with)
_COSTED_HEURISTICS = (
    "let(hlm,eval_modify_costs(landmark_sum(lm_reasonable_orders_hps(lm_rhw()),pref=true),"
    "cost_type=plusone),let(hff,eval_modify_costs(ff(),cost_type=plusone),")


def _weighted(*weights: int) -> str:
    phases = ",".join(f"lazy_wastar([hff,hlm],preferred=[hff,hlm],w={w})" for w in weights)
    return f"{_COSTED_HEURISTICS}iterated([{phases}],repeat_last=true)))"


COSTED = PlannerConfig("costed", alias=None, search=("--search", _weighted(3, 2, 1)),
                       anytime=True, first_plan_s=0.25)
COSTED_LAMA = PlannerConfig("costed-lama", alias="seq-sat-lama-2011", anytime=True,
                            when_slow=True)
UNIT_FF = PlannerConfig(
    "unit-ff",
    alias=None,
    search=(
        "--search",
        "let(hff,eval_modify_costs(ff(),cost_type=one),"
        "lazy_greedy([hff],preferred=[hff],cost_type=one))",
    ),
)
DEFAULT_LADDER: tuple[PlannerConfig, ...] = (COSTED, COSTED_LAMA, UNIT_FF)
# A* with no heuristic: the cheapest plan of a small task, the first one it finds.
# Closing a batch of 8 doors and devices is a shortest walk through them (what
# order?), where every heuristic search's first plan is poor (the 4 door batches
# of a 400-item kitchen: 2,331 for `costed` unimproved, 1,356 here, in 5-17 ms
# each) and improving it took 30-130 ms a batch. Its state space is the robot's
# place times each door's state: 2,300 states for 8 doors.
OPTIMAL = PlannerConfig("optimal", alias=None, search=("--search", "astar(blind())"),
                        first_plan_s=0.25, share=0.5)
DOOR_LADDER: tuple[PlannerConfig, ...] = (OPTIMAL, *DEFAULT_LADDER)


@dataclass(frozen=True)
class Attempt:
    """One planner call of the ladder."""

    config: str
    status: str  # a PlanStatus name, INVALID (a plan that failed the check) or CANCELLED
    ms: float
    cost: int | None = None
    first_plan_ms: float | None = None
    plans: int = 0
    detail: str = ""
    peak_rss_kb: int | None = None  # the planner's max RSS, when known (warm worker)
    via: str = ""  # "worker" or "driver"

    def __str__(self) -> str:
        cost = f", cost {self.cost}" if self.cost is not None else ""
        detail = f": {self.detail}" if self.detail else ""
        return f"{self.config}: {self.status} in {self.ms:.0f} ms{cost}{detail}"


@dataclass(frozen=True)
class CleanupPlan:
    """What plan_cleanup found. `actions` is empty unless solved."""

    solved: bool
    actions: list[PlanAction]
    cost: int | None
    config: str | None  # the rung that produced the plan
    problem: MappedProblem  # what the plan was checked against (slots may have been added)
    attempts: list[Attempt] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    explanation: list[str] = field(default_factory=list)  # one line per action
    total_ms: float = 0.0
    first_plan_ms: float | None = None  # from the call to the first plan of the winning rung

    @property
    def status(self) -> str:
        return "solved" if self.solved else "failed"


_MIN_RUNG_S = 0.05


def own_facts(init: frozenset[Atom], hidden: frozenset[str] | set[str],
              fixtures: Iterable[str], named: Iterable[str] = ()) -> frozenset[Atom]:
    """The facts of `init` a plan over the shown objects can read or change: those
    that name no `hidden` object (but the `named` ones: the goal's), every slot
    fact, and what rests directly in each fixture (its count). The replay of such a
    plan, its overfill counts, its goals and its explanation are the same on these
    as on the whole kitchen (planning.check replays the shown objects only; the
    hidden ones' other facts feed nothing a shown object's rules read), and cost
    a batch, not the kitchen: at 400 items every one of them read every fact."""
    gone = set(hidden) - set(named)
    places = set(fixtures)
    if not gone:
        return init
    return frozenset(a for a in init if a[0] in SLOT_PREDICATES
                     or not any(x in gone for x in a[1:])
                     or (a[0] == "at" and (a[2] in places or a[2] not in gone)))


def check_result(plan: CleanupPlan, *, use_val: bool = False,
                 domain_path: Path | str = DOMAIN_PATH) -> PlanCheck:
    """The check `plan_problem(check=True)` makes of a solved plan's actions."""
    return check_plan(_checked_view(plan.problem), plan.actions, use_val=use_val,
                      domain_path=domain_path)


def _checked_view(problem: MappedProblem) -> MappedProblem:
    """`problem` with its own facts only (see `own_facts`), for the check and the
    explanation; `problem` itself when that leaves nothing out."""
    named = {x for g in problem.goal for x in g[1:]}
    init = own_facts(problem.init, problem.hidden, problem.roles, named)
    return problem if len(init) == len(problem.init) else replace(problem, init=init)


def plan_problem(
    problem: MappedProblem,
    deadline_s: float,
    *,
    improve_s: float | None = None,
    configs: Sequence[PlannerConfig] | None = None,
    evidence: Mapping[str, str] | None = None,
    domain_path: Path | str = DOMAIN_PATH,
    use_val: bool = False,
    use_worker: bool | None = None,
    explain_plan: bool = True,
    cancel: Callable[[], bool] | None = None,
    check: bool = True,
) -> CleanupPlan:
    """One problem, rung by rung of the ladder, within `deadline_s` seconds (wall,
    all rungs); see the module docstring. `improve_s` bounds how long an anytime
    rung improves after its first plan (None: until its share of the deadline);
    `configs` replaces the ladder; `evidence` (item -> why it was typed so) goes
    into the explanation; `use_val` also runs VAL; `explain_plan=False` skips the
    explanation and placement notes (a batch's: the joined plan gets them);
    `cancel` (asked while the planner runs and between rungs) stops the ladder,
    unsolved, its attempt CANCELLED. `check=False` returns the first rung's plan
    unchecked (the caller checks it with `check_result`, and plans again with the
    check when it fails): planning.batches checks a batch while the next is planned.
    """
    if deadline_s <= 0:
        raise ValueError(f"deadline_s must be positive, got {deadline_s}")
    ladder = tuple(configs) if configs is not None else DEFAULT_LADDER
    if not ladder:
        raise ValueError("configs must name at least one configuration")
    start = time.perf_counter()
    attempts: list[Attempt] = []
    notes: list[str] = list(problem.notes)
    current = problem
    for index, config in enumerate(ladder):
        if cancel is not None and cancel():
            notes.append(f"{config.name}: skipped, cancelled")
            break
        if config.when_slow and not (attempts and attempts[-1].status == "TIMEOUT"):
            continue
        left = deadline_s - (time.perf_counter() - start)
        if left < _MIN_RUNG_S:
            notes.append(f"{config.name}: skipped, the deadline has passed")
            attempts.append(Attempt(config.name, "SKIPPED", 0.0, detail="no time left"))
            continue
        last = index == len(ladder) - 1
        budget = left if last else max(_MIN_RUNG_S, left * config.share)
        found = _run_rung(current, config, budget, improve_s, domain_path, use_val, attempts,
                          use_worker, cancel, check)
        if found is None:
            if not attempts or attempts[-1].config != config.name:
                attempts.append(Attempt(config.name, "SKIPPED", 0.0, detail="no time left"))
            notes.append(f"{config.name} failed ({attempts[-1].status}): "
                         + ("next configuration" if not last else "no plan; safe stop next"))
            continue
        current, actions, first_ms, rung_start, view = found
        cost = plan_cost(current, actions, domain_path=domain_path)
        if index > 0:
            notes.append(f"planned by the fallback configuration {config.name}")
        if explain_plan:
            notes += placement_notes(view, actions, domain_path=domain_path)
        return CleanupPlan(
            solved=True,
            actions=actions,
            cost=cost,
            config=config.name,
            problem=current,
            attempts=attempts,
            notes=notes,
            explanation=explain(view, actions, evidence, domain_path=domain_path)
            if explain_plan else [],
            total_ms=(time.perf_counter() - start) * 1000,
            first_plan_ms=None if first_ms is None else (rung_start - start) * 1000 + first_ms,
        )
    return CleanupPlan(
        solved=False,
        actions=[],
        cost=None,
        config=None,
        problem=current,
        attempts=attempts,
        notes=notes,
        total_ms=(time.perf_counter() - start) * 1000,
    )


def _run_rung(
    problem: MappedProblem,
    config: PlannerConfig,
    budget_s: float,
    improve_s: float | None,
    domain_path: Path | str,
    use_val: bool,
    attempts: list[Attempt],
    use_worker: bool | None = None,
    cancel: Callable[[], bool] | None = None,
    check: bool = True,
) -> tuple[MappedProblem, list[PlanAction], float | None, float, MappedProblem] | None:
    """Plan with one configuration (and once more with slots for the fixtures a plan
    overfilled); the checked plan (and the view it was checked on), or None."""
    rung_start = time.perf_counter()
    current = problem
    bound = None
    if config.anytime and improve_s != 0:  # only a search that improves can stop early
        bound = lower_bound(problem, {a[1] for a in unmet_goals(problem, domain_path=domain_path)
                                      if len(a) > 1})
    for _ in range(2):
        left = budget_s - (time.perf_counter() - rung_start)
        if left < _MIN_RUNG_S:
            break
        result = _call(current, config, left, improve_s, domain_path, use_worker, bound, cancel)
        mem = {"peak_rss_kb": result.peak_rss_kb, "via": result.via}
        if cancel is not None and cancel():
            attempts.append(Attempt(config.name, "CANCELLED", result.planner_ms, **mem))
            return None
        if not result.solved:
            attempts.append(Attempt(config.name, result.status.name, result.planner_ms,
                                    detail=_why(result), **mem))
            return None
        # (unchecked, the caller checks it: check_result, on the same view)
        view = _checked_view(current) if check else current
        verdict = (check_plan(view, result.actions, use_val=use_val, domain_path=domain_path)
                   if check else None)
        cost = plan_cost(current, result.actions, domain_path=domain_path)
        if verdict is None or verdict.ok:
            attempts.append(Attempt(config.name, result.status.name, result.planner_ms, cost,
                                    result.first_plan_ms, result.plans_found,
                                    f"stopped at {result.stopped}" if result.stopped else "",
                                    **mem))
            return current, list(result.actions), result.first_plan_ms, rung_start, view
        attempts.append(Attempt(config.name, "INVALID", result.planner_ms, cost,
                                result.first_plan_ms, result.plans_found, verdict.reason, **mem))
        if not verdict.overfilled:
            return None
        current = recount(current, verdict.overfilled)
    return None


def _call(
    problem: MappedProblem,
    config: PlannerConfig,
    timeout_s: float,
    improve_s: float | None,
    domain_path: Path | str,
    use_worker: bool | None = None,
    bound: int | None = None,
    cancel: Callable[[], bool] | None = None,
) -> PlanResult:
    try:
        return fast_downward.plan(
            domain_path,
            problem.text,
            timeout_s=timeout_s,
            alias=config.alias or "lama-first",
            search=config.search,
            translate_options=config.translate_options,
            driver=config.driver,
            improve_s=improve_s if config.anytime else None,
            use_worker=use_worker,
            bound=bound if config.anytime else None,
            cancel=cancel,
            first_plan_s=config.first_plan_s,
        )
    except OSError as err:  # the driver could not be started
        return PlanResult(PlanStatus.CRASHED, stdout_tail=f"{err}")


def _why(result: PlanResult) -> str:
    if result.status is PlanStatus.TIMEOUT and result.stopped == "first_plan_s":
        return "no first plan in its time"
    if result.status is PlanStatus.TIMEOUT:
        return "deadline passed"
    tail = [line for line in result.stdout_tail.strip().splitlines() if line.strip()]
    code = f"exit code {result.exit_code}" if result.exit_code is not None else "killed"
    return f"{code}; {tail[-1][:160]}" if tail else code
