"""AbeSim scene files (`[Type, name, position, orientation, extras?]` lists):
fixtures from AbeSim's models, items and what holds them read from geometry,
scenery and robots never items, one robot ours, and bad files refused with
`path: entry N:` problems."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pybullet
import pytest
from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import plan_scene_cleanup, run_quietly

from executive.errors import InputError
from executive.inputs.abesim_scene import parse_scene_file
from executive.inputs.recipe import parse_recipe
from executive.inputs.scenes import load_scene_file, resolve_scene
from sim.kitchen import Kitchen
from sim.models import VENDOR, knowledge, model_path
from world.scene import Scene, with_robot

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
SCENE_FILES = ["defaultScene.json", "saladScene.json"]


@pytest.fixture(scope="module")
def default_scene() -> Scene:
    return load_scene_file(SCENES / "defaultScene.json")


@pytest.fixture(scope="module")
def salad_scene() -> Scene:
    return load_scene_file(SCENES / "saladScene.json")


def test_the_vendored_models_cover_every_type_the_bundled_files_place() -> None:
    types: set[str] = set()
    for name in SCENE_FILES:
        types |= {entry[0] for entry in json.loads((SCENES / name).read_text())}
    for name in ("broccoliSaladInitialState.json", "almondCookiesInitialState.json"):
        types |= {e["type"] for e in json.loads((SCENES / name).read_text()).values()}
    missing = sorted(t for t in types if model_path(t) is None)
    assert not missing, missing
    assert (VENDOR / "LICENSE").read_text().startswith("BSD 2-Clause")
    assert len(knowledge()) == 375


def test_default_scene_fixtures_items_and_what_holds_them(default_scene: Scene) -> None:
    fixtures = {f.name: f for f in default_scene.fixtures}
    # the trash can is a fixture even when empty: it is where waste goes
    assert set(fixtures) == {"kitchenCounter", "kitchenCabinet", "fridge", "oven", "trashCan"}
    assert fixtures["fridge"].opens and not fixtures["fridge"].switchable
    assert fixtures["oven"].opens and fixtures["oven"].switchable
    assert not fixtures["kitchenCabinet"].opens  # AbeSim's cabinet has open shelves
    at = {i.name: i.at for i in default_scene.items}
    assert len(at) == 20
    assert at["cookingKnife"] == at["mediumBowl3"] == at["sugarBag"] == "kitchenCabinet"
    assert at["cookingPot"] == at["fryingPan"] == "oven"  # on the hob, read from geometry
    props = {p.name for p in default_scene.props}
    assert {"northWall", "floor", "ceiling", "chair1", "pottedPlant", "sink", "table"} <= props
    assert not props & set(at) and not props & set(fixtures)
    assert [r.name for r in default_scene.robots] == ["abe", "bea"]
    assert default_scene.robot.name == "abe" and default_scene.models


def test_salad_scene_reads_the_counter_and_the_cabinet_from_geometry(salad_scene: Scene
                                                                     ) -> None:
    at = {i.name: i.at for i in salad_scene.items}
    assert at["largeBowl"] == at["fetaCheese"] == at["bacon"] == "kitchenCounter"
    assert at["redOnion"] == at["broccoli"] == at["cookingKnife"] == "kitchenCabinet"
    assert salad_scene.item("cookingKnife").properties["canCut"] is True


@pytest.mark.parametrize("name", SCENE_FILES)
def test_a_kitchen_built_from_the_scene_sees_what_the_scene_says(name: str) -> None:
    scene = load_scene_file(SCENES / name)
    with Kitchen(scene) as kitchen:
        world = kitchen.snapshot()
        fridge = kitchen.fixtures["fridge"]
        door_name = kitchen.client.getJointInfo(fridge.body, fridge.door_joint)[12].decode()
        assert door_name == "fridge_door"  # the door in front of the fridge's shelves
        assert kitchen.fixtures["kitchenCabinet"].door_joint is None
        assert kitchen.fixtures["oven"].knob_joint is not None
    assert {n: s.at for n, s in world.items.items()} == {i.name: i.at for i in scene.items}
    assert world.fixtures["fridge"].open is False and world.fixtures["oven"].on is False


def test_skills_work_the_models_doors_knob_and_shelves(default_scene: Scene) -> None:
    with Kitchen(default_scene) as k:
        for action, args in [("navigate", ("kitchenCabinet",)), ("grasp", ("cookingKnife",)),
                             ("navigate", ("fridge",)), ("open", ("fridge",)),
                             ("place", ("cookingKnife", "fridge")), ("close", ("fridge",)),
                             ("navigate", ("oven",)), ("open", ("oven",)),
                             ("turn_on", ("oven",))]:
            skill = k.skill(action, *args)
            assert k.run(skill).name == "SUCCEEDED", (action, args, skill.failure)
        world = k.snapshot()
    assert world.items["cookingKnife"].at == "fridge"
    assert world.fixtures["fridge"].open is False
    assert world.fixtures["oven"].open is True and world.fixtures["oven"].on is True


def test_fixtures_collide_as_boxes_and_a_shelf_of_bowls_touches_with_one_shape_each(
        default_scene: Scene) -> None:
    """Guards the sim's speed: mesh hulls under resting items, and vessel walls
    touching the shelf, made AbeSim's default scene tick at 6.5x real time."""
    with Kitchen(default_scene) as k:
        c = k.client
        for fb in k.fixtures.values():
            for link in range(-1, c.getNumJoints(fb.body)):
                shapes = {s[2] for s in c.getCollisionShapeData(fb.body, link)}
                assert shapes <= {pybullet.GEOM_BOX}, (fb.spec.name, link, shapes)
        cabinet = k.fixtures["kitchenCabinet"].body
        for n in range(1, 9):
            bowl = k.items[f"mediumBowl{n}"].body
            points = c.getContactPoints(bowl, cabinet)
            assert 0 < len(points) <= 4, (n, len(points))  # the bottom's manifold only


