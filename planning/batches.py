"""Large cleanups planned in batches: a few items at a time, from the state the
previous batch leaves, so that planning grows with the number of batches,
not with the product of everything that is out.

One problem over every out-of-place item of a large kitchen is beyond Fast
Downward's time budget here: 100 items in scope do not plan within 20 s
(translation grows with items x places, the search with the plan length, and
every state evaluates the axioms of every item). Each batch is an ordinary
cleanup problem of at most `BATCH_ITEMS` items, pruned like any other
(planning.mapper.hidden_objects) and planned and checked on the ladder (planning.ladder);
the next batch starts from the state the checked plan leaves. No item batch
asks for the doors and devices, so an open fridge stays open between
batches that fill it; the doors and devices come last, a few at a time.
Batches are ordered by walking: held items first, then the items of the
nearest fixture, and so on from there.

Each batch after the first is planned while the one before it is checked and
handed over: from the state its plan leaves (the replay comes before the
verdict), on a helper thread whose planner call is another process's work. A
plan that then fails its check is planned again with the ladder's own check
(slots for what it overfilled, the next configuration), and the batch planned
from it is stopped and planned again from the state the new plan leaves.

The joined plan is as checked as a single one, without replaying it again:
each batch's plan is checked (planning.check) from the whole world's state
the previous batch left, with fewer items in scope (which only removes
picks) and an overfill limit no looser than the whole plan's; what is left
to judge is the final state, against every goal. A later batch can undo
an earlier batch's "put away" (freeing room at a better place makes an item
on the counter misplaced); the items left unsafe go into one more batch.
"""

from __future__ import annotations

import contextlib
import itertools
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

from planning.check import PlanCheck, forget, plan_cost, states
from planning.domain import (
    DOMAIN_PATH,
    HANDS_EMPTY,
    LEVEL_PREFIX,
    LEVEL_TYPE,
    level_name,
    level_number,
)
from planning.errors import PlanExecutionError
from planning.evaluator import evaluator
from planning.explain import explain, placement_notes
from planning.fact_index import index_of
from planning.goals import unmet_goals
from planning.ladder import (
    DOOR_LADDER,
    Attempt,
    CleanupPlan,
    PlannerConfig,
    check_result,
    own_facts,
    plan_problem,
)
from planning.mapper import (
    SLOT_PREDICATES,
    counted_fixtures,
    direct_contents,
    domain_name_of,
    hidden_objects,
    recount,
    with_text,
)
from planning.plan import PlanAction
from planning.problem import RANK_PREDICATES, Atom, MappedProblem
from planning.safety import unmet
from planning.undone import ChangeLog

BATCH_ITEMS = 8  # items per batch (measured: 6-10 plan fastest per item)
BATCH_ABOVE = 12  # a scope of more items than this is planned in batches
# The first batch is smaller: the robot waits for it and for nothing after it (the
# later batches are planned while it works), and a batch's planner call grows
# with its items.
FIRST_BATCH_ITEMS = 3
_HOLDING = ("holding-left", "holding-right")
CANCELLED = "cancelled"  # the note's start when `cancelled` stopped the batches

# Told each batch's checked actions as soon as they are (a streaming caller runs
# them while the next batches are planned from the state they leave).
OnBatch = Callable[[list[PlanAction]], None]


def pending_items(problem: MappedProblem, domain_path: Path | str = DOMAIN_PATH,
                  unmet_atoms: Sequence[Atom] | None = None) -> set[str]:
    """The scope's items a plan has to move: not safe where they are, or held, and
    the scope's vessels they are in. `unmet_atoms`: the problem's goal atoms that do
    not hold (planning.goals.unmet_goals), when the caller has them already."""
    scope = set(problem.scope)
    if unmet_atoms is None:
        unmet_atoms = unmet_goals(problem, domain_path=domain_path)
    unsafe = {a[1] for a in unmet_atoms if len(a) > 1 and a[1] in scope}
    facts = index_of(problem.init)
    pending = unsafe | {a[1] for a in facts.of(*_HOLDING) if a[1] in scope}
    parent = {a[1]: a[2] for a in facts.of("at")}
    for x in list(pending):  # a vessel holding one stays with it (they may move together)
        at = parent.get(x)
        while at in scope and at not in pending:
            pending.add(at)
            at = parent.get(at)
    return pending


