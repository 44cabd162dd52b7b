"""The world does not do what the plan said: a grasp slips during the cleanup,
a door will not close. Each ends in a defined, reported state."""

from __future__ import annotations

from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import recipe, run_quietly


def test_grasp_slip_during_cleanup_is_seen_and_replanned() -> None:
    kitchens = []

    def slip_onion(kitchen) -> None:
        kitchens.append(kitchen)
        kitchen.faults.slip("onion", on_grasp=1, after_ticks=15)  # the cleanup's grasp

    result = run_quietly(recipe("paper_cut_onion"), on_kitchen=slip_onion)
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert any("onion slipped" in line for line in kitchens[0].faults.log)
    assert report["cleanup_attempts"] >= 2  # the slip was seen, the cleanup replanned
    assert "(at onion floor)" in report["problem_pddl"]  # ... from the onion on the floor
    assert report["safe"] is True and result.exit_code == 0
    assert report["final_state"]["items"]["onion"]["at"] == "fridge"


def test_door_that_will_not_close_ends_with_the_exact_violation() -> None:
    kitchens = []

    def jam_fridge(kitchen) -> None:
        kitchens.append(kitchen)
        kitchen.faults.jam("fridge")

    result = run_quietly(recipe("paper_cut_onion"), on_kitchen=jam_fridge)
    report = result.report
    assert_valid_report(report)
    assert any("fridge door springs back" in line for line in kitchens[0].faults.log)
    assert report["cleanup_attempts"] == 3  # bounded: tried, replanned, gave up
    assert report["outcome"] == "aborted" and report["safe"] is False
    assert report["violations"] == ["fridge: door open"]
    assert result.exit_code == 1
    final = report["final_state"]
    assert final["robot"]["left"] is None and final["robot"]["right"] is None
    assert final["items"]["onion"]["at"] == "fridge"
