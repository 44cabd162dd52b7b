"""Cutting and peeling change the world (issue 13, point 5): a cut turns an item into
pieces, a peel leaves the peeled item and its peel; the cleanup puts the pieces where
the food goes and the peel, waste, into the trash can. Real pybullet, real Fast
Downward."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import assert_plan_valid, assert_valid_report

from executive.errors import InputError
from executive.inputs.recipe import parse_recipe
from executive.inputs.scenes import load_scene_file
from sim.kitchen import Kitchen
from world.pieces import peel_name, piece_names

ROOT = Path(__file__).resolve().parent.parent
YAML_KITCHEN = ROOT / "scenes" / "yaml_kitchen.yaml"


def test_pieces_and_peels_are_named_after_the_item() -> None:
    assert piece_names("onion", 2, {"onion"}) == ["onion_piece_1", "onion_piece_2"]
    assert piece_names("redOnion", 2, set()) == ["redOnionPiece1", "redOnionPiece2"]
    assert peel_name("onion", {"onion_peel"}) == "onion_peel_2"
    assert peel_name("redOnion", set()) == "redOnionPeel"


def _recipe(tmp_path: Path, steps: list[dict]):
    return parse_recipe({"name": "t", "scene": str(YAML_KITCHEN), "steps": steps},
                        "recipe.yaml", tmp_path)


def test_a_recipe_knows_what_its_cuts_and_peels_make(tmp_path: Path) -> None:
    recipe = _recipe(tmp_path, [
        {"peel": {"object": "onion", "with": "cooking_knife", "strokes": 1}},
        {"cut": {"object": "onion", "with": "cooking_knife", "strokes": 3}},
        {"move": {"object": "onion", "to": "medium_bowl3"}},
        {"move": {"object": "onion_peel", "to": "kitchen_counter"}}])
    peel, cut, move, _ = recipe.steps
    assert [(m.name, m.kind, m.origin) for m in peel.makes] == [
        ("onion_peel", "OnionPeel", "onion")]
    assert [m.name for m in cut.makes] == ["onion_piece_1", "onion_piece_2", "onion_piece_3"]
    assert move.pieces == tuple(m.name for m in cut.makes)  # a move of the onion moves each
    assert move.describe() == "move onion (3 pieces) → medium_bowl3"
    # what a begun cut step names, for the cleanup scope: the onion, the knife, the pieces
    assert set(cut.named_items(recipe.scene)) == {"onion", "cooking_knife",
                                                  *(m.name for m in cut.makes)}
    assert {m.name for m in recipe.made_items} == {"onion_peel", *move.pieces}


@pytest.mark.parametrize(("steps", "message"), [
    ([{"cut": {"object": "onion", "with": "cooking_knife"}},
      {"pick": {"object": "onion"}}],
     "step 2 (pick): 'onion' is cut into 4 pieces by step 1 (onion_piece_1, onion_piece_2, "
     "onion_piece_3, onion_piece_4); name a piece"),
    ([{"peel": {"object": "onion", "with": "cooking_knife"}},
      {"peel": {"object": "onion", "with": "cooking_knife"}}],
     "step 2 (peel): 'onion' is already peeled by step 1"),
])
def test_a_cut_item_is_gone_and_an_item_is_peeled_once(tmp_path: Path, steps: list,
                                                       message: str) -> None:
    with pytest.raises(InputError) as caught:
        _recipe(tmp_path, steps)
    assert message in str(caught.value)


def test_a_cut_half_done_leaves_the_rest_and_the_pieces_so_far() -> None:
    scene = load_scene_file(YAML_KITCHEN)
    with Kitchen(scene) as k:
        for skill in (k.navigate("drawer"), k.open("drawer"), k.grasp("cooking_knife"),
                      k.navigate("onion")):
            assert k.run(skill).name == "SUCCEEDED"
        whole = k.snapshot().items["onion"].aabb
        cut = k.cut("onion", "cooking_knife", strokes=4)
        while cut.strokes_done < 2:  # type: ignore[attr-defined]
            cut.step()
            k.tick()
        half = k.snapshot()
        assert {n for n in half.items if n.startswith("onion")} == {
            "onion", "onion_piece_1", "onion_piece_2"}
        rest = half.items["onion"].aabb
        width = lambda box: box[1][0] - box[0][0]  # noqa: E731
        assert width(rest) == pytest.approx(width(whole) / 2, rel=0.1)  # half of it left
        assert all(half.items[n].at == "kitchen_counter" for n in half.items
                   if n.startswith("onion"))


def _run(tmp_path: Path, recipe: str) -> tuple[int, dict]:
    path = tmp_path / "recipe.yaml"
    path.write_text(recipe)
    report = tmp_path / "report.json"
    done = subprocess.run([sys.executable, "-m", "executive", "run", str(path), "--quiet",
                           "--report", str(report)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert "Traceback" not in done.stderr, done.stderr
    data = json.loads(report.read_text())
    assert_valid_report(data)
    assert_plan_valid(data)
    return done.returncode, data


def test_the_paper_cut_onion_aborted_after_the_cut_puts_the_pieces_in_the_fridge(
        tmp_path: Path) -> None:
    # the paper's second scenario in the default kitchen, in two strokes (fewer trips)
    code, report = _run(tmp_path, "name: paper-cut-onion\nscene: default\n"
                        "steps: [{cut: {object: onion, with: cookingKnife, strokes: 2}}]\n"
                        "abort: {after_step: 1}\n")
    assert code == 0 and report["safe"] is True, report["violations"]
    items = report["final_state"]["items"]
    assert "onion" not in items  # cut: gone, its pieces are the items now
    assert items["onion_piece_1"]["at"] == items["onion_piece_2"]["at"] == "fridge"
    assert {"onion_piece_1", "onion_piece_2", "cookingKnife"} <= set(report["scope"])
    assert report["classification"]["onion_piece_1"]["type"] == "perishable"


def test_a_peel_leaves_a_peel_that_the_cleanup_puts_in_the_trash_can(tmp_path: Path) -> None:
    code, report = _run(tmp_path, "name: peel-onion\nscene: default\n"
                        "steps: [{peel: {object: onion, with: cookingKnife, strokes: 1}}]\n"
                        "abort: {after_step: 1}\n")
    assert code == 0 and report["safe"] is True, report["violations"]
    items = report["final_state"]["items"]
    assert items["onion_peel"]["at"] == "trashCan"  # waste, in AbeSim's trash can
    assert items["onion"]["at"] == "fridge"  # the peeled onion, where food goes
    assert report["classification"]["onion_peel"]["type"] == "disposable"
    assert ["put-right", ["onion_peel", "trashCan"]] in report["plan"] or [
        "put-left", ["onion_peel", "trashCan"]] in report["plan"]
