"""An abort in each phase of a fetch and of a cut, and the other trigger
kinds, all end with the kitchen verified safe from a fresh snapshot."""

from __future__ import annotations

import pytest
from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import recipe, run_quietly

from behaviours.phases import PHASES_BY_VERB
from executive.inputs.recipe import AbortTrigger, parse_recipe

FETCH_PHASES = list(dict.fromkeys(PHASES_BY_VERB["fetch"]))
CUT_PHASES = list(dict.fromkeys(PHASES_BY_VERB["cut"]))


def _assert_safe_after_abort(result, during_step: int = 1) -> None:
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "aborted", report["log"]
    assert report["safe"] is True, report["violations"]
    assert result.exit_code == 0
    final = report["final_state"]
    assert final["robot"]["left"] is None and final["robot"]["right"] is None
    assert all(state["open"] in (False, None) for state in final["fixtures"].values())
    assert report["abort"]["during_step"] == during_step
    assert report["abort"]["preempted_tick"] == report["abort"]["requested_tick"]
    assert_plan_valid(report)


@pytest.mark.parametrize("phase", FETCH_PHASES)
def test_abort_in_each_fetch_phase(phase: str) -> None:
    result = run_quietly(recipe("paper_fetch_bowl", AbortTrigger(in_step=1, phase=phase)))
    _assert_safe_after_abort(result)


@pytest.mark.parametrize("phase", CUT_PHASES)
def test_abort_in_each_cut_phase(phase: str) -> None:
    result = run_quietly(recipe("paper_cut_onion", AbortTrigger(in_step=1, phase=phase)))
    _assert_safe_after_abort(result)
    assert result.report["final_state"]["items"]["onion"]["at"] == "fridge"


def test_abort_after_step_cleans_what_the_steps_touched() -> None:
    result = run_quietly(recipe("onion_salad", AbortTrigger(after_step=2)))
    _assert_safe_after_abort(result, during_step=3)
    scope = set(result.report["scope"])
    assert {"largeBowl", "onion", "cookingKnife"} <= scope
    assert "butterBag" not in scope  # never touched, never named: not moved


def test_abort_at_tick_and_at_seconds() -> None:
    by_tick = run_quietly(recipe("onion_salad", AbortTrigger(at_tick=40)))
    assert by_tick.report["abort"]["requested_tick"] == 40
    _assert_safe_after_abort(by_tick)
    by_time = run_quietly(recipe("onion_salad", AbortTrigger(at_seconds=1.0)))
    assert by_time.report["abort"]["requested_tick"] >= 1
    assert by_time.report["safe"] is True


def test_drop_stops_without_cleanup_and_reports_what_is_unsafe() -> None:
    result = run_quietly(recipe("paper_cut_onion", AbortTrigger(kind="drop", in_step=1,
                                                                phase="carry")))
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "dropped" and report["plan"] == []
    held = report["final_state"]["robot"]["left"] or report["final_state"]["robot"]["right"]
    assert held == "cookingKnife"  # drop leaves things where they are
    assert report["safe"] is False and result.exit_code == 1
    assert any("cookingKnife" in v for v in report["violations"])


def test_completed_recipe_reports_completed() -> None:
    result = run_quietly(recipe("paper_fetch_bowl", None))
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "completed" and report["abort"] is None
    assert report["final_state"]["items"]["mediumBowl3"]["at"] == "kitchenCounter"
    assert result.exit_code == 0


def test_failed_step_is_cleaned_up_and_never_restarted(tmp_path) -> None:
    data = {"name": "fails", "scene": "default",
            "steps": [{"pick": {"object": "onion"}},
                      {"put": {"object": "cookingKnife", "to": "kitchenCabinet"}}]}
    r = parse_recipe(data, "inline", tmp_path)
    result = run_quietly(r)
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "failed" and result.exit_code == 1
    assert [s["status"] for s in report["steps"]] == ["completed", "failed"]
    assert sum("step 2 begins" in line for line in report["log"]) == 1
    assert report["safe"] is True  # the held onion was put away all the same
    assert report["final_state"]["items"]["onion"]["at"] == "fridge"
    assert report["cleanup_attempts"] == 1
    assert_plan_valid(report)


def test_completed_recipe_runs_once_and_is_never_restarted() -> None:
    # regression: the grace tick after completion restarted the recipe
    result = run_quietly(recipe("paper_cut_onion", None))
    log = "\n".join(result.report["log"])
    assert log.count("step 1 begins") == 1, log
    assert result.report["outcome"] == "completed" and result.exit_code == 0
