"""Is a plan safe to execute? Checked against the mapped problem before the
executive inserts it, with the domain's own formulas (planning.evaluator):

- every step is applicable where it comes (preconditions, derived predicates);
- no fixture ever holds more than its capacity, the uncapped ones included
  (the domain counts only the fixtures a cleanup may fill, see the mapper);
- the state after the last step meets every goal atom (planning.safety);
- optionally, VAL's `Validate` agrees (an independent implementation).

`plan_cost` prices a plan with the domain's action costs and the problem's
cost table, so a plan from any source (planner, safe stop, a test) has a cost.
"""

from __future__ import annotations

import itertools
import os
import threading
from collections import OrderedDict
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

from planning.domain import DOMAIN_PATH
from planning.errors import PlanExecutionError, ToolNotInstalled
from planning.evaluator import evaluator
from planning.mapper import direct_contents, trimmed_levels
from planning.plan import PlanAction
from planning.problem import Atom, MappedProblem
from planning.safety import unmet


class PlanCheck(tuple):
    """`ok, reason = check_plan(...)`: a pair; `.overfilled` names the fixtures a plan
    overfills (for the ladder, which then gives them slots)."""

    def __new__(cls, ok: bool, reason: str, overfilled: tuple[str, ...] = ()) -> PlanCheck:
        made = super().__new__(cls, (ok, reason))
        made.overfilled = overfilled
        return made

    @property
    def ok(self) -> bool:
        return bool(self[0])

    @property
    def reason(self) -> str:
        return str(self[1])


def plan_cost(
    problem: MappedProblem,
    actions: Iterable[PlanAction],
    *,
    domain_path: Path | str = DOMAIN_PATH,
) -> int:
    """The plan's total cost under the domain's action costs (unit cost for a
    domain without costs). Raises ValueError for an action the domain lacks."""
    ev = evaluator(domain_path)
    return sum(ev.action_cost(a.name, tuple(a.args), problem.functions) for a in actions)


# The last few replays: check_plan, plan_cost's callers, explain and
# placement_notes replay the same plan on the same (frozen) problem one after
# the other. Keyed by the problem's identity (the entry holds the problem, so
# its id cannot be reused while cached), the actions and the domain.
_TRACES: OrderedDict[tuple[int, tuple[PlanAction, ...], str], tuple[MappedProblem,
                                                                   list[frozenset[Atom]]]]
_TRACES = OrderedDict()
_TRACES_LOCK = threading.Lock()
_TRACES_MAX = 8


def states(
    problem: MappedProblem,
    actions: Sequence[PlanAction],
    *,
    domain_path: Path | str = DOMAIN_PATH,
) -> list[frozenset[Atom]]:
    """The basic facts before the first step and after each step (len(actions) + 1
    states). Raises PlanExecutionError at the first inapplicable step."""
    key = (id(problem), tuple(actions), f"{domain_path}@{os.stat(domain_path).st_mtime_ns}")
    with _TRACES_LOCK:
        hit = _TRACES.get(key)
        if hit is not None and hit[0] is problem:
            _TRACES.move_to_end(key)
            return list(hit[1])
    out = _replay(problem, key[1], domain_path)
    with _TRACES_LOCK:
        _TRACES[key] = (problem, out)
        while len(_TRACES) > _TRACES_MAX:
            _TRACES.popitem(last=False)
    return list(out)


def forget(problem: MappedProblem) -> None:
    """Drop the cached replays of `problem` (a batch's, once the next batch has its
    state: at 400 items each holds ~30 states of the whole kitchen)."""
    with _TRACES_LOCK:
        for key in [k for k, (p, _) in _TRACES.items() if p is problem]:
            del _TRACES[key]


def _replay(
    problem: MappedProblem, actions: Sequence[PlanAction], domain_path: Path | str
) -> list[frozenset[Atom]]:
    ev = evaluator(domain_path)
    state = ev.basic_facts(problem.init)
    hidden = problem.hidden
    if hidden and not any(x in hidden for a in actions for x in a.args):
        return _replay_shown(problem, actions, state, ev)
    return _states_of(ev, actions, state, problem.objects)


def _replay_shown(problem: MappedProblem, actions: Sequence[PlanAction],
                  state: frozenset[Atom], ev) -> list[frozenset[Atom]]:
    """The replay of a plan that names no hidden object, on the shown objects only.

    Exact, not an estimate: the mapper hides items no plan can touch and
    fixtures no plan needs (planning.mapper.needed_fixtures), so every
    precondition and conditional effect of an action over shown objects
    (reachable, within-reach, near, placeable, acceptable, room, slots)
    depends on shown objects alone, and no action changes a fact that names a
    hidden one. Each state is the shown replay plus the unchanged facts about
    the hidden objects, so overfill counts and the final safety verdict are
    the whole world's. At 400 items this is ~10x faster than closing every
    derived predicate of the whole kitchen after each step."""
    levels, stand_ins = trimmed_levels(problem.objects, state, problem.hidden)
    hidden = problem.hidden | levels

    def names_hidden(atom: Atom) -> bool:
        return any(x in hidden for x in atom[1:])

    fixed = frozenset(a for a in state if names_hidden(a))
    shown = (state - fixed) | stand_ins
    objects = {o: t for o, t in problem.objects.items() if o not in hidden}
    return [state] + [(shown_state - stand_ins) | fixed
                      for shown_state in _states_of(ev, actions, shown, objects)[1:]]


