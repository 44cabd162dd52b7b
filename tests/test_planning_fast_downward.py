"""The Fast Downward adapter: statuses, plans, deadlines, threads (real FD, no mocks)."""

from __future__ import annotations

import os
import re
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from test_planning_worlds import DEFAULT_TYPES, FLOOR, kitchen_world

from planning.check import plan_cost
from planning.domain import DOMAIN_PATH, PROBLEMS_DIR
from planning.fast_downward import (
    PlanAction,
    PlanResult,
    PlanStatus,
    driver_path,
    plan,
    status_for_exit_code,
)
from planning.mapper import map_world
from planning.plan import format_plan, parse_plan
from planning.problem import problem_from_pddl

CUT_ONION = (PROBLEMS_DIR / "paper_cut_onion.pddl").read_text()

# No rank facts: the onion has no place it may go, so it cannot be put away.
NO_FRIDGE = """(define (problem no-fridge) (:domain kitchen)
  (:objects floor - floor kitchen_counter - notclopenablestorage onion - perishable)
  (:init (immobile kitchen_counter) (at onion kitchen_counter) (in-scope onion))
  (:goal (and (safe-perishable onion) (hands-empty))))
"""


def _processes_mentioning(text: str) -> list[str]:
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if text in cmdline:
            found.append(f"{entry.name}: {cmdline}")
    return found


def test_solved_result_has_actions_cost_and_timing():
    result = plan(DOMAIN_PATH, CUT_ONION, timeout_s=30)
    assert isinstance(result, PlanResult)
    assert result.status is PlanStatus.SOLVED and result.solved
    assert result.exit_code == 0
    # Walking costs: the planner's reported cost is the domain's, as plan_cost prices it.
    assert result.cost == plan_cost(problem_from_pddl(CUT_ONION), result.actions)
    assert result.cost > len(result.actions) and result.plans_found == 1
    assert all(isinstance(a, PlanAction) for a in result.actions)
    assert 0 < result.planner_ms < 30_000
    assert "Solution found" in result.stdout_tail


def test_perishable_without_a_fridge_is_unsolvable():
    result = plan(DOMAIN_PATH, NO_FRIDGE, timeout_s=30)
    assert result.status is PlanStatus.UNSOLVABLE
    assert result.actions == [] and result.cost is None
    assert not result.status.error and not result.status.resource_limit


def test_mapped_world_without_a_fridge_keeps_the_onion_on_the_counter():
    world = kitchen_world(without=("fridge", "butter"))
    types = {k: v for k, v in DEFAULT_TYPES.items() if k not in ("fridge", "butter")}
    result = plan(DOMAIN_PATH, map_world(world, types, {"onion"}).text, timeout_s=30)
    assert result.status is PlanStatus.SOLVED and result.actions == []  # the fallback


def test_held_onion_with_nowhere_to_go_is_unsolvable():
    gone = ("fridge", "butter", "kitchen_counter")
    world = kitchen_world(right="onion", without=gone)
    types = {k: v for k, v in DEFAULT_TYPES.items() if k not in gone}
    result = plan(DOMAIN_PATH, map_world(world, types, {"onion"}).text, timeout_s=30)
    assert result.status is PlanStatus.UNSOLVABLE


def test_broken_problem_text_is_an_input_error():
    result = plan(
        DOMAIN_PATH, NO_FRIDGE.replace("(at onion kitchen_counter)", "(at onion nowhere)"), 30
    )
    assert result.status is PlanStatus.INPUT_ERROR
    assert result.status.error
    assert "Undefined object" in result.stdout_tail


def _big_problem(items: int) -> str:
    extra = {f"thing{i}": ("kitchen_counter", None, "medium_bowl1")[i % 3] for i in range(items)}
    kinds = ("perishable", "utensil", "vessel", "nonperishable")
    types = dict(DEFAULT_TYPES, **{f"thing{i}": kinds[i % 4] for i in range(items)})
    world = kitchen_world(extra_items=extra, right="medium_bowl3", at={"onion": FLOOR})
    return map_world(world, types, None).text


def test_timeout_kills_the_whole_process_group(tmp_path):
    start = time.perf_counter()
    result = plan(DOMAIN_PATH, _big_problem(120), timeout_s=0.5, tmp_parent=tmp_path)
    elapsed = time.perf_counter() - start
    assert result.status is PlanStatus.TIMEOUT
    assert result.status.resource_limit
    assert result.exit_code is None
    assert elapsed < 3.0
    # the kill came after the driver started translating (or the worker writing) it
    assert "translator" in result.stdout_tail or "SAS writer" in result.stdout_tail
    assert _processes_mentioning(str(tmp_path)) == []
    assert list(tmp_path.iterdir()) == []  # the per-call directory is gone


