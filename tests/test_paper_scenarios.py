"""The paper's two scenarios end to end: real pybullet, real Fast Downward,
plans checked by VAL, the final state read back from the simulation."""

from __future__ import annotations

import re

import pytest
from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import recipe, run_quietly, show_snapshots

from planning.problem import problem_from_pddl


def test_scenario_1_fetch_bowl_aborted_while_carried(capsys: pytest.CaptureFixture[str]) -> None:
    result = run_quietly(recipe("paper_fetch_bowl"), improve_s=0.5)  # the run's default
    show_snapshots(capsys, result, "paper scenario 1")
    report = result.report
    assert_valid_report(report)
    problem = report["problem_pddl"]
    assert problem_from_pddl(problem).objects["mediumbowl3"] == "vessel"
    assert re.search(r"\(holding-(left|right) mediumbowl3\)", problem), problem
    assert report["abort"]["source"] == "script" and report["abort"]["during_step"] == 1
    puts = [(name, args) for name, args in report["plan"] if name.startswith("put")]
    assert len(puts) == 1 and puts[0][1][0] == "mediumBowl3"
    assert puts[0][1][1] == "kitchenCabinet"  # vessels belong in the cabinet
    assert len(report["plan_explanations"]) == len(report["plan"])
    assert_plan_valid(report)
    final = report["final_state"]
    assert final["robot"]["left"] is None and final["robot"]["right"] is None
    assert final["items"]["mediumBowl3"]["at"] == "kitchenCabinet"  # its shelf, in AbeSim's
    assert final["fixtures"]["fridge"]["open"] is False
    assert report["outcome"] == "aborted" and report["safe"] is True
    assert result.exit_code == 0
    labels = [label for label, _ in result.snapshots]
    assert labels[:4] == ["start", "abort landed", "preempted", "cleanup inserted"]
    assert labels[-1] == "end"
    events = dict((name, tick) for tick, name in report["events"])
    # the tree kept ticking while Fast Downward planned in its worker
    assert events["cleanup inserted"] > events["preempted"] == report["abort"]["requested_tick"]


def test_scenario_2_cut_onion_aborted_with_knife_in_hand(
        capsys: pytest.CaptureFixture[str]) -> None:
    result = run_quietly(recipe("paper_cut_onion"), improve_s=0.5)  # the run's default
    show_snapshots(capsys, result, "paper scenario 2")
    report = result.report
    assert_valid_report(report)
    problem = report["problem_pddl"]
    objects = problem_from_pddl(problem).objects
    assert objects["cookingknife"] == "utensil" and objects["onion"] == "perishable"
    assert re.search(r"\(holding-(left|right) cookingknife\)", problem)
    assert "(at onion kitchencounter)" in problem
    plan = [(name, args) for name, args in report["plan"]]
    # AbeSim's kitchen has no drawer: the knife goes back where AbeSim keeps utensils
    assert ("put-right", ["cookingKnife", "kitchenCabinet"]) in plan
    assert any(name.startswith("pick") and args == ["onion", "kitchenCounter"]
               for name, args in plan)
    assert any(name.startswith("put") and args == ["onion", "fridge"] for name, args in plan)
    assert ("open", ["fridge"]) in plan and ("close", ["fridge"]) in plan
    explained = "\n".join(report["plan_explanations"])
    assert "onion is perishable (onion.n.03 > vegetable.n.01 " in explained
    assert "belongs in the fridge" in explained
    assert "cookingKnife is a utensil" in explained and "kitchenCabinet" in explained
    assert_plan_valid(report)
    final = report["final_state"]
    assert final["items"]["onion"]["at"] == "fridge"
    assert final["items"]["cookingKnife"]["at"] == "kitchenCabinet"
    assert final["fixtures"]["fridge"]["open"] is False
    assert final["robot"]["left"] is None and final["robot"]["right"] is None
    assert report["safe"] is True and result.exit_code == 0
    assert report["timings_ms"]["abort_to_plan"] > 0


def _png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_snapshots_are_written_as_text_and_pictures(tmp_path) -> None:
    import shutil

    assert shutil.which("dot"), "Graphviz's dot is needed for tree pictures (see README)"
    result = run_quietly(recipe("paper_fetch_bowl"), snapshots=tmp_path)
    assert result.report["safe"] is True
    stems = ["01-start", "02-abort-landed", "03-preempted", "04-cleanup-inserted", "05-end"]
    for stem in stems:
        assert (tmp_path / f"{stem}.txt").read_text().startswith("[-] kitchen executive")
        width, height = _png_size(tmp_path / f"{stem}.png")
        assert width > 400 and height > 200
        assert (tmp_path / f"{stem}.svg").read_text().lstrip().startswith("<?xml")
    assert (tmp_path / "02-abort-landed.png").read_bytes() != (
        tmp_path / "05-end.png").read_bytes()
    for name in ("kitchen-start", "kitchen-abort", "kitchen-end"):
        assert _png_size(tmp_path / f"{name}.png") == (480, 360)
    assert (tmp_path / "kitchen-start.png").read_bytes() != (
        tmp_path / "kitchen-end.png").read_bytes()
