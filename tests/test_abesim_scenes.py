"""AbeSim world dumps as scenes: fixtures, items, containment and `fn` flags
come from the dump, the kitchen is laid out from its positions, and a
cleanup is planned (and, for the project's own small dump, carried out)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import plan_scene_cleanup, run_quietly

from executive.errors import InputError
from executive.inputs.abesim_dump import load_dump
from executive.inputs.recipe import AbortTrigger, parse_recipe

HERE = Path(__file__).resolve().parent
MINI = HERE / "fixtures" / "abesim" / "mini_dump.json"
BUNDLED = HERE.parent / "scenes"  # AbeSim's dumps, bundled under their own names
BUNDLED_DUMPS = ["broccoliSaladInitialState.json", "almondCookiesInitialState.json"]


def test_mini_dump_fixtures_items_and_flags() -> None:
    scene = load_dump(MINI)
    assert {f.name for f in scene.fixtures} == {"kitchenCounter", "kitchenCabinet", "fridge"}
    fridge = scene.fixture("fridge")
    assert fridge.opens and not fridge.switchable and fridge.pose[:2] == (-3.6, 1.0)
    assert scene.fixture("kitchenCabinet").opens is False  # an open shelf in AbeSim
    knife = scene.item("cookingKnife")  # names as AbeSim writes them
    assert knife.at == "kitchenCabinet" and knife.properties["canCut"] is True
    assert scene.item("bacon").at == "mediumBowl1"
    names = [i.name for i in scene.items]
    assert names.index("mediumBowl1") < names.index("bacon")
    assert "table" not in names and "northWall" not in names and "abe" not in names


def test_mini_dump_plans_a_cleanup() -> None:
    outcome = plan_scene_cleanup(load_dump(MINI))
    assert any(a.args[0] == "redOnion" for a in outcome.actions)  # as the dump names it


@pytest.mark.parametrize("dump", BUNDLED_DUMPS)
def test_bundled_abesim_dumps_load_and_plan(dump: str) -> None:
    path = BUNDLED / dump
    raw = json.loads(path.read_text())
    graspable = {k for k, v in raw.items() if (v.get("fn") or {}).get("graspable")}
    assert {i.name for i in load_dump(path).items} == graspable
    plan_scene_cleanup(load_dump(path))


def test_recipe_runs_in_a_dump_scene_and_cleans_up(tmp_path: Path) -> None:
    data = {"name": "dump-cut", "scene": str(MINI),
            "steps": [{"cut": {"object": "redOnion", "with": "cookingKnife"}}],
            "abort": {"in_step": 1, "phase": "carry"}}
    recipe = parse_recipe(data, "inline", tmp_path)
    assert recipe.abort == AbortTrigger(in_step=1, phase="carry")
    result = run_quietly(recipe)
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert report["safe"] is True and result.exit_code == 0
    assert report["final_state"]["items"]["redOnion"]["at"] == "fridge"


@pytest.mark.parametrize(("text", "message"), [
    ("{not json", ":1: not valid JSON"),
    ("[]", ":1: an AbeSim world dump is a JSON object"),
    ('{"onion": {"name": "onion", "type": "Onion", "fn": {"graspable": true}, "at": "shelf",'
     ' "position": [0, 0, 0]}, "c": {"name": "c", "type": "KitchenCounter", "immobile": true,'
     ' "fn": {"canContain": true}, "position": [0, 0, 0]}}', ":1: item 'onion' is at 'shelf'"),
])
def test_bad_dumps_exit_with_path_and_line(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "dump.json"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        load_dump(path)
    assert any(p.startswith(str(path)) and message in p for p in caught.value.problems), \
        caught.value.problems
