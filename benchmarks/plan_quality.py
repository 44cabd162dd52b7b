"""Plan quality: how good are the cleanup plans, and what does the cost model change?

    python benchmarks/plan_quality.py [--max-items 8] [--seeds 3] [--large 25 50]
                                      [--large-seeds 1] [--optimal-timeout 60]

For generated kitchens of 2..8 items (benchmarks/generated_scenes.py), and of
the `--large` sizes (25 and 50 items: planned in batches, planning.batches),
every item in scope, each problem is planned four ways and every plan is
priced with the same cost model (the domain's: walking distances plus a cost
per manipulation):

- `paper`: the paper's domain (pddl/kitchen_paper.pddl: any storage will do,
  no capacity, no robot position, unit costs), LAMA-first; its plan is
  re-costed as the robot would carry it out (walking to each place in turn),
  and its end state judged by the new rules (`misplaced`: items not in the
  best place with room; `over`: fixtures over capacity);
- `first`: the new domain, LAMA-first (unit-cost search, the first plan);
- `costed`: planning.cleanup.plan_cleanup (weighted A* on the costs, improving
  for `--improve` seconds: by default the CLI's `run --improve`);
- `optimal`: SymK's `sym_bd()` (PyPI up-symk) when installed, else Fast
  Downward's `astar(blind())`, both optimal with axioms and conditional
  effects, within `--optimal-timeout`.

Prints a table and the mean ratios to the optimum, over the problems whose
optimum was found within `--optimal-timeout` (a large kitchen's optimum, if
any, is found by the same solvers on the whole problem; "-" where it was
not). No timing assertions: the ms columns are what this machine measured.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.generated_scenes import generated_scene
from executive.runner import RunOptions
from planning import fast_downward
from planning.check import check_plan, plan_cost
from planning.cleanup import plan_cleanup
from planning.domain import DOMAIN_PATH, PAPER_DOMAIN_PATH
from planning.mapper import (
    SLOT_PREDICATES,
    counted_fixtures,
    direct_contents,
    map_world,
    slot_facts,
)
from planning.plan import PlanAction
from planning.problem import Atom, MappedProblem, render_problem
from planning.safety import apply_plan, violations

_PAPER_FACTS = ("immobile", "opened", "turned-on", "at", "holding-left", "holding-right",
                "in-scope")
_HANDLING = {"open": 5, "close": 5, "turn-off": 3}
_PICK = _PUT = 4


def symk_driver() -> Path | None:
    spec = importlib.util.find_spec("up_symk")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(next(iter(spec.submodule_search_locations))) / "symk" / "fast-downward.py"
    return path if path.is_file() else None


def paper_problem(problem: MappedProblem) -> MappedProblem:
    """The same state and goals in the paper's domain (no roles, slots, costs, robot)."""
    init = frozenset(a for a in problem.init if a[0] in _PAPER_FACTS)
    objects = {n: t for n, t in problem.objects.items() if t != "level"}
    text = render_problem(objects, init, problem.goal, name=problem.name)
    return MappedProblem(text=text, objects=objects, init=init, goal=problem.goal,
                         scope=problem.scope, name=problem.name)


def _fixture_of(node: str, facts: frozenset[Atom], fixtures: set[str]) -> str | None:
    parent = {a[1]: a[2] for a in facts if a[0] == "at"}
    seen = set()
    while node not in fixtures:
        if node in seen or node not in parent:
            return None
        seen.add(node)
        node = parent[node]
    return node


def recost_paper_plan(problem: MappedProblem, paper: MappedProblem,
                      actions: list[PlanAction]) -> int:
    """What the paper's plan costs when the robot walks to each place it acts at."""
    fixtures = set(problem.roles)
    here = next(a[1] for a in problem.init if a[0] == "robot-at")
    state = frozenset(paper.init)
    total = 0

    def walk(to: str | None) -> int:
        nonlocal here
        if to is None or to == here:
            return 0
        cost = problem.functions[("travel-cost", here, to)]
        here = to
        return cost

    for action in actions:
        name, args = action.name, action.args
        if name == "move":
            total += walk(_fixture_of(args[1], state, fixtures)) + _PICK
            total += walk(_fixture_of(args[2], state, fixtures)) + _PUT
        elif name in ("put-left", "put-right"):
            total += walk(_fixture_of(args[1], state, fixtures)) + _PUT
        else:
            total += walk(args[0]) + _HANDLING[name]
        state = apply_plan(paper, [action], domain_path=PAPER_DOMAIN_PATH)
        paper = MappedProblem(text=paper.text, objects=paper.objects, init=state,
                              goal=paper.goal, scope=paper.scope)
    return total