def _states_of(ev, actions: Sequence[PlanAction], state: frozenset[Atom],
               objects: Mapping[str, str]) -> list[frozenset[Atom]]:
    """`state`, then the state after each step, from evaluator.replay's changes on
    one index (apply indexed the whole state again at every step: 1.2 s of a
    400-item kitchen's 51 batch checks, measured)."""
    out = [state]
    steps = ((a.name, tuple(a.args)) for a in actions)
    try:
        for new, gone in ev.replay(steps, state, objects):
            state = (state - gone) | new
            out.append(state)
    except ValueError as err:  # (at the step after the last state)
        step = len(out)
        raise PlanExecutionError(step, str(actions[step - 1]), str(err)) from err
    return out


class _Fill:
    """What each capped fixture holds directly, step by step (from what the steps
    change, not a recount), and the first step at which one held more than its
    capacity and more than at the start (a fixture found overfull may stay so,
    but nothing more goes in)."""

    def __init__(self, problem: MappedProblem, start: Iterable[Atom]) -> None:
        self.capacity = {f: problem.capacity[f] for f in problem.roles if f in problem.capacity}
        self.start = direct_contents(list(self.capacity), start)
        self.counts = dict(self.start)
        self.found: dict[str, str] = {}

    def step(self, step: int, gone: Iterable[Atom], new: Iterable[Atom]) -> None:
        changed: set[str] = set()
        for atoms, delta in ((gone, -1), (new, 1)):
            for a in atoms:
                if a[0] == "at" and a[2] in self.counts:
                    self.counts[a[2]] += delta
                    changed.add(a[2])
        for f in self.capacity:
            if f in changed and f not in self.found and (
                    self.counts[f] > max(self.capacity[f], self.start[f])):
                self.found[f] = (f"{f} holds {self.counts[f]} (capacity {self.capacity[f]}) "
                                 f"after step {step}")


def overfilled(problem: MappedProblem, trace: Sequence[frozenset[Atom]]) -> dict[str, str]:
    """Fixtures whose direct contents exceed their capacity at some state of
    `trace` (and more than they held at the start), with the first such step."""
    if not trace:
        return {}
    fill = _Fill(problem, trace[0])
    for step, (before, after) in enumerate(itertools.pairwise(trace), start=1):
        fill.step(step, before - after, after - before)
    return fill.found


def _verdict(problem: MappedProblem, actions: Sequence[PlanAction], final: Iterable[Atom],
             over: dict[str, str], domain_path: Path | str,
             val: Callable[[], PlanCheck | None] | None = None) -> PlanCheck:
    """The verdict once the plan was replayed: overfilled, unsafe at the end, what
    `val` says (None: nothing against it), or ok with its cost."""
    if over:
        return PlanCheck(False, "overfills " + "; ".join(over.values()), tuple(sorted(over)))
    left = unmet(problem, frozenset(final), domain_path=domain_path)
    if left:
        return PlanCheck(False, "unsafe after the plan: " + "; ".join(v.message for v in left))
    rejected = val() if val is not None else None
    if rejected is not None:
        return rejected
    cost = plan_cost(problem, actions, domain_path=domain_path)
    return PlanCheck(True, f"ok: {len(actions)} actions, cost {cost}")


def verify_plan(
    problem: MappedProblem,
    actions: Sequence[PlanAction],
    *,
    domain_path: Path | str = DOMAIN_PATH,
) -> PlanCheck:
    """check_plan's verdict without VAL (applicable step by step, no fixture
    filled past its capacity, safe at the end) from a replay over the whole
    world that keeps one state, not every state (evaluator.replay): the
    independent check of a joined plan of 1400 steps over 400 items, which
    check_plan's trace held in 2.8 GB for minutes (measured)."""
    actions = list(actions)
    ev = evaluator(domain_path)
    state = {a for a in problem.init if a[0] not in ev.derived_predicates}
    fill = _Fill(problem, state)
    steps = ((a.name, tuple(a.args)) for a in actions)
    step = 0
    try:
        for step, (new, gone) in enumerate(ev.replay(steps, state, problem.objects), start=1):
            fill.step(step, gone, new)
            state -= gone
            state |= new
    except ValueError as err:
        failing = PlanExecutionError(step + 1, str(actions[step]), str(err))
        return PlanCheck(False, f"not applicable: {failing}")
    return _verdict(problem, actions, state, fill.found, domain_path)


def check_plan(
    problem: MappedProblem,
    actions: Sequence[PlanAction],
    *,
    use_val: bool | None = False,
    domain_path: Path | str = DOMAIN_PATH,
) -> PlanCheck:
    """(ok, reason): whether `actions` may be executed from the problem's state.

    `use_val`: True runs VAL too (ToolNotInstalled when it is missing); None
    runs it when installed; False (the default, fast) does not.
    """
    actions = list(actions)
    try:
        trace = states(problem, actions, domain_path=domain_path)
    except PlanExecutionError as err:
        return PlanCheck(False, f"not applicable: {err}")

    def val() -> PlanCheck | None:
        if use_val is False:
            return None
        from planning.val import validate

        try:
            result = validate(domain_path, problem.text, actions)
        except ToolNotInstalled:
            if use_val:
                raise
            return None
        if not result.ok:
            return PlanCheck(False, f"VAL rejects the plan: {result.advice or 'invalid'}")
        return None

    return _verdict(problem, actions, trace[-1], overfilled(problem, trace), domain_path, val)
