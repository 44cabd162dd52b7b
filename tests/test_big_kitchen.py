"""Kitchens bigger than AbeSim's walls (issue 17, point 5): any number of
fixtures gets a place in front of which the robot can stand, the room and its
floor grow to hold them, a 40-fixture YAML kitchen runs in the real
simulation and tree, and a scene whose own poses block each other is bad
input (exit 2, the fixture and why), never a traceback."""

from __future__ import annotations

import itertools
import math
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from executive.cli import main
from sim.floor_plan import DEFAULT_ROOM, plan_floor
from sim.layout import SceneLayoutError, fixture_geometry
from tests.conftest import ROOT, assert_plan_valid, assert_valid_report
from world.scene import FixtureSpec

sys.path.insert(0, str(ROOT))  # benchmarks/ are scripts in the repository
from benchmarks.generated_scenes import yaml_kitchen

ROLES = ("counter", "fridge", "cabinet", "drawer")


def _specs(scene: dict[str, Any]) -> list[FixtureSpec]:
    return [FixtureSpec(f["name"], f["kind"], opens=bool(f.get("opens"))) for f in
            scene["fixtures"]]


@pytest.mark.parametrize("items", [100, 400])
def test_every_fixture_of_a_big_kitchen_has_a_free_place_to_stand(items: int) -> None:
    specs = _specs(yaml_kitchen(items))
    assert len(specs) == items // 10 * 4
    geoms = {s.name: fixture_geometry(s) for s in specs}
    plan = plan_floor(specs, geoms)
    x0, x1, y0, y1 = plan.room
    assert (x1 - x0) * (y1 - y0) > 1.5 * (DEFAULT_ROOM[1] - DEFAULT_ROOM[0]) * (
        DEFAULT_ROOM[3] - DEFAULT_ROOM[2])  # the room grew
    assert set(plan.poses) == {s.name for s in specs}
    boxes = {n: geoms[n].footprint(p) for n, p in plan.poses.items()}  # zones included
    names = sorted(boxes)
    for i, a in enumerate(names):
        ba = boxes[a]
        assert x0 <= ba[0] and ba[1] <= x1 and y0 <= ba[2] and ba[3] <= y1, a
        for b in names[i + 1:]:
            bb = boxes[b]
            assert ba[1] <= bb[0] or bb[1] <= ba[0] or ba[3] <= bb[2] or bb[3] <= ba[2], (a, b)
    spots = [geoms[n].standing_pose(p)[:2] for n, p in plan.poses.items()]
    for i, sa in enumerate(spots):  # unambiguous: the robot is "at" within 0.3 m
        assert all(math.dist(sa, sb) > 0.6 for sb in spots[i + 1:])


def test_fixtures_placed_on_each_other_are_named() -> None:
    specs = [FixtureSpec("fridge_a", "Fridge", pose=(1.0, 1.0, 0.0)),
             FixtureSpec("fridge_b", "Fridge", pose=(1.2, 1.0, 0.0))]
    with pytest.raises(SceneLayoutError, match="'fridge_b' overlaps fixture 'fridge_a'"):
        plan_floor(specs, {s.name: fixture_geometry(s) for s in specs})
    # a cabinet where the robot must stand to work at the counter
    specs = [FixtureSpec("counter", "KitchenCounter", pose=(0.0, 0.0, 0.0)),
             FixtureSpec("cabinet", "KitchenCabinet", pose=(0.0, 0.9, 0.0))]
    with pytest.raises(SceneLayoutError, match="'counter' cannot be reached") as err:
        plan_floor(specs, {s.name: fixture_geometry(s) for s in specs})
    assert err.value.subject == "counter"


def _big_scene() -> dict[str, Any]:
    """40 fixtures (10 of each role), doors shut, a few items: cheap to run."""
    scene = yaml_kitchen(10, fixtures_per_ten=10, open_doors=0.0)
    scene["items"] = [{"name": "onion", "kind": "Onion", "at": "counter1"},
                      {"name": "fork", "kind": "Fork", "at": "drawer7"},
                      {"name": "medium_bowl", "kind": "MediumBowl", "at": "cabinet10"},
                      {"name": "butter", "kind": "Butter", "at": "fridge5"}]
    return scene