def split_scope(problem: MappedProblem, size: int = BATCH_ITEMS,
                items: set[str] | None = None, first: int | None = None) -> list[list[str]]:
    """The problem's scope (or `items` of it) in batches of about `size` items (the
    first of about `first`, default `size`): an item and what is inside it stay
    together (they move together), held items come first, then fixture by
    fixture, each time the nearest one not yet taken."""
    if size < 1 or (first is not None and first < 1):
        raise ValueError(f"batch size must be at least 1, got {min(size, first or size)}")
    scope = set(problem.scope) if items is None else set(items)
    facts = index_of(problem.init)
    parent = {a[1]: a[2] for a in facts.of("at")}
    held = {a[1] for a in facts.of(*_HOLDING)}
    fixtures = set(problem.roles)
    near = {a[1]: a[2] for a in facts.of("dropped-near")}
    robot = next((a[1] for a in facts.of("robot-at")), None)

    def root(x: str) -> str:
        seen = {x}
        while parent.get(x) in scope and parent[x] not in seen:
            x = parent[x]
            seen.add(x)
        return x

    def home(x: str) -> str | None:
        at, seen = parent.get(x), {x}
        while at is not None and at not in fixtures and at in parent and at not in seen:
            seen.add(at)
            x, at = at, parent.get(at)
        if at in fixtures:
            return at
        return near.get(x, robot)

    units: dict[str, list[str]] = {}
    for x in sorted(scope):
        units.setdefault(root(x), []).append(x)
    held_units = [u for u in sorted(units) if u in held or any(x in held for x in units[u])]
    by_home: dict[str | None, list[str]] = {}
    for u in sorted(units):
        if u not in held_units:
            by_home.setdefault(home(u), []).append(u)
    order = list(held_units)
    at = robot
    while by_home:
        nxt = min(by_home, key=lambda f: (_walk(problem, at, f), f or ""))
        order += by_home.pop(nxt)
        at = nxt if nxt is not None else at
    batches: list[list[str]] = []
    current: list[str] = []
    for i, u in enumerate(order):
        must_join = u in held_units and i > 0 and current  # held items all in the first batch
        limit = size if batches or first is None else first
        if current and len(current) + len(units[u]) > limit and not must_join:
            batches.append(current)
            current = []
        current += units[u]
    if current:
        batches.append(current)
    return batches


def _walk(problem: MappedProblem, a: str | None, b: str | None) -> int:
    if a is None or b is None or a == b:
        return 0
    return problem.functions.get(("travel-cost", a, b), 0)


