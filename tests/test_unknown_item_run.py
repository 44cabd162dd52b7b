"""A whole run with an item nothing can classify: aborted while carrying it, the
robot sets it down on the counter with both hands empty, and the report says
the kitchen is not safe, naming the item (exit 1), without replanning."""

from __future__ import annotations

from pathlib import Path

from conftest import assert_valid_report
from scenario_helpers import run_quietly

from executive.inputs.recipe import parse_recipe


def test_an_aborted_run_sets_an_unknown_item_down_and_says_it_is_not_safe(
    tmp_path: Path,
) -> None:
    scene = {
        "name": "with-zorblax",
        "fixtures": [
            {"name": "kitchen_counter", "kind": "KitchenCounter"},
            {"name": "drawer", "kind": "Drawer", "opens": True},
            {"name": "fridge", "kind": "Fridge", "opens": True},
        ],
        "items": [{"name": "zorblax", "kind": "Zorblax", "at": "drawer"}],
        "robot": {"at": "kitchen_counter"},
    }
    recipe = parse_recipe(
        {
            "name": "fetch-zorblax",
            "scene": scene,
            "steps": [{"fetch": {"object": "zorblax", "to": "kitchen_counter"}}],
            "abort": {"in_step": 1, "phase": "carry"},
        },
        "inline",
        tmp_path,
    )
    result = run_quietly(recipe)
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "aborted"
    assert report["classification"]["zorblax"]["type"] == "unknown"
    assert report["classification"]["zorblax"]["source"] == "default"
    final = report["final_state"]
    assert final["items"]["zorblax"]["at"] == "kitchen_counter"
    assert (final["robot"]["left"], final["robot"]["right"]) == (None, None)
    assert report["safe"] is False
    assert report["violations"] == ["zorblax: could not classify; left kitchen_counter"]
    assert result.exit_code == 1
