"""The world does not do what the plan said: a grasp slips during the cleanup,
a door will not close. Each ends in a defined, reported state."""

from __future__ import annotations

import math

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


def test_an_item_dropped_in_the_robots_path_is_driven_round() -> None:
    # where the robot drives in the cleanup without the fault, and when
    dry_path: list[tuple[float, float]] = []

    def watch(kitchen, seen: list[tuple[float, float]]) -> None:
        tick = kitchen.tick

        def watched() -> None:
            tick()
            seen.append(tuple(kitchen.base_reading().pos[:2]))
        kitchen.tick = watched

    dry = run_quietly(recipe("paper_cut_onion"), on_kitchen=lambda k: watch(k, dry_path)).report
    start = next(tick for tick, step, phase in dry["phases"]
                 if step is None and phase == "navigate")
    drive = next(t for t in range(start, len(dry_path))  # well on its way, past the turn
                 if math.dist(dry_path[t], dry_path[start]) > 1.2)
    spot = dry_path[drive + 12]  # where the base would be 12 ticks on
    seen: list[tuple[float, float]] = []
    kitchens = []

    def drop_colander(kitchen) -> None:
        kitchens.append(kitchen)
        kitchen.faults.drop_in_path("colander", at_tick=drive, where=spot)
        watch(kitchen, seen)

    result = run_quietly(recipe("paper_cut_onion"), on_kitchen=drop_colander)
    report = result.report
    assert_valid_report(report)
    assert any("colander fell onto the floor" in line for line in kitchens[0].faults.log)
    colander = report["final_state"]["items"]["colander"]
    assert colander["at"] is None  # on the floor, out of the cleanup's scope: left alone
    assert math.dist(colander["position"][:2], spot) < 0.1  # not pushed: driven round
    assert min(math.dist(p, spot) for p in seen[drive + 1:]) > 0.3
    assert report["safe"] is True and result.exit_code == 0, report["violations"]
    assert report["final_state"]["penetrations"] == []


def test_a_held_item_that_snags_on_the_fridge_shelf_ends_in_a_defined_state() -> None:
    from scenario_helpers import ROOT

    from executive.inputs.recipe import parse_recipe

    kitchens = []

    def snag_butter(kitchen) -> None:
        kitchens.append(kitchen)
        kitchen.faults.snag("butter", for_ticks=40)

    data = {"name": "butter", "scene": str(ROOT / "scenes" / "yaml_kitchen.yaml"),
            "steps": [{"fetch": {"object": "butter", "to": "kitchen_counter"}}]}
    result = run_quietly(parse_recipe(data, "inline", ROOT), on_kitchen=snag_butter)
    report = result.report
    assert_valid_report(report)
    log = kitchens[0].faults.log
    assert any("butter caught on the edge of fridge" in line for line in log), log
    # the grasp's way out is blocked: the step fails as such, each cleanup attempt's
    # back-out is blocked too, and so is the last resort's after them; the run ends
    # with the exact violations, the butter still in the hand inside the fridge
    assert report["outcome"] == "failed" and report["reason"]["code"] == "grasp_failed"
    assert "path blocked: the right hand (holding butter) is stopped by a snag" in (
        report["reason"]["message"])
    assert sum("back out of storage: retract failed" in line for line in report["log"]) == 4
    assert report["violations"] == ["butter: perishable not in fridge", "fridge: door open",
                                    "right hand holds butter"]
    assert result.exit_code == 1 and report["final_state"]["penetrations"] == []