def batch_problem(problem: MappedProblem, state: frozenset[Atom], batch: Sequence[str],
                  *, last: bool = False, doors: Sequence[str] | None = None,
                  index: int = 0,
                  ranks: Mapping[str, Sequence[Atom]] | None = None) -> MappedProblem:
    """The cleanup of `batch` from `state` (basic facts of the whole problem): only
    these items in scope and in the goal, with empty hands; the goals of the
    fixtures `doors` too (every door and device when `last`). Pruned like the
    mapper's problems; the fixtures asked for are kept. `ranks`: each item's rank
    facts, when `state` holds none (plan_in_batches keeps them apart: they never
    change, and they are 96% of a 400-item kitchen's facts)."""
    items = set(batch)
    # Ranks only for what this batch can move (the mapper's prune_ranks): the
    # other items' ranks feed only their own goals, which this batch leaves out.
    movable = items | {a[1] for a in state if a[0] in _HOLDING}
    if ranks is None:
        init = {a for a in state if a[0] != "in-scope"
                and not (a[0] in RANK_PREDICATES and a[1] not in movable)}
    else:
        init = {a for a in state if a[0] != "in-scope"}
        init.update(a for x in movable for a in ranks.get(x, ()))
    init |= {("in-scope", x) for x in items}
    # the slot levels are the state's: an earlier batch may have counted more places
    objects = {o: t for o, t in problem.objects.items() if t != LEVEL_TYPE}
    objects |= _levels_in(init)
    fixture_goals = [g for g in problem.goal if len(g) > 1 and g[1] in problem.roles]
    asked = set(problem.roles) if last else set(doors or ())
    goal = [g for g in problem.goal if len(g) > 1 and g[1] in items]
    goal += [g for g in fixture_goals if g[1] in asked]
    goal.append(HANDS_EMPTY)
    gone_items, gone_fixtures = hidden_objects(objects, init, items, problem.roles,
                                               problem.capacity, problem.functions,
                                               fixture_goals=last)
    hidden = gone_items | (gone_fixtures - asked)
    # The batch's own facts only (planning.ladder.own_facts): its replay, check and
    # goals then read a batch, not the whole kitchen; the text is the same (it
    # never showed the facts left out).
    init = set(own_facts(frozenset(init), hidden, problem.roles))
    # (its text is written once, at the end: the planner's view of its slots)
    sub = replace(problem, text="", objects=objects, init=frozenset(init), goal=goal,
                  scope=sorted(items), name=f"{problem.name}-batch{index + 1}",
                  hidden=frozenset(hidden), notes=[])
    # Slots for the places this batch may fill, judged from where things are now
    # (the whole problem's estimate left a drawer uncapped that batches then
    # overfilled: a second planner call each time).
    shown = set(problem.roles) - hidden
    direct = direct_contents(shown, init)
    could_come: dict[str, int] = dict.fromkeys(shown, 0)
    for a in init:
        if a[0] in RANK_PREDICATES and a[1] in movable and a[2] in could_come:
            could_come[a[2]] += 1
    tight = {f for f in shown
             if could_come[f] and direct[f] + could_come[f] > problem.capacity.get(f, 0)}
    tight -= counted_fixtures(sub)
    if tight:
        sub = recount(sub, tight, render=False)
    return _planner_text(sub, domain_name_of(problem), shown, direct, could_come)


def _planner_text(sub: MappedProblem, domain_name: str, shown: set[str],
                  direct: Mapping[str, int], could_come: Mapping[str, int]) -> MappedProblem:
    """`sub` with its text, in which the counted fixtures this batch cannot fill
    (room left even if everything that may come does) are uncapped, and the
    others count from the lowest their count can reach (`_rebased_slots`).

    Every put and pick grounds one conditional effect per slot level, and a
    20-slot counter gave every batch 20 levels (a third of its translation,
    measured). For such a fixture (room ...) holds all through the batch
    either way, so the planner's view is exact; the slot facts stay in the
    problem's own facts, which the plan's check replays and the next batch
    starts from."""
    caps = sub.capacity
    roomy = {f for f in counted_fixtures(sub) & shown
             if direct[f] + could_come.get(f, 0) < caps.get(f, 0)}
    init = [a for a in sub.init
            if not (a[0] in ("filled", "cap-level") and a[1] in roomy)]
    init += [("uncapped", f) for f in sorted(roomy)]
    return with_text(sub, _rebased_slots(init, set(sub.scope)), domain_name)


def _rebased_slots(init: list[Atom], scope: set[str]) -> list[Atom]:
    """`init` with each counted fixture's slots counted from the lowest count the
    batch can leave it at: its count less the in-scope things resting in it
    (only those can be picked from it, and what is put in can be taken out
    again no lower than that). The slots below are filled all through the
    batch, so the planner's view is exact with them left out: a fridge 7 of 8
    full, with nothing of the batch in it, shows one free slot and its puts
    ground two levels, not eight (translation 210 -> 140 ms on such a batch,
    measured). The level objects above the highest slot shown are trimmed when
    the text is written (planning.mapper.trimmed_levels)."""
    filled: dict[str, int] = {}
    takeable: dict[str, int] = {}
    for a in init:
        if a[0] == "filled":
            filled[a[1]] = filled.get(a[1], 0) + 1
        elif a[0] == "at" and a[1] in scope:
            takeable[a[2]] = takeable.get(a[2], 0) + 1
    base = {f: n - takeable.get(f, 0) for f, n in filled.items() if n > takeable.get(f, 0)}
    if not base:
        return init
    out: list[Atom] = []
    for a in init:
        if a[0] in ("filled", "cap-level") and a[1] in base:
            level = level_number(a[2]) - base[a[1]]
            if level < 1:
                continue  # a slot filled all through the batch
            a = (a[0], a[1], level_name(level))
        out.append(a)
    return out