def judge_paper_end(problem: MappedProblem, end: frozenset[Atom]) -> tuple[int, int]:
    """(items not where the new rules want them, fixtures over capacity) after a plan."""
    static = {a for a in problem.init if a[0] not in _PAPER_FACTS and a[0] not in SLOT_PREDICATES}
    direct = direct_contents(problem.roles, end)
    facts, _ = slot_facts(problem.roles, counted_fixtures(problem) | set(problem.roles),
                          problem.capacity, direct)
    levels = {a[2] for a in facts if a[0] in ("filled", "cap-level")}
    top = max((int(x.split("-")[1]) for x in levels), default=0)
    objects = {n: t for n, t in problem.objects.items() if t != "level"}
    objects |= {f"lvl-{i}": "level" for i in range(1, top + 1)}
    judged = MappedProblem(text="", objects=objects, init=frozenset(), goal=problem.goal,
                           scope=problem.scope)
    left = violations(judged, set(end) | static | facts)
    misplaced = sum(1 for v in left if v.atom[0] not in ("hands-empty", "safe-clopenable",
                                                         "safe-device"))
    over = sum(1 for f in problem.roles if direct[f] > max(problem.capacity[f],
                                                           problem.contents[f]))
    return misplaced, over


def optimal(problem: MappedProblem, timeout_s: float) -> tuple[str, int | None, float]:
    driver = symk_driver()
    if driver is not None:
        result = fast_downward.plan(DOMAIN_PATH, problem.text, timeout_s, driver=driver,
                                    search=("--search", "sym_bd()"))
        solver = "symk"
    else:
        result = fast_downward.plan(DOMAIN_PATH, problem.text, timeout_s,
                                    search=("--search", "astar(blind())"))
        solver = "blind"
    if not result.solved:
        return solver, None, result.planner_ms
    assert check_plan(problem, result.actions).ok
    return solver, plan_cost(problem, result.actions), result.planner_ms


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--max-items", type=int, default=8)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--large", type=int, nargs="*", default=[25, 50],
                        help="larger kitchens (items) beyond --max-items")
    parser.add_argument("--large-seeds", type=int, default=1)
    parser.add_argument("--improve", type=float, default=RunOptions.improve_s)
    parser.add_argument("--optimal-timeout", type=float, default=60.0)
    args = parser.parse_args()

    header = (f"{'scene':<10} {'n':>2} {'paper':>6} {'miss':>4} {'over':>4} {'first':>6} "
              f"{'costed':>6} {'optimal':>7} {'solver':>6} {'opt ms':>7} "
              f"{'first/opt':>9} {'costed/opt':>10} {'paper/opt':>9}")
    print(header)
    print("-" * len(header))
    ratios: dict[str, list[float]] = {"first": [], "costed": [], "paper": []}
    kitchens = [(n, seed) for n in range(2, args.max_items + 1) for seed in range(args.seeds)]
    kitchens += [(n, seed) for n in args.large for seed in range(args.large_seeds)]
    for n, seed in kitchens:
        scene = generated_scene(n, seed=100 * n + seed, held=seed % 3, open_doors=0.3,
                                oven_on=seed == 2, fridge_capacity=2 if seed == 1 else None)
        problem = map_world(scene.world, scene.types, scene.scope)
        # The paper's domain and plan.
        paper = paper_problem(problem)
        pr = fast_downward.plan(PAPER_DOMAIN_PATH, paper.text, 60)
        if pr.solved:
            paper_cost = recost_paper_plan(problem, paper, pr.actions)
            end = apply_plan(paper, pr.actions, domain_path=PAPER_DOMAIN_PATH)
            miss, over = judge_paper_end(problem, end)
        else:
            paper_cost, miss, over = None, None, None
        first = fast_downward.plan(DOMAIN_PATH, problem.text, 60)
        first_cost = plan_cost(problem, first.actions) if first.solved else None
        costed = plan_cleanup(problem, 60.0, improve_s=args.improve)
        solver, best, opt_ms = optimal(problem, args.optimal_timeout)
        row = {"first": first_cost, "costed": costed.cost, "paper": paper_cost}
        cells = []
        for key in ("first", "costed", "paper"):
            value = row[key]
            if best and value is not None:
                ratios[key].append(value / best)
                cells.append(f"{value / best:.2f}")
            else:
                cells.append("-")
        print(f"{'gen-' + str(100 * n + seed):<10} {n:>2} {_s(paper_cost):>6} {_s(miss):>4} "
              f"{_s(over):>4} {_s(first_cost):>6} {_s(costed.cost):>6} {_s(best):>7} "
              f"{solver:>6} {opt_ms:>7.0f} {cells[0]:>9} {cells[1]:>10} {cells[2]:>9}",
              flush=True)
    print()
    for key, values in ratios.items():
        if values:
            print(f"{key:>7}/optimal: mean {statistics.mean(values):.3f}, "
                  f"max {max(values):.3f} over {len(values)} problems")
    return 0


def _s(value: object) -> str:
    return "-" if value is None else str(value)


if __name__ == "__main__":
    started = time.perf_counter()
    code = main()
    print(f"({time.perf_counter() - started:.0f} s)")
    sys.exit(code)