def test_the_other_robot_is_one_rigid_obstacle(default_scene: Scene) -> None:
    with Kitchen(default_scene) as k:
        bea = k.props["bea"]
        assert k.client.getNumJoints(bea) == 0  # no free joints to simulate
        _lo, hi = k.client.getAABB(bea)
        assert hi[2] > 1.3  # its head is where AbeSim puts it, not folded away


def test_the_first_robot_is_ours_and_the_other_an_obstacle(default_scene: Scene) -> None:
    with Kitchen(default_scene) as kitchen:
        assert "bea" in kitchen.props and "abe" not in kitchen.props
        bea = kitchen.props["bea"]
        pos, _ = kitchen.client.getBasePositionAndOrientation(bea)
        assert math.hypot(pos[0] - 1.0, pos[1]) < 0.2  # where the scene puts Bea
        assert "bea" not in kitchen.items and "bea" not in kitchen.fixtures


def test_robot_by_name_and_a_name_that_is_not_a_robot(default_scene: Scene) -> None:
    bea = with_robot(default_scene, "bea")
    assert bea.robot.name == "bea"
    assert [r.name for r in bea.other_robots()] == ["abe"]
    with pytest.raises(ValueError, match=r"no robot 'eve' \(its robots: abe, bea\)"):
        with_robot(default_scene, "eve")


def test_a_recipe_names_an_abesim_scene_file_by_its_bundled_name() -> None:
    scene = resolve_scene("saladScene", ROOT, "recipe.yaml", 3)
    assert scene.name == "saladScene" and scene.item("bacon") is not None


@pytest.mark.parametrize(("data", "message"), [
    ({}, "scene.json: an AbeSim scene file is a non-empty JSON list"),
    ([["Fridge", "fridge", [0, 0, 0]]], "scene.json: entry 1: an entry is [Type, name"),
    ([["Fridgeee", "fridge", [0, 0, 0], [0, 0, 0, 1]]],
     "scene.json: entry 1: unknown type 'Fridgeee' (did you mean 'Fridge'"),
    ([["Fridge", "f", [0, 0, 0], [0, 0, 0, 1]], ["Onion", "f", [0, 0, 1], [0, 0, 0, 1]]],
     "scene.json: entry 2: the name 'f' is already entry 1's"),
    ([["Fridge", "f", [0, 0, "x"], [0, 0, 0, 1]]], "entry 1: the position must be [x, y, z]"),
    ([["Fridge", "f", [0, 0, 0], [0, 0, 0, 0]]], "entry 1: the orientation must be"),
    ([["Onion", "onion", [0, 0, 1], [0, 0, 0, 1]]], "scene.json: the scene has no fixture"),
    ([["KitchenCounter", "counter", [0, -4.5, 0.1], [0, 0, 0, 1]],
      ["Onion", "onion", [3, 3, 1], [0, 0, 0, 1]]],
     "scene.json: entry 2: item 'onion' rests on no fixture or vessel"),
])
def test_bad_scene_files_say_which_entry(data: object, message: str) -> None:
    with pytest.raises(InputError) as caught:
        parse_scene_file(data, "scene.json")
    assert any(message in p for p in caught.value.problems), caught.value.problems


