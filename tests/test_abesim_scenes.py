"""AbeSim world dumps as scenes: fixtures, items, containment and `fn` flags
come from the dump, the kitchen is laid out from its positions, and a
cleanup is planned (and, for the project's own small dump, carried out)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import run_quietly

from executive.errors import InputError
from executive.inputs.abesim_dump import load_dump, snake_case
from executive.inputs.knowledge import classify_scene
from executive.inputs.recipe import AbortTrigger, parse_recipe
from ontology_client import Classifier
from planning import fast_downward, mapper, safety
from planning.domain import DOMAIN_PATH
from planning.fast_downward import PlanStatus
from planning.val import validate
from sim.kitchen import Kitchen

HERE = Path(__file__).resolve().parent
MINI = HERE / "fixtures" / "abesim" / "mini_dump.json"
BUNDLED = HERE.parent / "scenes"  # AbeSim's dumps, bundled under their own names
BUNDLED_DUMPS = ["broccoliSaladInitialState.json", "almondCookiesInitialState.json"]


@pytest.mark.parametrize(("camel", "snake"), [
    ("mediumBowl3", "medium_bowl3"), ("kitchenCounter", "kitchen_counter"),
    ("fridge", "fridge"), ("ciderVinegarBottle", "cider_vinegar_bottle"),
    ("HTTPServer", "http_server")])
def test_names_become_snake_case(camel: str, snake: str) -> None:
    assert snake_case(camel) == snake


def test_mini_dump_fixtures_items_and_flags() -> None:
    scene = load_dump(MINI)
    assert {f.name for f in scene.fixtures} == {"kitchen_counter", "kitchen_cabinet", "fridge"}
    fridge = scene.fixture("fridge")
    assert fridge.opens and not fridge.switchable and fridge.pose[:2] == (-3.6, 1.0)
    assert scene.fixture("kitchen_cabinet").opens is False  # an open shelf in AbeSim
    knife = scene.item("cooking_knife")
    assert knife.at == "kitchen_cabinet" and knife.properties["canCut"] is True
    assert scene.item("bacon").at == "medium_bowl1"
    names = [i.name for i in scene.items]
    assert names.index("medium_bowl1") < names.index("bacon")
    assert "table" not in names and "north_wall" not in names and "abe" not in names


def _plan_dump(path: Path) -> tuple[object, object]:
    scene = load_dump(path)
    knowledge = classify_scene(scene, Classifier())
    with Kitchen(scene) as kitchen:
        world = kitchen.snapshot()
    for item in scene.items:  # the sim laid every item where the dump says
        assert world.items[item.name].at == item.at, item.name
    problem = mapper.map_world(world, knowledge.types, None)
    result = fast_downward.plan(DOMAIN_PATH, problem.text, timeout_s=60)
    return problem, result


def _assert_plan_makes_safe(problem, result) -> None:
    assert result.status is PlanStatus.SOLVED, result.stdout_tail
    assert safety.violations(problem), "the dump starts unsafe"
    assert not safety.violations(problem, safety.apply_plan(problem, result.actions))
    assert validate(DOMAIN_PATH, problem.text, result.actions).ok


def test_mini_dump_plans_a_cleanup() -> None:
    problem, result = _plan_dump(MINI)
    _assert_plan_makes_safe(problem, result)
    assert any(a.args[0] == "red_onion" for a in result.actions)


@pytest.mark.parametrize("dump", BUNDLED_DUMPS)
def test_bundled_abesim_dumps_load_and_plan(dump: str) -> None:
    path = BUNDLED / dump
    raw = json.loads(path.read_text())
    graspable = {snake_case(k) for k, v in raw.items() if (v.get("fn") or {}).get("graspable")}
    assert {i.name for i in load_dump(path).items} == graspable
    problem, result = _plan_dump(path)
    _assert_plan_makes_safe(problem, result)


def test_recipe_runs_in_a_dump_scene_and_cleans_up(tmp_path: Path) -> None:
    data = {"name": "dump-cut", "scene": str(MINI),
            "steps": [{"cut": {"object": "red_onion", "with": "cooking_knife"}}],
            "abort": {"in_step": 1, "phase": "carry"}}
    recipe = parse_recipe(data, "inline", tmp_path)
    assert recipe.abort == AbortTrigger(in_step=1, phase="carry")
    result = run_quietly(recipe)
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert report["safe"] is True and result.exit_code == 0
    assert report["final_state"]["items"]["red_onion"]["at"] == "fridge"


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
