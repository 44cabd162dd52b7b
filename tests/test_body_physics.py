"""The robot's body pushes back: hands and what they hold collide, a blocked
motion ends its skill, the base drives around fixtures, and an abort that
catches a hand inside a storage backs it out first (real pybullet, real Fast
Downward, the CLI where a user would see it)."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import run_quietly

from executive.inputs.recipe import parse_recipe
from executive.inputs.scenes import load_scene_file
from sim.base_path import FloorGrid, plan_path
from sim.bodies import body_aabb
from sim.kitchen import Kitchen
from sim.skill import SkillStatus
from sim.skills import SkillBase

ROOT = Path(__file__).resolve().parents[1]
YAML_KITCHEN = ROOT / "scenes" / "yaml_kitchen.yaml"
FETCH_BUTTER = {"name": "butter", "scene": str(YAML_KITCHEN),
                "steps": [{"fetch": {"object": "butter", "to": "kitchen_counter"}}]}


@pytest.fixture(scope="module")
def reach_tick(tmp_path_factory: pytest.TempPathFactory) -> int:
    """A tick at which the hand is inside the fridge, reaching for the butter: well
    into the grasp phase of a run without an abort (the sim is deterministic)."""
    tmp = tmp_path_factory.mktemp("dry")
    report = run_quietly(parse_recipe(FETCH_BUTTER, "inline", tmp)).report
    grasp = next(tick for tick, _, phase in report["phases"] if phase == "grasp")
    return int(grasp) + 22


def _cli(tmp_path: Path, *args: str) -> dict:
    recipe = tmp_path / "butter.yaml"
    recipe.write_text(json.dumps(FETCH_BUTTER), encoding="utf-8")
    report = tmp_path / "report.json"
    done = subprocess.run([sys.executable, "-m", "executive", "run", str(recipe), "--quiet",
                           "--report", str(report), *args], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)
    assert "Traceback" not in done.stderr, done.stderr
    data = json.loads(report.read_text(encoding="utf-8"))
    assert_valid_report(data)
    return data


def test_an_abort_with_the_hand_in_the_fridge_backs_it_out_before_planning(
        tmp_path: Path, reach_tick: int) -> None:
    report = _cli(tmp_path, "--abort-at-tick", str(reach_tick))
    events = {label: tick for tick, label in report["events"]}
    retract = [tick for label, tick in events.items() if label.startswith("retract:")]
    assert retract == [events["retract: right hand backed out of fridge"]], report["events"]
    # backed out first: on an earlier tick, or on the same one when the plan was made
    # ahead and the cleanup goes in as soon as the hand is out
    assert report["abort"]["requested_tick"] <= retract[0] <= events["cleanup inserted"]
    labels = [label for _, label in report["events"]]
    assert labels.index("retract: right hand backed out of fridge") < labels.index(
        "cleanup inserted")
    assert report["safe"] is True and report["exit_code"] == 0, report["violations"]
    assert_plan_valid(report)


def test_a_drop_with_the_hand_in_the_fridge_leaves_it_there_and_says_so(
        tmp_path: Path, reach_tick: int) -> None:
    report = _cli(tmp_path, "--abort-at-tick", str(reach_tick), "--abort-kind", "drop")
    labels = [label for _, label in report["events"]]
    assert "drop: the right hand is left inside fridge" in labels
    assert not any(label.startswith("retract:") for label in labels)
    assert report["outcome"] == "dropped" and report["safe"] is False


class _Reach(SkillBase):
    """A bare hand motion to one point: what a skill with a bad path would do."""

    def __init__(self, kitchen: Kitchen, hand: str, to: tuple[float, float, float]) -> None:
        super().__init__(kitchen, "reach", "reach")
        self.hand, self.to = hand, to

    def _start(self) -> SkillStatus | None:
        self._set_path((self.to, self.k.base[2]))
        return None

    def _update(self) -> SkillStatus:
        return self._succeed() if self._follow(self.hand) else SkillStatus.RUNNING


def test_a_carried_bowl_is_stopped_by_the_cabinet_not_pushed_through_it() -> None:
    with Kitchen(load_scene_file(YAML_KITCHEN)) as k:
        for skill in (k.navigate("kitchen_cabinet"), k.open("kitchen_cabinet"),
                      k.grasp("medium_bowl3")):
            assert k.run(skill) is SkillStatus.SUCCEEDED, skill.failure
        cabinet = k.fixtures["kitchen_cabinet"]
        lo, hi = body_aabb(k.client, cabinet.body)
        # in through the open front and on through the back panel, at shelf height
        cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
        bx, by, _ = k.base
        d = math.hypot(cx - bx, cy - by)
        behind = (cx + (cx - bx) / d * 0.6, cy + (cy - by) / d * 0.6, 0.35)
        skill = _Reach(k, "right", behind)
        assert k.run(skill, max_ticks=200) is SkillStatus.FAILED
        assert skill.failure is not None and skill.failure.startswith(
            "path blocked: the right hand (holding medium_bowl3) is stopped by "), skill.failure
        assert "kitchen_cabinet" in skill.failure
        bowl = k.snapshot().items["medium_bowl3"]
        assert bowl.held_by == "right"
        held_at = k.hand_reading("right").pos
        for _ in range(20):  # stopped where physics holds it: nothing creeps on
            k.tick()
        assert math.dist(held_at, k.hand_reading("right").pos) < 0.05
        assert math.dist(held_at, behind) > 0.1
        assert lo[0] - 0.3 < held_at[0] < hi[0] + 0.3 and lo[1] - 0.3 < held_at[1] < hi[1] + 0.3


def test_the_base_drives_around_the_fixtures_in_its_way() -> None:
    with Kitchen(load_scene_file(ROOT / "scenes" / "default.json")) as k:
        boxes = [body_aabb(k.client, fb.body) for fb in k.fixtures.values()]
        assert k.run(k.navigate("kitchenCabinet")) is SkillStatus.SUCCEEDED
        # the trash can stands beyond the cabinet's end: the straight line cuts its corner
        skill = k.navigate("trashCan")
        for _ in range(600):
            status = skill.step()
            k.tick()
            x, y, _ = k.base
            for lo, hi in boxes:
                assert not (lo[0] < x < hi[0] and lo[1] < y < hi[1]), (x, y)
            if status is not SkillStatus.RUNNING:
                break
        assert status is SkillStatus.SUCCEEDED, skill.failure
        assert k.snapshot().robot.at == "trashCan"


def test_a_path_goes_round_an_obstacle_and_none_through_a_closed_room() -> None:
    grid = FloorGrid((0.0, 6.0, 0.0, 6.0), [(2.5, 3.5, 0.0, 4.5)])  # a wall from the south
    route = plan_path(grid, (1.0, 1.0), (5.0, 1.0))
    assert route is not None and route[-1] == (5.0, 1.0)
    points = [(1.0, 1.0), *route]
    assert max(y for _, y in points) > 4.5  # round the wall's open end
    assert all(grid.line_cost(a, b) < math.inf for a, b in itertools.pairwise(points))
    walled = FloorGrid((0.0, 6.0, 0.0, 6.0), [(2.5, 3.5, 0.0, 6.0)])
    assert plan_path(walled, (1.0, 1.0), (5.0, 1.0)) is None


def test_the_base_drives_beyond_15_m_in_a_big_room() -> None:
    # AbeSim's robot stops its floor joints at 15 m; a 400-item kitchen is wider,
    # and a base held at x = 15 left a hand "stopped by something it cannot pass".
    with Kitchen(load_scene_file(ROOT / "scenes" / "default.json")) as k:
        _, y, yaw = k.base
        k.set_base(18.0, y, yaw)
        for _ in range(300):
            k.tick()
        assert k.base_reading().pos[0] == pytest.approx(18.0, abs=0.05)