def doors_to_close(problem: MappedProblem, state: frozenset[Atom] | None = None) -> set[str]:
    """The doors and devices the goal asks about that are open or on in `state`
    (default: the problem's init)."""
    facts = problem.init if state is None else state
    opened = {a[1] for a in facts if a[0] in ("opened", "ajar", "turned-on")}
    return {g[1] for g in problem.goal if len(g) > 1 and g[1] in opened}


def door_batches(problem: MappedProblem, state: frozenset[Atom],
                 size: int = BATCH_ITEMS) -> list[list[str]]:
    """The doors and devices left to close or switch off in `state`, in batches
    of `size` along a nearest-first walk from where the robot stands."""
    wanted = doors_to_close(problem, state)
    at = next((a[1] for a in state if a[0] == "robot-at"), None)
    order: list[str] = []
    while wanted:
        nxt = min(wanted, key=lambda f: (_walk(problem, at, f), f))
        order.append(nxt)
        wanted.discard(nxt)
        at = nxt
    return [order[i:i + size] for i in range(0, len(order), size)]


def first_pending(problem: MappedProblem, size: int = FIRST_BATCH_ITEMS,
                  domain_path: Path | str = DOMAIN_PATH) -> tuple[list[str], bool]:
    """The first batch's items, found without judging the whole kitchen: the
    scope's units in split_scope's order (held ones first, then fixture by
    fixture from where the robot stands), judged a few at a time on their own
    goals, until about `size` items are still to move; and whether any unit
    was left unjudged. Judging 400 items took 0.6 s alone and over a second
    beside the ticking simulation (measured), all before the robot's first
    motion; a few units' goals read only their own facts (planning.goals)."""
    units = split_scope(problem, 1)
    chosen: list[str] = []
    i, chunk = 0, 4
    while i < len(units) and len(chosen) < size:
        group = units[i:i + chunk]
        i += len(group)
        named = {x for unit in group for x in unit}
        goal = [g for g in problem.goal if len(g) > 1 and g[1] in named]
        unmet_atoms = unmet_goals(replace(problem, goal=goal), domain_path=domain_path)
        pending = pending_items(problem, domain_path, unmet_atoms)
        for unit in group:
            if len(chosen) >= size:
                return chosen, True
            chosen += [x for x in unit if x in pending]
        chunk *= 2  # a kitchen mostly in order is judged in a few calls, not one per unit
    return chosen, i < len(units)


