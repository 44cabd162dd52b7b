"""The placement rules where they touch the world, in the real simulation: a full
fridge sends the onion to the next best place, a door left open is closed, a
device that is on is switched off (and the tray it baked left in it), and two
hands carry two things at once when that is cheaper."""

from __future__ import annotations

from pathlib import Path

from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import run_quietly

from executive.inputs.recipe import parse_recipe

FIXTURES = [
    {"name": "kitchen_counter", "kind": "KitchenCounter"},
    {"name": "kitchen_cabinet", "kind": "KitchenCabinet", "opens": True},
    {"name": "drawer", "kind": "Drawer", "opens": True},
    {"name": "fridge", "kind": "Fridge", "opens": True},
    {"name": "oven", "kind": "Oven", "opens": True, "switchable": True},
]
KNIFE = {"name": "cooking_knife", "kind": "CookingKnife", "at": "drawer",
         "properties": {"canCut": True}}


def _run(tmp_path: Path, items: list[dict], fixtures: list[dict] | None = None,
         steps: list[dict] | None = None, abort: dict | None = None, **options):
    scene = {"name": "rules", "fixtures": fixtures or FIXTURES, "items": items,
             "robot": {"at": "kitchen_counter"}}
    data = {"name": "rules", "scene": scene,
            "steps": steps or [{"cut": {"object": "onion", "with": "cooking_knife"}}],
            "abort": abort or {"in_step": 1, "phase": "carry"}}
    result = run_quietly(parse_recipe(data, "inline", tmp_path), **options)
    assert_valid_report(result.report)
    assert_plan_valid(result.report)
    return result.report, result.exit_code


def test_full_fridge_sends_the_onion_to_the_next_best_place_and_says_it_is_not_safe(
        tmp_path: Path) -> None:
    fixtures = [dict(f, capacity=2) if f["name"] == "fridge" else f for f in FIXTURES]
    items = [KNIFE, {"name": "onion", "kind": "Onion", "at": "kitchen_counter"},
             {"name": "butter", "kind": "Butter", "at": "fridge"},
             {"name": "milk", "kind": "Milk", "at": "fridge"}]
    report, code = _run(tmp_path, items, fixtures)
    assert any("fridge full" in note for note in report["planning_notes"]), report
    assert report["final_state"]["items"]["onion"]["at"] != "fridge"
    assert report["final_state"]["items"]["cooking_knife"]["at"] == "drawer"
    # the cleanup did its best, and the verdict is honest: a perishable left out is not safe
    assert report["safe"] is False and code == 1
    assert report["violations"] == ["onion: perishable, fridge full -> left on kitchen_counter"]
    assert report["cleanup_attempts"] == 1  # no replan for what no plan can mend
    assert report["reason"]["code"] == "abort_requested"
    assert report["reasons"][-1]["code"] == "unsafe"


def test_a_door_found_open_ends_closed(tmp_path: Path) -> None:
    fixtures = [dict(f, open=True) if f["name"] == "fridge" else f for f in FIXTURES]
    items = [KNIFE, {"name": "onion", "kind": "Onion", "at": "kitchen_counter"}]
    report, code = _run(tmp_path, items, fixtures)
    assert "(opened fridge)" in report["problem_pddl"]  # read from the door joint
    assert report["final_state"]["fixtures"]["fridge"]["open"] is False
    assert report["safe"] is True and code == 0


def test_oven_that_is_on_is_switched_off_and_the_tray_it_baked_left_in_it(
        tmp_path: Path) -> None:
    # Cookware in an oven is where it belongs, and by the abort the tray is hot anyway;
    # that nothing comes out of an oven before it is off: test_planning_cleanup.py.
    fixtures = [dict(f, on=True) if f["name"] == "oven" else f for f in FIXTURES]
    items = [KNIFE, {"name": "onion", "kind": "Onion", "at": "kitchen_counter"},
             {"name": "baking_tray", "kind": "BakingTray", "at": "oven"}]
    report, code = _run(tmp_path, items, fixtures, cleanup="all")
    assert "(turned-on oven)" in report["problem_pddl"]  # read from the knob joint
    names = [f"{n} {' '.join(a)}" for n, a in report["plan"]]
    assert "turn-off oven" in names
    assert not [n for n in names if "baking_tray" in n or n == "open oven"], names
    final = report["final_state"]
    assert final["fixtures"]["oven"]["on"] is False and final["fixtures"]["oven"]["open"] is False
    assert final["items"]["baking_tray"]["at"] == "oven"
    assert final["items"]["baking_tray"]["temperature"] > 50
    assert report["safe"] is True and code == 0


def test_two_hands_carry_two_things_when_that_is_cheaper(tmp_path: Path) -> None:
    # the fridge stands open (opening needs a free hand, which would cancel the gain)
    fixtures = [dict(f, open=True) if f["name"] == "fridge" else f for f in FIXTURES]
    items = [{"name": "onion", "kind": "Onion", "at": "kitchen_counter"},
             {"name": "apple", "kind": "Apple", "at": "kitchen_counter"},
             {"name": "whisk", "kind": "Whisk", "at": "drawer"}]
    report, code = _run(tmp_path, items, fixtures, steps=[{"wait": {"seconds": 1}}],
                        abort={"at_tick": 2}, cleanup="all", improve_s=2.0)
    names = [n for n, _ in report["plan"]]
    first_walk = names.index("navigate")
    picks = [n for n in names[:first_walk] if n.startswith("pick")]
    assert sorted(picks) == ["pick-left", "pick-right"], report["plan"]
    final = report["final_state"]["items"]
    assert final["onion"]["at"] == "fridge" and final["apple"]["at"] == "fridge"
    assert report["safe"] is True and code == 0