def test_a_40_fixture_yaml_kitchen_runs_in_the_real_sim(tmp_path: Path) -> None:
    import pybullet as p

    from executive.inputs.recipe import load_recipe
    from executive.runner import RunOptions, run_recipe

    scene = _big_scene()
    counts = {r: sum(f["name"].startswith(r) for f in scene["fixtures"]) for r in ROLES}
    assert counts == dict.fromkeys(ROLES, 10)
    (tmp_path / "big.yaml").write_text(yaml.safe_dump(scene, sort_keys=False))
    (tmp_path / "recipe.yaml").write_text(yaml.safe_dump({
        "scene": "big.yaml", "steps": [{"fetch": {"object": "onion", "to": "counter1"}}],
        "abort": {"at_tick": 1}}))
    seen: dict[str, Any] = {}

    def look(kitchen: Any) -> None:
        seen["room"] = kitchen.room
        seen["fixtures"] = len(kitchen.fixtures)
        shape = kitchen.client.getVisualShapeData(kitchen.floor)[0]
        seen["floor"] = (shape[3], shape[5])  # dimensions (full extents), frame position
        assert shape[2] == p.GEOM_BOX

    report = run_recipe(load_recipe(tmp_path / "recipe.yaml"), RunOptions(
        echo=None, keyboard=False, signals=False, on_kitchen=look, cleanup="all",
        max_ticks=3000)).report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert report["outcome"] == "aborted" and report["safe"], report["violations"]
    assert sorted(report["scope"]) == ["butter", "fork", "medium_bowl", "onion"]
    assert report["final_state"]["items"]["onion"]["at"].startswith("fridge")
    assert report["plan"] and "abort_to_first_motion" in report["timings_ms"]
    assert seen["fixtures"] == 40
    x0, x1, y0, y1 = seen["room"]
    assert x1 - x0 > DEFAULT_ROOM[1] - DEFAULT_ROOM[0] or y1 - y0 > (
        DEFAULT_ROOM[3] - DEFAULT_ROOM[2])
    (w, d, _), (cx, cy, _) = seen["floor"]  # the floor drawn is the room
    assert (w, d) == pytest.approx((x1 - x0, y1 - y0), abs=1e-3)
    assert (cx, cy) == pytest.approx(((x0 + x1) / 2, (y0 + y1) / 2), abs=1e-3)


def test_a_scene_that_cannot_be_laid_out_exits_2_naming_the_fixture(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        "fixtures:\n"
        "  - {name: counter, kind: KitchenCounter, pose: [0, 0, 0]}\n"
        "  - {name: fridge, kind: Fridge, opens: true}\n"
        "  - {name: cabinet, kind: KitchenCabinet, pose: [0.3, 0.1, 0]}\n"
        "items: []\n"
        "robot: {at: counter}\n")
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{path}:4: the scene cannot be built: fixture 'cabinet' overlaps "
                          "fixture 'counter'"), err
    assert "Traceback" not in err
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text("scene: bad.yaml\nsteps: [{wait: {seconds: 1}}]\n")
    assert main(["run", str(recipe), "--quiet"]) == 2
    assert "fixture 'cabinet' overlaps fixture 'counter'" in capsys.readouterr().err


def test_the_robot_can_walk_round_every_island_of_a_big_kitchen() -> None:
    # The islands' fixtures stand a hand's width apart; a route squeezed between
    # them (the 400-item bench kitchen) caught a hand on a fridge and the cleanup
    # could not finish. Islands now end short of the room's sides, and a route
    # keeps the hands at the base's sides off every fixture: one exists from
    # counter1 to every fixture's standing spot.
    from sim.base_path import FUNNEL, SIDE_REACH, FloorGrid, plan_path
    from sim.floor_plan import END_AISLE

    specs = _specs(yaml_kitchen(400))
    geoms = {s.name: fixture_geometry(s) for s in specs}
    plan = plan_floor(specs, geoms)
    bodies = {n: geoms[n].body_rect(p) for n, p in plan.poses.items()}
    east = max(r[1] for r in bodies.values())  # the islands end short of the room's east side
    assert plan.room[1] - east >= END_AISLE - 1e-6
    grid = FloorGrid(plan.room, bodies.values(), SIDE_REACH)
    start = geoms["counter1"].standing_pose(plan.poses["counter1"])[:2]
    ends = sorted(bodies)[::20]  # a spread of 8 of the 160
    for name in ends:
        goal = geoms[name].standing_pose(plan.poses[name])[:2]
        route = plan_path(grid, start, goal)
        assert route is not None, name
        points = [start, *route]
        for a, b in itertools.pairwise(points):
            for k in range(21):
                px, py = a[0] + (b[0] - a[0]) * k / 20, a[1] + (b[1] - a[1]) * k / 20
                if min(math.dist((px, py), start), math.dist((px, py), goal)) <= FUNNEL:
                    continue
                for other, (r0, r1, s0, s1) in bodies.items():
                    gap = math.hypot(max(r0 - px, 0.0, px - r1), max(s0 - py, 0.0, py - s1))
                    assert gap >= SIDE_REACH - 0.08, (name, other, (px, py))