def plan_in_batches(
    problem: MappedProblem,
    deadline_s: float,
    *,
    batch_items: int = BATCH_ITEMS,
    improve_s: float | None = None,
    configs: Sequence[PlannerConfig] | None = None,
    evidence: Mapping[str, str] | None = None,
    domain_path: Path | str = DOMAIN_PATH,
    use_val: bool = False,
    use_worker: bool | None = None,
    items: set[str] | None = None,
    first: Sequence[str] | None = None,
    on_batch: OnBatch | None = None,
    cancelled: Callable[[], bool] | None = None,
) -> CleanupPlan:
    """The cleanup of a large scope, planned batch by batch within
    `deadline_s` (wall, all batches): the items, then one more batch for any a
    later batch made misplaced, then the doors and devices (also in batches:
    one problem closing 45 doors took 3 s, eight at a time 0.1 s each).
    `improve_s` improves the plan only when the scope is one batch: the robot
    waits for each batch in turn, and a batch's first plan already reads the
    walks (planning.ladder's `costed`), a door batch's is the cheapest there is
    (`optimal`). Improving a 100-item kitchen's 14 batches for 0.2 s in all
    lowered its cost by 1.2% (4,551 -> 4,497) and took 0.3 s more (measured).
    `items`: the scope's
    items to plan for (default: all; `pending_items` leaves out the safe ones,
    which the final check still judges). `first`: the first batch, chosen by
    `first_pending` before the kitchen was judged as a whole; the other items
    still to move are found from the state it leaves (the robot starts on it
    without waiting for that judgement). `on_batch` gets each batch's checked
    actions at once; `cancelled` is asked before each batch and while one is
    planned (True: stop, unsolved; the planner call in hand is stopped at once)."""
    start = time.perf_counter()
    doors_planned = False
    every = [g[1] for g in problem.goal if len(g) > 1 and g[1] in problem.roles]
    later = first is not None  # the batches after the first are still to be found
    ev = evaluator(domain_path)
    state = ev.basic_facts(problem.init)
    # The rank facts never change: the state that batches carry forward holds the
    # rest (judging the whole kitchen gets both back), so that a batch's passes
    # over it read 1,400 facts, not 34,000, at 400 items (measured).
    static = frozenset(a for a in state if a[0] in RANK_PREDICATES)
    ranks: dict[str, list[Atom]] = {}
    for a in static:
        ranks.setdefault(a[1], []).append(a)
    state = state - static
    # (when each object's facts changed: which items a later batch may have undone)
    log = ChangeLog(ranks, set(problem.roles) | {o for o, t in problem.objects.items()
                                                 if t == "floor"})
    jobs: list[tuple[list[str], list[str]]]
    if first is not None:
        jobs = [(list(first), [])]
    else:
        jobs = [(b, []) for b in split_scope(problem, batch_items, items,
                                             first=min(batch_items, FIRST_BATCH_ITEMS))]
        if len(jobs) <= 1 and len(doors_to_close(problem)) <= batch_items:
            # one batch: it closes the doors too, no door batches
            jobs = [(jobs[0][0] if jobs else [], every)]
            doors_planned = True
        elif not jobs:  # only doors and devices, more than a batch of them
            jobs = [([], chunk) for chunk in door_batches(problem, state, batch_items)]
            doors_planned = True
    actions: list[PlanAction] = []
    trace = [frozenset(_rests(state))]
    attempts = []
    notes = list(problem.notes)
    first_ms: float | None = None
    # the scope is one batch that closes the doors too (with `first`, more batches
    # follow: it is given when items were left unjudged)
    one_batch = not later and len(jobs) == 1 and doors_planned
    repaired = False
    k = 0

    def failed(why: str) -> CleanupPlan:
        notes.append(why)
        return CleanupPlan(False, [], None, None, problem, attempts, notes,
                           total_ms=(time.perf_counter() - start) * 1000)

    def plan_batch(at: int, sub: MappedProblem, left: float, check: bool,
                   stop: Callable[[], bool] | None) -> CleanupPlan:
        batch, _ = jobs[at]
        ladder = configs
        if ladder is None and not batch:  # only doors and devices: their best order at once
            ladder = DOOR_LADDER
        return plan_problem(sub, left, improve_s=improve_s if one_batch and at == 0 else 0.0,
                            configs=ladder, domain_path=domain_path, use_worker=use_worker,
                            explain_plan=False, cancel=stop, check=check)

    # The next batch, planned (unchecked) while this one is checked and handed over:
    # (its index, its problem, the planning, and what stops it).
    ahead: tuple[int, MappedProblem, Future[CleanupPlan], threading.Event] | None = None
    helper = ThreadPoolExecutor(max_workers=1, thread_name_prefix="batch-ahead")

    def drop_ahead() -> None:
        nonlocal ahead
        if ahead is not None:
            ahead[3].set()
            with contextlib.suppress(Exception):
                ahead[2].result()
            ahead = None

    def left_by(batch_trace: Sequence[frozenset[Atom]], sub: MappedProblem) -> frozenset[Atom]:
        """The state a batch's plan leaves: the facts the batch left out, as they
        were, and the batch's own as it left them (every slot fact was the batch's:
        a recount restates them all)."""
        rest = frozenset(a for a in state - sub.init
                         if a[0] != "in-scope" and a[0] not in SLOT_PREDICATES)
        return frozenset(a for a in batch_trace[-1] if a[0] not in RANK_PREDICATES) | rest

    def tag(done: Iterable[Attempt]) -> list[Attempt]:
        return [replace(a, config=f"{a.config} [batch {k + 1}/{len(jobs)}]") for a in done]

    def plan_next(result: CleanupPlan, sub: MappedProblem) -> list[frozenset[Atom]]:
        """The replay of batch k's (unchecked) plan, the next batch planned from the
        state it leaves on the helper while batch k is checked ([] when the plan
        does not replay: the check says why)."""
        nonlocal ahead
        try:
            trace = states(result.problem, result.actions, domain_path=domain_path)
        except PlanExecutionError:
            return []
        nxt, stop = k + 1, threading.Event()

        def stopped() -> bool:
            return stop.is_set() or (cancelled is not None and cancelled())

        nxt_sub = batch_problem(problem, left_by(trace, sub), jobs[nxt][0],
                                doors=jobs[nxt][1], index=nxt, ranks=ranks)
        left = deadline_s - (time.perf_counter() - start)
        ahead = (nxt, nxt_sub, helper.submit(plan_batch, nxt, nxt_sub, left, False, stopped),
                 stop)
        return trace

    try:
        while k < len(jobs):
            batch, doors = jobs[k]
            if cancelled is not None and cancelled():
                return failed(f"{CANCELLED} before batch {k + 1} of {len(jobs)}")
            left = deadline_s - (time.perf_counter() - start)
            if left <= 0:
                return failed(f"batch {k + 1} of {len(jobs)}: the deadline has passed")
            if ahead is not None and ahead[0] == k:
                sub, result = ahead[1], ahead[2].result()
                ahead = None
            else:
                drop_ahead()
                sub = batch_problem(problem, state, batch, doors=doors, index=k, ranks=ranks)
                result = plan_batch(k, sub, left, False, cancelled)
            batch_trace: list[frozenset[Atom]] | None = None
            if result.solved:
                if k + 1 < len(jobs) and not later:
                    batch_trace = plan_next(result, sub)
                verdict = check_result(result, domain_path=domain_path)
                if not verdict.ok:
                    # planned again with the check, as one problem is (slots for what
                    # it overfilled, the next configuration)
                    drop_ahead()
                    batch_trace = None
                    *kept, bad = result.attempts
                    rejected = [*kept, replace(bad, status="INVALID", detail=verdict.reason)]
                    left = deadline_s - (time.perf_counter() - start)
                    again = plan_batch(k, sub, left, True, cancelled) if left > 0 else None
                    if again is None:
                        attempts.extend(tag(rejected))
                        return failed(f"batch {k + 1} of {len(jobs)}: the deadline has passed")
                    result = replace(again, attempts=rejected + again.attempts)
            attempts.extend(tag(result.attempts))
            if not result.solved and cancelled is not None and cancelled():
                return failed(f"{CANCELLED} while planning batch {k + 1} of {len(jobs)}")
            if not result.solved:
                what = f"{len(batch)} items" if batch else f"doors {', '.join(doors)}"
                return failed(f"batch {k + 1} of {len(jobs)} ({what}) found no plan")
            if first_ms is None:
                first_ms = (time.perf_counter() - start) * 1000
            if on_batch is not None and result.actions:
                on_batch(list(result.actions))  # (checked: the robot may start on it now)
            if not batch_trace:  # (checked, so it replays)
                batch_trace = states(result.problem, result.actions, domain_path=domain_path)
            forget(result.problem)
            forget(sub)
            for was, then in itertools.pairwise(batch_trace):
                # only where things rest, step by step (what explanations read): a
                # joined trace of whole states held 0.5 GB at 400 items
                trace.append((trace[-1] - _rests(was - then)) | _rests(then - was))
            before = state
            state = left_by(batch_trace, sub)
            actions += result.actions
            k += 1
            log.record(before, state, k)
            log.known_safe(batch, k)
            if later:
                later = False
                after = replace(problem, init=state | static)
                pending = pending_items(after, domain_path,
                                        unmet_goals(problem, after.init, domain_path=domain_path))
                log.known_safe(set(problem.scope) - pending, k)
                more = split_scope(after, batch_items, pending)
                jobs += [(b, []) for b in more]
            if k == len(jobs) and not repaired:
                repaired = True
                scope = set(problem.scope)
                suspects = log.suspects(scope, state)
                judged = replace(problem, goal=[g for g in problem.goal
                                                if len(g) > 1 and g[1] in suspects])
                undone = sorted({a[1] for a in unmet_goals(judged, state | static,
                                                           domain_path=domain_path)
                                 if len(a) > 1 and a[1] in scope})
                if undone:
                    notes.append(f"{len(undone)} item(s) a later batch made misplaced: "
                                 "one more batch")
                    # (it may open a door: it closes them itself when no door batches follow)
                    jobs.append((undone, every if doors_planned else []))
            if k == len(jobs) and not doors_planned:
                doors_planned = True
                jobs += [([], chunk) for chunk in door_batches(problem, state, batch_items)]
    finally:  # (a batch planned ahead is not left running)
        drop_ahead()
        helper.shutdown(wait=True)
    # judged with the state's slot levels (a batch may have counted more places)
    judged = replace(problem, objects={**problem.objects, **_levels_in(state)})
    verdict = _final_verdict(judged, actions, state | static, use_val, domain_path)
    if not verdict.ok:
        return failed(f"the joined plan of {len(jobs)} batches fails the check: "
                      f"{verdict.reason}")
    moved = {x for batch, _ in jobs for x in batch}
    if len(moved) < len(problem.scope):
        notes.append(f"{len(problem.scope) - len(moved)} item(s) already safe left where "
                     "they are")
    plural = "batch" if len(jobs) == 1 else "batches"
    notes.append(f"planned in {len(jobs)} {plural} of at most {batch_items} items or doors")
    # (the trace is where things rest: all explanations read from it)
    notes += placement_notes(problem, actions, domain_path=domain_path, trace=trace)
    return CleanupPlan(
        solved=True,
        actions=actions,
        cost=plan_cost(problem, actions, domain_path=domain_path),
        config=f"batches of {batch_items}",
        problem=problem,
        attempts=attempts,
        notes=notes,
        explanation=explain(problem, actions, evidence, domain_path=domain_path, trace=trace),
        total_ms=(time.perf_counter() - start) * 1000,
        first_plan_ms=first_ms,
    )


def _levels_in(facts: Iterable[Atom]) -> dict[str, str]:
    """The count objects the slot facts of `facts` name, as problem objects."""
    return {x: LEVEL_TYPE for a in facts if a[0] in SLOT_PREDICATES for x in a[1:]
            if x.startswith(LEVEL_PREFIX)}


def _rests(facts: frozenset[Atom]) -> frozenset[Atom]:
    return frozenset(a for a in facts if a[0] == "at")


def _final_verdict(problem: MappedProblem, actions: Sequence[PlanAction],
                   final: frozenset[Atom], use_val: bool, domain_path: Path | str) -> PlanCheck:
    """The joined plan's check, given that each batch's plan passed its own (see the
    top): the final state against every goal, and VAL on the whole when asked."""
    if unmet_goals(problem, final, domain_path=domain_path):
        left = unmet(problem, final, domain_path=domain_path)  # (the words: only now)
        return PlanCheck(False, "unsafe after the plan: " + "; ".join(v.message for v in left))
    if use_val:
        from planning.val import validate

        result = validate(domain_path, problem.text, actions)
        if not result.ok:
            return PlanCheck(False, f"VAL rejects the plan: {result.advice or 'invalid'}")
    return PlanCheck(True, f"ok: {len(actions)} actions")
