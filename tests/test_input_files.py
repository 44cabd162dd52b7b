"""Recipe and scene files: every bundled one loads; bad ones say path:line: what."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from executive.errors import InputError
from executive.inputs.recipe import load_recipe
from executive.inputs.scenes import load_scene_file

ROOT = Path(__file__).resolve().parent.parent
RECIPES = sorted((ROOT / "recipes").glob("*.yaml"))
SCENES = sorted((ROOT / "scenes").glob("*.yaml"))


@pytest.mark.parametrize("path", RECIPES, ids=lambda p: p.stem)
def test_bundled_recipe_loads(path: Path) -> None:
    recipe = load_recipe(path)
    assert recipe.steps, "a bundled recipe has steps"
    assert recipe.scene.items


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.stem)
def test_bundled_scene_loads(path: Path) -> None:
    scene = load_scene_file(path)
    names = [i.name for i in scene.items]
    # containers come before what they hold, so the sim can build in order
    for i, item in enumerate(scene.items):
        if item.at in names:
            assert names.index(item.at) < i


def test_paper_recipes_are_the_contract_scenarios() -> None:
    fetch = load_recipe(ROOT / "recipes" / "paper_fetch_bowl.yaml")
    assert [(s.verb, s.fields["object"], s.fields["to"]) for s in fetch.steps] == [
        ("fetch", "mediumBowl3", "kitchenCounter")]
    assert (fetch.abort.in_step, fetch.abort.phase, fetch.abort.kind) == (1, "carry", "abort")
    cut = load_recipe(ROOT / "recipes" / "paper_cut_onion.yaml")
    assert [(s.verb, s.fields["object"], s.fields["with"]) for s in cut.steps] == [
        ("cut", "onion", "cookingKnife")]
    assert (cut.abort.in_step, cut.abort.phase) == (1, "carry")


BAD_RECIPES = [
    ("steps:\n  - fry: {object: onion}\n", 2, "unknown verb 'fry'"),
    ("steps:\n  - fetch: {object: onion}\n", 2, "missing field 'to'"),
    ("steps:\n  - fetch: {object: ghost, to: kitchenCounter}\n", 2, "object 'ghost' is not in"),
    ("steps:\n  - fetch:\n      object: onion\n      to: nowhere\n", 4, "'to' names 'nowhere'"),
    ("steps:\n  - open: {object: kitchenCounter}\n", 2, "not an openable fixture"),
    ("steps:\n  - turn_on: {object: fridge}\n", 2, "not a switchable fixture"),
    ("steps:\n  - cut: {object: onion, with: spoon}\n", 2, "tool 'spoon' is not an item"),
    ("steps:\n  - wait: {seconds: -1}\n", 2, "'seconds' must be a positive number"),
    ("steps: []\n", 1, "'steps' must be a non-empty list"),
    ("name: x\n", 1, "recipe has no 'steps' list"),
    ("steps:\n  - fetch: {object: onion, to: fridge}\nabort: {in_step: 1, phase: stir}\n", 3,
     "has no phase 'stir'"),
    ("steps:\n  - fetch: {object: onion, to: fridge}\nabort: {after_step: 5}\n", 3,
     "after_step must be a step number from 1 to 1"),
    ("steps:\n  - fetch: {object: onion, to: fridge}\nabort: {at_tick: 3, kind: pause}\n", 3,
     "kind must be abort or drop"),
    ("steps:\n  - fetch: {object: onion, to: fridge}\nabort: {at_tick: 3, after_step: 1}\n", 3,
     "exactly one of"),
    ("steps:\n  - fetch: {object: onion, to: fridge\n", 3, "YAML syntax"),
    ("scene: nowhere_kitchen\nsteps:\n  - wait: {seconds: 1}\n", 1, "neither a bundled scene"),
    ("steps:\n  - wait: {seconds: 1}\ncolour: red\n", 3, "unknown recipe field 'colour'"),
    ("- just\n- a list\n", 1, "a recipe must be a mapping"),
]


@pytest.mark.parametrize(("text", "line", "message"), BAD_RECIPES,
                         ids=[m for _, _, m in BAD_RECIPES])
def test_bad_recipe_names_file_line_and_problem(tmp_path: Path, text: str, line: int,
                                                message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        load_recipe(path)
    problems = caught.value.problems
    assert any(p.startswith(f"{path}:{line}: ") and message in p for p in problems), problems


def test_all_problems_reported_at_once(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("steps:\n  - fry: {object: onion}\n  - fetch: {object: ghost, to: fridge}\n")
    with pytest.raises(InputError) as caught:
        load_recipe(path)
    assert len(caught.value.problems) == 2


SCENE_HEAD = "fixtures:\n  - {name: counter, kind: KitchenCounter}\n"
BAD_SCENES = [
    (SCENE_HEAD + "items:\n  - {name: onion, kind: Onion, at: shelf}\nrobot: {at: counter}\n", 4,
     "'shelf', which is not a fixture"),
    (SCENE_HEAD + "items:\n  - {name: a, kind: Bowl, at: b}\n  - {name: b, kind: Bowl, at: a}\n"
     "robot: {at: counter}\n", 4, "cycle"),
    (SCENE_HEAD + "items:\n  - {name: counter, kind: Onion, at: counter}\nrobot: {at: counter}\n",
     4, "duplicate name 'counter'"),
    (SCENE_HEAD + "items: []\nrobot: {at: garden}\n", 4, "robot is at 'garden'"),
    (SCENE_HEAD + "items: []\n", 1, "scene has no 'robot'"),
    ("fixtures:\n  - {name: Counter, kind: KitchenCounter}\nrobot: {at: Counter}\n", 2,
     "use lowercase letters"),
    ("fixtures:\n  - {name: c, kind: KitchenCounter, opens: maybe}\nrobot: {at: c}\n", 2,
     "'opens' must be true or false"),
    ("fixtures:\n  - {name: c, kind: KitchenCounter, open: true}\nrobot: {at: c}\n", 2,
     "is open but does not open"),
    (SCENE_HEAD + "items:\n  - {name: knife, kind: Knife, at: counter, properties: {canCut: 1}}\n"
     "robot: {at: counter}\n", 4, "property 'canCut' must be true or false"),
    (SCENE_HEAD + "items:\n  - {name: knife, kind: Knife, at: counter, store_in: toolbox}\n"
     "robot: {at: counter}\n", 4, "store_in 'toolbox' is not a fixture"),
]


@pytest.mark.parametrize(("text", "line", "message"), BAD_SCENES,
                         ids=[m for _, _, m in BAD_SCENES])
def test_bad_scene_names_file_line_and_problem(tmp_path: Path, text: str, line: int,
                                               message: str) -> None:
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    with pytest.raises(InputError) as caught:
        load_scene_file(path)
    problems = caught.value.problems
    assert any(p.startswith(f"{path}:{line}: ") and message in p for p in problems), problems


def test_recipe_relative_scene_path(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "mini.yaml").write_text(
        SCENE_HEAD + "items:\n  - {name: onion, kind: Onion, at: counter}\nrobot: {at: counter}\n")
    recipe_path = tmp_path / "r.yaml"
    recipe_path.write_text("scene: ./sub/mini.yaml\nsteps:\n  - pick: {object: onion}\n")
    recipe = load_recipe(recipe_path)
    assert recipe.scene.name == "scene" and recipe.scene.items[0].name == "onion"


def test_inline_scene_errors_point_into_the_recipe(tmp_path: Path) -> None:
    path = tmp_path / "r.yaml"
    path.write_text("scene:\n  fixtures:\n    - {name: c, kind: Counter}\n"
                    "  items:\n    - {name: x, kind: Onion, at: nowhere}\n  robot: {at: c}\n"
                    "steps:\n  - pick: {object: x}\n")
    with pytest.raises(InputError) as caught:
        load_recipe(path)
    assert any(re.match(rf"{re.escape(str(path))}:5: item 'x' is at 'nowhere'", p)
               for p in caught.value.problems), caught.value.problems
