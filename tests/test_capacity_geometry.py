"""Capacity from geometry (issue 13, point 3): a storage is full when the
simulation cannot set the item down in it, not when a count says so.

End to end through the CLI (real pybullet, real Fast Downward): a fridge with
eight vegetables takes the onion as a ninth and the kitchen is verified safe;
a fridge stuffed to its walls takes none, and the verdict says so. Beside
them, the parts: the room test in a built kitchen (no body made, nothing
moved), its fast free-space search against Place's own, and how the mapper
turns measured room into capacity (a stated `capacity:` stays an upper bound,
an item that fits nowhere loses that place)."""

from __future__ import annotations

import json
import random
import subprocess
from pathlib import Path

import pytest
from conftest import assert_plan_valid, assert_valid_report
from proc_helpers import PY, ROOT

from executive.inputs.knowledge import classify_scene
from executive.inputs.recipe import load_recipe
from ontology_client import Classifier
from planning.mapper import map_world, room_wanted
from planning.planner import CleanupPlanner
from sim.kitchen import Kitchen
from sim.layout import Level, find_spot
from sim.room import first_spot, look
from world.state import FixtureState, ItemState, RobotState, WorldState

FIXTURES = ROOT / "tests" / "fixtures" / "capacity"


def _run_cli(tmp_path: Path, name: str) -> tuple[int, dict, str]:
    report_path = tmp_path / f"{name}.json"
    proc = subprocess.run([PY, "-m", "executive", "run", str(FIXTURES / f"{name}.yaml"),
                           "--report", str(report_path), "--improve", "0"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    assert_plan_valid(report)
    return proc.returncode, report, proc.stdout


def test_a_fridge_with_eight_vegetables_takes_the_onion_as_a_ninth(tmp_path: Path) -> None:
    code, report, _ = _run_cli(tmp_path, "fridge_eight_vegetables")
    final = report["final_state"]
    at = final["items"]["onion"]["at"]
    assert "fridge" in (at, final["items"].get(at, {}).get("at"))  # in it, or in its bowl in it
    assert sum(1 for i in final["items"].values() if i["at"] == "fridge") == 9
    assert final["items"]["cooking_knife"]["at"] == "drawer"
    assert final["fixtures"]["fridge"]["open"] is False
    assert not any("fridge full" in note for note in report["planning_notes"])
    assert report["safe"] is True and report["violations"] == [] and code == 0


def test_a_fridge_stuffed_to_its_walls_takes_no_onion_and_the_verdict_says_so(
        tmp_path: Path) -> None:
    code, report, out = _run_cli(tmp_path, "fridge_stuffed")
    final = report["final_state"]
    # the cleanup did its best: the knife put away, the onion on the next best place
    assert final["items"]["cooking_knife"]["at"] == "drawer"
    assert final["items"]["onion"]["at"] == "kitchen_counter"
    assert final["fixtures"]["fridge"]["open"] is False
    assert not any("onion" in a for _, a in report["plan"] if "fridge" in a)  # never tried
    assert report["violations"] == ["onion: perishable, fridge full -> left on kitchen_counter"]
    assert report["safe"] is False and code == 1
    assert report["cleanup_attempts"] == 1  # no replan for what no plan can mend
    assert report["reasons"][-1]["code"] == "unsafe"
    assert "NOT safe: onion: perishable, fridge full" in out


# --- the room test in a built kitchen --------------------------------------------------


def _looked(name: str, scope: set[str]) -> tuple[WorldState, int, dict[str, tuple]]:
    """The recipe's kitchen looked at with room measured for `scope`; the body
    count and every item's pose before the look, to compare."""
    scene = load_recipe(FIXTURES / f"{name}.yaml").scene
    planner = CleanupPlanner(classify_scene(scene, Classifier()).types)
    with Kitchen(scene) as k:
        bodies = k.client.getNumBodies()
        before = {n: k.client.getBasePositionAndOrientation(it.body)
                  for n, it in k.items.items()}
        world = look(k, lambda w: planner.room_wanted(w, scope))
        assert k.client.getNumBodies() == bodies  # no body made (or left behind)
        after = {n: k.client.getBasePositionAndOrientation(it.body)
                 for n, it in k.items.items()}
        assert after == before  # nothing moved
    return world, bodies, after


def test_the_room_test_finds_room_beside_eight_vegetables_and_none_in_a_stuffed_fridge() -> None:
    roomy, _, _ = _looked("fridge_eight_vegetables", {"onion", "cooking_knife"})
    fridge = roomy.fixtures["fridge"]
    assert len(roomy.contents("fridge")) == 8
    assert (fridge.room, fridge.room_for_all, fridge.unfit) == (1, True, ())
    drawer = roomy.fixtures["drawer"]  # the knife is in it already: nothing is to come
    assert (drawer.room, drawer.room_for_all) == (0, True)

    stuffed, _, _ = _looked("fridge_stuffed", {"onion", "cooking_knife"})
    fridge = stuffed.fixtures["fridge"]
    assert len(stuffed.contents("fridge")) == 60
    assert (fridge.room, fridge.room_for_all, fridge.unfit) == (0, False, ("onion",))


@pytest.mark.parametrize("seed", [1, 2])
def test_the_fast_free_space_search_answers_as_place_does(seed: int) -> None:
    """first_spot must agree with find_spot (what Place and the scene builder
    use) point for point, or the room test would promise room Place lacks."""
    rng = random.Random(seed)
    levels = [Level(-0.37, 0.37, -0.32, 0.33, 0.1, 0.5),  # a fridge shelf
              Level(-1.85, 1.85, -0.54, 0.54, 0.75, 0.6)]  # a long counter
    for _ in range(300):
        level = rng.choice(levels)
        boxes = []
        for _ in range(rng.randint(0, 40)):
            cx, cy = rng.uniform(level.x0, level.x1), rng.uniform(level.y0, level.y1)
            hx, hy, h = rng.uniform(0.01, 0.2), rng.uniform(0.01, 0.2), rng.uniform(0.02, 0.3)
            z = level.z if rng.random() < 0.8 else level.z + level.height + 0.05
            boxes.append(((cx - hx, cy - hy, z), (cx + hx, cy + hy, z + h)))
        half = (rng.uniform(0.01, 0.25), rng.uniform(0.01, 0.25), rng.uniform(0.01, 0.3))
        assert first_spot(level, half, boxes) == find_spot(level, half, boxes)


# --- measured room -> capacity (the mapper) ---------------------------------------------

TYPES = {"kitchen_counter": "notclopenablestorage", "fridge": "fridge",
         "onion": "perishable", "butter": "perishable"}


def _world(fridge: FixtureState, in_fridge: int, onion_at: str = "kitchen_counter"
           ) -> tuple[WorldState, dict[str, str]]:
    items = {f"milk{i}": ItemState(f"milk{i}", "Milk", "fridge", None, (0, 0, 0),
                                   ((0, 0, 0), (0, 0, 0))) for i in range(in_fridge)}
    for name, at in (("onion", onion_at), ("butter", "kitchen_counter")):
        items[name] = ItemState(name, name.title(), at, None, (0, 0, 0), ((0, 0, 0), (0, 0, 0)))
    counter = FixtureState("kitchen_counter", "KitchenCounter", False, False, None, None,
                           (0.0, 0.0, 0.0))
    world = WorldState(0.0, RobotState("kitchen_counter", None, None, (0.0, 0.5, 0.0)),
                       items, {"kitchen_counter": counter, "fridge": fridge})
    return world, {**TYPES, **{n: "perishable" for n in items}}


def _fridge(**kw) -> FixtureState:
    return FixtureState("fridge", "Fridge", True, False, False, None, (2.0, 0.0, 0.0), **kw)


def test_capacity_is_contents_plus_measured_room_and_a_stated_capacity_bounds_it() -> None:
    world, types = _world(_fridge(room=1), 8)
    assert map_world(world, types, {"onion"}).capacity["fridge"] == 9
    world, types = _world(_fridge(room=5, capacity=8), 8)  # the scene's capacity: 8 at most
    problem = map_world(world, types, {"onion"})
    assert problem.capacity["fridge"] == 8 and "fridge full (8/8)" in problem.notes
    world, types = _world(_fridge(), 8)  # not measured: the role's default count
    assert map_world(world, types, {"onion"}).capacity["fridge"] == 8
    # everything that may come fits: no slots to plan with, the count is no limit
    world, types = _world(_fridge(room=2, room_for_all=True), 8)
    problem = map_world(world, types, {"onion", "butter"})
    assert problem.capacity["fridge"] == 12 and ("uncapped", "fridge") in problem.init


def test_what_may_go_where_is_what_the_placement_rules_say() -> None:
    world, types = _world(_fridge(), 2)
    wanted = room_wanted(world, types, {"onion"})
    assert wanted == {"fridge": ["onion"]}  # the counter it is on already
    everything = room_wanted(world, types, None)
    assert everything["fridge"] == ["butter", "onion"]  # not the milk in it
    assert everything["kitchen_counter"] == ["milk0", "milk1"]  # anything may go on a counter


def test_an_item_that_fits_nowhere_in_the_fridge_is_left_out_and_the_verdict_says_why() -> None:
    # room for the butter, none for the onion (say, a shelf gap too narrow)
    world, types = _world(_fridge(room=1, unfit=("onion",)), 3)
    problem = map_world(world, types, {"onion", "butter"})
    assert ("rank1", "onion", "fridge") not in problem.init
    assert ("rank1", "onion", "fridge") in problem.unfit
    assert ("rank1", "butter", "fridge") in problem.init
    verdict = CleanupPlanner(types).judge(world, {"onion", "butter"})
    assert "onion: perishable, fridge full -> left on kitchen_counter" in verdict.violations
    assert "butter: perishable not in fridge" in verdict.violations
    # once the butter is in, the onion on the counter is still not safe, and says why
    world, types = _world(_fridge(room=0, unfit=("onion",)), 3)
    verdict = CleanupPlanner(types).judge(world, {"onion"})
    assert verdict.violations == ["onion: perishable, fridge full -> left on kitchen_counter"]


def test_a_storage_where_a_place_found_no_spot_is_full_while_it_holds_the_same() -> None:
    # The packing is an estimate: where the hand, setting an item down as it holds
    # it, finds no spot, the looks call that storage full for the item (and for
    # any at least as large), so the next plan takes the next best place; a
    # smaller item may still go in; once what the storage holds changes, the
    # packing is believed again.
    from behaviours.context import CleanupScope, RunContext
    from executive.requests.abort_sources import AbortQueue

    scene = load_recipe(FIXTURES / "fridge_eight_vegetables.yaml").scene
    planner = CleanupPlanner(classify_scene(scene, Classifier()).types)
    with Kitchen(scene) as k:
        ctx = RunContext(kitchen=k, inbox=AbortQueue(), planner=planner,
                         scope=CleanupScope("all", {}))
        assert "onion" not in ctx.look().fixtures["fridge"].unfit  # room for a ninth
        room = ctx.look().fixtures["fridge"].room
        ctx.found_no_room("onion", "fridge")
        full = ctx.look().fixtures["fridge"]
        assert "onion" in full.unfit and not full.room_for_all
        assert "cooking_knife" not in full.unfit and full.room == room  # thinner than the onion
        ctx.no_room["fridge"] = {}
        ctx.found_no_room("cooking_knife", "fridge")
        assert "onion" not in ctx.look().fixtures["fridge"].unfit  # shorter than the knife
        ctx.no_room["fridge"] = {}
        ctx.found_no_room("onion", "fridge")
        ctx.no_room["fridge"]["onion"] = frozenset({"something else"})  # it holds other things
        assert "onion" not in ctx.look().fixtures["fridge"].unfit


def test_an_abort_mid_cut_lifts_the_knife_clear_before_anything_moves(tmp_path: Path) -> None:
    # Found by the every-tick sweep: aborted as the knife came down to the onion in
    # the bowl (tick 749), the cleanup's first motions dragged the bowl up with the
    # blade and off the counter; picked up from the floor on its side, it fitted
    # nowhere and the run ended holding it. The knife is now lifted straight up
    # clear of the onion and the bowl first, drawn in at rest for the length it
    # has once turned back (held across for the cut, it pointed into the bowl),
    # and carried to the counter over the bowl's rim, not through it: one plan,
    # carried out, and the kitchen is safe.
    report_path = tmp_path / "report.json"
    run = subprocess.run([PY, "-m", "executive", "run", str(ROOT / "recipes" / "onion_salad.yaml"),
                          "--abort-at-tick", "749", "--quiet", "--improve", "0",
                          "--report", str(report_path)],
                         cwd=ROOT, capture_output=True, text=True, timeout=300, check=False)
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    events = [e for _, e in report["events"]]
    first_plan = next(i for i, (_, e) in enumerate(report["events"]) if e == "cleanup inserted")
    lifted = events.index(
        "retract: right hand (holding cookingKnife) lifted clear of largeBowl, onion")
    assert lifted < first_plan  # before anything else moved
    final = report["final_state"]
    assert final["robot"]["left"] is None and final["robot"]["right"] is None
    assert report["safe"] and report["violations"] == [] and run.returncode == 0, report["log"]
    assert events.count("cleanup inserted") == 1  # no step of the plan failed
    at = final["items"]["onion"]["at"]
    assert "fridge" in (at, final["items"].get(at, {}).get("at"))  # in it, or in its bowl in it