def test_plan_runs_from_worker_threads_without_interference():
    texts = [CUT_ONION, NO_FRIDGE, CUT_ONION, (PROBLEMS_DIR / "paper_fetch_bowl.pddl").read_text()]
    cwd = os.getcwd()
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda t: plan(DOMAIN_PATH, t, 30), texts))
    assert [r.status for r in results] == [
        PlanStatus.SOLVED,
        PlanStatus.UNSOLVABLE,
        PlanStatus.SOLVED,
        PlanStatus.SOLVED,
    ]
    assert results[0].actions == results[2].actions
    assert "(put-right medium_bowl3 kitchen_cabinet)" in [str(a) for a in results[3].actions]
    assert os.getcwd() == cwd
    assert not list(Path(cwd).glob("sas_plan*")) and not Path(cwd, "output.sas").exists()


def test_nonpositive_timeout_is_rejected():
    with pytest.raises(ValueError, match="timeout_s must be positive"):
        plan(DOMAIN_PATH, CUT_ONION, timeout_s=0)


def test_every_driver_exit_code_has_a_status():
    source = (driver_path().parent / "driver" / "returncodes.py").read_text()
    codes = {name: int(n) for name, n in re.findall(r"^([A-Z_]+) = (\d+)$", source, re.M)}
    assert len(codes) >= 20
    for name, code in codes.items():
        status = status_for_exit_code(code)
        if name == "SUCCESS" or name.startswith("SEARCH_PLAN_FOUND"):
            expected = PlanStatus.SOLVED
        elif "UNSOLVABLE" in name:
            expected = PlanStatus.UNSOLVABLE
        elif "UNSOLVED" in name:
            expected = PlanStatus.UNSOLVED_INCOMPLETE
        elif "OUT_OF_MEMORY" in name:
            expected = PlanStatus.OUT_OF_MEMORY
        elif "OUT_OF_TIME" in name:
            expected = PlanStatus.TIMEOUT
        elif "INPUT_ERROR" in name:
            expected = PlanStatus.INPUT_ERROR
        elif "UNSUPPORTED" in name:
            expected = PlanStatus.UNSUPPORTED
        else:
            expected = PlanStatus.CRASHED
        assert status is expected, name
    assert status_for_exit_code(-9) is PlanStatus.CRASHED
    assert status_for_exit_code(99) is PlanStatus.CRASHED


def test_plan_action_text_round_trip():
    action = PlanAction("put-right", ("medium_bowl3", "kitchen_counter"))
    assert str(action) == "(put-right medium_bowl3 kitchen_counter)"
    assert PlanAction.parse(str(action)) == action
    assert PlanAction.parse("(OPEN Fridge)") == PlanAction("open", ("fridge",))
    assert action.to_json() == ["put-right", ["medium_bowl3", "kitchen_counter"]]
    actions, cost = parse_plan(format_plan([action]) + "; cost = 1 (unit cost)\n")
    assert actions == [action] and cost == 1
    with pytest.raises(ValueError, match="not a ground action"):
        PlanAction.parse("open fridge")


@pytest.mark.parametrize("use_worker", [True, False], ids=["worker", "driver"])
def test_improve_zero_takes_the_first_plan_whatever_else_was_written(use_worker):
    # The costed rung's search writes its first plan and a better one within a
    # millisecond on this small kitchen (before the stop reads the first: 3 runs
    # of 5 gave the second, measured); stopped at once it must give the first (the
    # same problem, the same plan), which is its first phase's plan on its own.
    from benchmarks.generated_scenes import generated_scene
    from planning.ladder import COSTED

    scene = generated_scene(2, seed=203, held=0, open_doors=0.3)
    problem = map_world(scene.world, scene.types, scene.scope)
    alone = plan(DOMAIN_PATH, problem.text, 60, search=("--search", _first_phase_only()),
                 use_worker=use_worker)
    assert alone.solved
    improved = plan(DOMAIN_PATH, problem.text, 60, search=COSTED.search, improve_s=1.0,
                    use_worker=use_worker)
    assert improved.solved and improved.plans_found > 1  # there were better plans to take
    for _ in range(6):
        quick = plan(DOMAIN_PATH, problem.text, 60, search=COSTED.search, improve_s=0,
                     use_worker=use_worker)
        assert quick.solved and quick.stopped == "improve_s"
        assert quick.actions == alone.actions and quick.plans_found == 1


def _first_phase_only() -> str:
    """The costed rung's search string with its first phase alone (no iterations)."""
    from planning.ladder import _COSTED_HEURISTICS

    return (f"{_COSTED_HEURISTICS}lazy_wastar([hff,hlm],preferred=[hff,hlm],w=3)))")
