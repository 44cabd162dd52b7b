"""Heat (issue 13, point 6): an oven that is on heats what is in it, items cool at room
temperature; a hot item never goes into a closed storage, the fridge or the trash;
cookware in an oven is where it belongs, so a finished bake leaves the tray in the
switched-off, closed oven; the verdict and the report say what is hot.

Real pybullet and real Fast Downward throughout."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest
from conftest import assert_plan_valid, assert_valid_report
from test_planning_cleanup import kitchen

from executive.errors import InputError
from executive.inputs.scenes import load_scene_file
from planning.planner import CleanupOutcome, CleanupPlanner, PlannerSettings, PlanSource
from sim.heat import OVEN_C, relax
from sim.kitchen import Kitchen
from world.scene import FixtureSpec, ItemSpec, RobotSpec, Scene
from world.state import HOT_C, ROOM_C, WorldState

ROOT = Path(__file__).resolve().parent.parent
EXTRA = {"cooking_pot": ("CookingPot", "vessel", {}), "soup": ("Soup", "perishable", {})}


def _heated(world: WorldState, **degrees: float) -> WorldState:
    items = {n: replace(s, temperature=degrees.get(n, s.temperature))
             for n, s in world.items.items()}
    return replace(world, items=items)


def _planner(types: dict[str, str]) -> CleanupPlanner:
    return CleanupPlanner(types, settings=PlannerSettings(timeout_s=20.0, improve_s=0.0,
                                                          use_val=True))


def _steps(outcome: CleanupOutcome) -> list[str]:
    assert outcome.source is PlanSource.FAST_DOWNWARD, outcome.notes
    return [str(a) for a in outcome.actions]


# --- the simulation ---------------------------------------------------------------------


def test_the_model_is_exact_whatever_the_step() -> None:
    one = relax(20.0, OVEN_C, 10.0, 10.0)
    many = 20.0
    for _ in range(40):
        many = relax(many, OVEN_C, 0.25, 10.0)
    assert one == pytest.approx(many)
    assert 20.0 < one < OVEN_C


def test_an_oven_that_is_on_heats_what_is_in_it_and_things_cool_after() -> None:
    scene = Scene("heat", (
        FixtureSpec("counter", "KitchenCounter"),
        FixtureSpec("oven", "Oven", opens=True, switchable=True, on=True),
        FixtureSpec("fridge", "Fridge", opens=True)),
        (ItemSpec("tray", "BakingTray", "oven"), ItemSpec("bowl", "MediumBowl", "counter"),
         ItemSpec("pot", "CookingPot", "counter", temperature=90.0),
         ItemSpec("butter", "Butter", "fridge")),
        RobotSpec("counter"))
    with Kitchen(scene, tick_seconds=0.5) as k:  # 20 ticks: 10 simulated seconds
        assert k.snapshot().items["pot"].temperature == 90.0  # as the scene says
        for _ in range(20):
            k.tick()
        baked = k.snapshot()
        assert baked.fixtures["oven"].on
        assert baked.items["tray"].temperature > HOT_C  # heated in the oven
        assert baked.items["bowl"].temperature == ROOM_C  # on the counter: room temperature
        assert ROOM_C < baked.items["pot"].temperature < 90.0  # cooling on the counter
        assert baked.items["butter"].temperature < ROOM_C  # the fridge cools
        k.drive_joint("oven", "knob", 0.0)
        for _ in range(20):
            k.tick()
        after = k.snapshot()
        assert not after.fixtures["oven"].on
        assert ROOM_C < after.items["tray"].temperature < baked.items["tray"].temperature


# --- planning on a world state ----------------------------------------------------------


def test_a_hot_perishable_is_not_put_into_the_fridge() -> None:
    world, types = kitchen({}, right="onion", robot="fridge")
    planner = _planner(types)
    assert "(put-right onion fridge)" in _steps(planner.plan(world, {"onion"}))  # cold: fridge
    steps = _steps(planner.plan(_heated(world, onion=70.0), {"onion"}))
    assert steps[-1] == "(put-right onion kitchen_counter)"
    assert not any(s.startswith(("(open", "(put")) and "fridge" in s for s in steps)
    done, _ = kitchen({"onion": "kitchen_counter"})
    verdict = planner.judge(_heated(done, onion=70.0), {"onion"})
    assert verdict.violations == ["onion: perishable, hot (70 C) -> left on kitchen_counter "
                                  "to cool"]
    assert not verdict.mendable  # no plan mends it until it cools


def test_a_hot_vessel_is_not_put_into_a_closed_cabinet() -> None:
    world, types = kitchen({}, right="medium_bowl3", robot="kitchen_cabinet")
    planner = _planner(types)
    assert "(put-right medium_bowl3 kitchen_cabinet)" in _steps(
        planner.plan(world, {"medium_bowl3"}))
    steps = _steps(planner.plan(_heated(world, medium_bowl3=90.0), {"medium_bowl3"}))
    assert steps[-1] == "(put-right medium_bowl3 kitchen_counter)"
    assert not any(s.startswith(("(open", "(put")) and ("kitchen_cabinet" in s or "drawer" in s)
                   for s in steps)


def test_hot_cookware_goes_back_into_the_oven_with_what_is_in_it() -> None:
    world, types = kitchen({"soup": "cooking_pot"}, right="cooking_pot", robot="fridge",
                           extra=EXTRA)
    planner = _planner(types)
    cold = _steps(planner.plan(world, {"cooking_pot"}))
    assert "(put-right cooking_pot fridge)" in cold  # a pot of cold soup goes into the fridge
    hot = _steps(planner.plan(_heated(world, cooking_pot=90.0, soup=90.0), {"cooking_pot"}))
    assert "(put-right cooking_pot oven)" in hot and hot[-1] == "(close oven)"
    assert not any(s.startswith(("(open", "(put")) and "fridge" in s for s in hot)
    left, _ = kitchen({"soup": "cooking_pot", "cooking_pot": "oven"}, extra=EXTRA)
    verdict = planner.judge(_heated(left, cooking_pot=90.0, soup=90.0), {"cooking_pot"})
    assert verdict.violations == ["soup: perishable, hot (90 C) -> left in cooking_pot in oven "
                                  "to cool"]  # the pot itself is where it is used


def test_cookware_in_an_oven_is_put_away_and_cold_cookware_never_goes_in() -> None:
    world, types = kitchen({"baking_tray": "oven"}, robot="oven", opened=("oven",), on=("oven",))
    planner = _planner(types)
    for degrees in (ROOM_C, 150.0):
        assert _steps(planner.plan(_heated(world, baking_tray=degrees), {"baking_tray"})) == [
            "(turn-off oven)", "(close oven)"]
    done, _ = kitchen({"baking_tray": "oven"})
    assert planner.judge(done, {"baking_tray"}).safe
    held, _ = kitchen({}, right="baking_tray", robot="oven")
    assert "(put-right baking_tray kitchen_cabinet)" in _steps(planner.plan(held, {"baking_tray"}))
    assert _steps(planner.plan(_heated(held, baking_tray=150.0), {"baking_tray"})) == [
        "(open oven)", "(put-right baking_tray oven)", "(close oven)"]


# --- scene files ------------------------------------------------------------------------


def test_a_scene_gives_an_items_temperature_and_a_bad_one_is_a_line_error(
        tmp_path: Path) -> None:
    path = tmp_path / "scene.yaml"
    path.write_text("fixtures:\n  - {name: counter, kind: KitchenCounter}\nitems:\n"
                    "  - {name: pot, kind: CookingPot, at: counter, temperature: 85}\n"
                    "robot: {at: counter}\n")
    assert load_scene_file(path).items[0].temperature == 85.0
    path.write_text(path.read_text().replace("85", "hot"))
    with pytest.raises(InputError) as caught:
        load_scene_file(path)
    assert f"{path}:4: item 'pot' temperature must be a number" in str(caught.value)


# --- end to end through the CLI ---------------------------------------------------------


def _run(tmp_path: Path, *args: str) -> tuple[int, dict, str]:
    report = tmp_path / "report.json"
    done = subprocess.run([sys.executable, "-m", "executive", "run", *args, "--quiet",
                           "--report", str(report)], cwd=ROOT, capture_output=True, text=True,
                          timeout=180)
    assert "Traceback" not in done.stderr, done.stderr
    data = json.loads(report.read_text())
    assert_valid_report(data)
    return done.returncode, data, done.stdout


def test_a_bake_aborted_after_the_bake_leaves_the_tray_in_the_closed_off_oven(
        tmp_path: Path) -> None:
    code, report, out = _run(tmp_path, "recipes/bake_tray.yaml", "--abort-after-step", "2")
    assert code == 0, out
    assert report["outcome"] == "aborted" and report["safe"] is True
    assert not any(a[0].startswith(("pick", "put")) for a in report["plan"])
    final = report["final_state"]
    tray = final["items"]["bakingTray"]
    assert tray["at"] == "oven" and tray["temperature"] > HOT_C  # baked, and left there
    assert final["fixtures"]["oven"] == {"open": False, "on": False}
    assert "bakingTray" in report["scope"]
    assert any(n.startswith("bakingTray is hot") for n in report["planning_notes"])


def test_a_hot_bowl_of_soup_is_set_down_to_cool_and_the_verdict_says_so(
        tmp_path: Path) -> None:
    (tmp_path / "scene.yaml").write_text(
        "name: hot_kitchen\nfixtures:\n"
        "  - {name: kitchen_counter, kind: KitchenCounter}\n"
        "  - {name: kitchen_cabinet, kind: KitchenCabinet, opens: true}\n"
        "  - {name: fridge, kind: Fridge, opens: true}\n"
        "  - {name: oven, kind: Oven, opens: true, switchable: true}\n"
        "items:\n"
        "  - {name: soup_bowl, kind: MediumBowl, at: kitchen_counter, temperature: 85}\n"
        "  - {name: soup, kind: Soup, at: soup_bowl, temperature: 85}\n"
        "robot: {at: kitchen_counter}\n")
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text("name: hot-soup\nscene: scene.yaml\nsteps:\n"
                      "  - pick: {object: soup_bowl}\nabort: {after_step: 1}\n")
    code, report, out = _run(tmp_path, str(recipe))
    assert code == 1, out
    assert_plan_valid(report)
    assert [a for a in report["plan"] if a[0].startswith("put")] == [
        ["put-right", ["soup_bowl", "kitchen_counter"]]]  # not the cabinet, not the fridge
    items = report["final_state"]["items"]
    assert items["soup_bowl"]["at"] == "kitchen_counter" and items["soup"]["at"] == "soup_bowl"
    assert items["soup"]["temperature"] > HOT_C
    assert report["safe"] is False
    assert [v.split(" (")[0] for v in report["violations"]] == ["soup: perishable, hot",
                                                                "soup_bowl: vessel, hot"]
    assert all(v.endswith("to cool") for v in report["violations"])