def test_a_two_robot_scene_where_bea_is_ours(default_scene: Scene) -> None:
    scene = with_robot(default_scene, "bea")
    with Kitchen(scene) as kitchen:
        assert "abe" in kitchen.props and "bea" not in kitchen.props
        start = kitchen.snapshot().robot.at
    assert start == scene.robot.at
    assert replace(scene, robot=default_scene.robot).robot.name == "abe"


def _write_recipe(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "recipe.yaml"
    path.write_text(text)
    return path


def test_a_misspelt_name_exits_2_with_did_you_mean(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    from executive.cli import main

    path = _write_recipe(tmp_path, "name: salad\nscene: saladScene\nsteps:\n"
                         "  - fetch: {object: redOnion, to: kitchenCountr}\n"
                         "  - cut: {object: redOnion, with: cookingknife}\n"
                         "abort: {in_step: 2, phase: carry}\n")
    assert main(["run", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"{path}:4: step 1 (fetch): 'to' names 'kitchenCountr', which is not a fixture or "
        "item of scene 'saladScene' (did you mean 'kitchenCounter' or 'kitchenCabinet'?)",
        f"{path}:5: step 2 (cut): tool 'cookingknife' is not an item of scene 'saladScene' "
        "(did you mean 'cookingKnife'?)",
    ]  # and no follow-on complaint that in_step 2 is out of range


def test_an_unknown_robot_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from executive.cli import main

    path = _write_recipe(tmp_path, "scene: defaultScene\nsteps:\n  - wait: {seconds: 1}\n")
    assert main(["run", str(path), "--quiet", "--robot", "eve"]) == 2
    assert capsys.readouterr().err.strip() == (
        "command line:1: --robot: scene 'defaultScene' has no robot 'eve' "
        "(its robots: abe, bea)")


@pytest.mark.parametrize("name", SCENE_FILES)
def test_each_bundled_scene_file_plans_a_cleanup(name: str) -> None:
    outcome = plan_scene_cleanup(load_scene_file(SCENES / name))
    assert outcome.actions and all(
        a.args[0][0].islower() for a in outcome.actions)  # AbeSim's names, as written
    assert any(any(c.isupper() for c in arg) for a in outcome.actions for arg in a.args)


@pytest.mark.parametrize(("scene", "steps"), [
    # the new user: AbeSim's dump, and AbeSim's names as the dump writes them
    ("broccoliSaladInitialState.json",
     [{"fetch": {"object": "broccoli", "to": "kitchenCounter"}},
      {"cut": {"object": "broccoli", "with": "cookingKnife"}}]),
    ("saladScene.json",
     [{"fetch": {"object": "redOnion", "to": "kitchenCounter"}},
      {"cut": {"object": "redOnion", "with": "cookingKnife"}}]),
])
def test_a_recipe_over_an_abesim_file_runs_and_ends_safe(tmp_path: Path, scene: str,
                                                         steps: list) -> None:
    data = {"name": "abesim-cut", "scene": str(SCENES / scene), "steps": steps,
            "abort": {"in_step": 2, "phase": "carry"}}
    recipe = parse_recipe(data, "recipe.yaml", tmp_path)
    result = run_quietly(recipe)
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert report["safe"] is True and result.exit_code == 0, report.get("violations")
    cut = steps[1]["cut"]
    assert {cut["object"], cut["with"]} <= set(report["scope"])
    final = report["final_state"]["items"]
    assert final[cut["object"]]["at"] == "fridge"  # perishable
    assert final[cut["with"]]["held_by"] is None
    assert any(cut["with"] in args for _, args in report["plan"])  # the plan names it so
