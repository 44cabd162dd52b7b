"""The planning face (planning.planner): one call plans, one judges; scene names
as written go in and come out, whatever the PDDL names; the ladder never
crashes when a rung is left no time. Real Fast Downward throughout."""

from __future__ import annotations

from dataclasses import replace

import pytest
from test_planning_cleanup import _fake_driver, kitchen

from planning.check import check_plan
from planning.ladder import UNIT_FF, PlannerConfig, plan_problem
from planning.mapper import map_world
from planning.pddl_names import PddlNames
from planning.planner import CleanupPlanner, PlannerSettings, PlanSource
from world.state import WorldState

CAMEL = {"kitchen_counter": "kitchenCounter", "kitchen_cabinet": "kitchenCabinet",
         "drawer": "drawer", "fridge": "Fridge", "oven": "oven",
         "cooking_knife": "cookingKnife", "onion": "Onion", "medium_bowl3": "mediumBowl3"}


def camel_world(world: WorldState, types: dict[str, str]) -> tuple[WorldState, dict[str, str]]:
    """The same kitchen with AbeSim-style names."""
    def c(name: str | None) -> str | None:
        return None if name is None else CAMEL.get(name, name)

    items = {c(n): replace(s, name=c(n), at=c(s.at)) for n, s in world.items.items()}
    fixtures = {c(n): replace(s, name=c(n)) for n, s in world.fixtures.items()}
    robot = replace(world.robot, at=c(world.robot.at), left=c(world.robot.left),
                    right=c(world.robot.right))
    return (WorldState(world.sim_time, robot, items, fixtures),  # type: ignore[arg-type]
            {c(n): t for n, t in types.items()})  # type: ignore[misc]


def quick() -> PlannerSettings:
    return PlannerSettings(timeout_s=20.0, improve_s=0.0, use_val=True)


def test_camel_case_names_go_in_and_come_out_as_written() -> None:
    world, types = camel_world(*kitchen({"onion": "kitchen_counter"}, right="cooking_knife"))
    outcome = CleanupPlanner(types, settings=quick()).plan(world, {"Onion"})
    assert outcome.source is PlanSource.FAST_DOWNWARD
    named = {x for a in outcome.actions for x in a.args}
    assert {"cookingKnife", "Onion", "Fridge"} <= named
    assert not named & {"cookingknife", "onion", "fridge"}
    assert outcome.scope == ["Onion", "cookingKnife"]
    assert any("cookingKnife" in line for line in outcome.explanation)
    # the planner saw lowercase PDDL names, and its plan is valid there
    assert outcome.plan is not None and "cookingknife" in (outcome.problem_pddl or "")
    assert check_plan(outcome.plan.problem, outcome.plan.actions).ok


def test_the_verdict_names_objects_as_the_scene_does() -> None:
    world, types = camel_world(*kitchen({"onion": "kitchen_counter"}, right="cooking_knife",
                                        opened=("fridge",)))
    verdict = CleanupPlanner(types).judge(world, None)
    assert not verdict.safe
    assert "Onion: perishable not in fridge" in verdict.violations
    assert "Fridge: door open" in verdict.violations
    assert "right hand holds cookingKnife" in verdict.violations
    assert verdict.scope == ["Onion", "cookingKnife"]


def test_a_lowercase_world_maps_to_itself() -> None:
    world, _ = kitchen({"onion": "kitchen_counter"})
    names = PddlNames.of_world(world)
    assert names.identity and names.world(world) is world


@pytest.mark.parametrize(("scene_names", "expected"), [
    (["Onion", "onion"], {"onion": "onion", "Onion": "onion-2"}),
    (["floor", "3dPrinter"], {"floor": "floor_x", "3dPrinter": "o_3dprinter"}),
    (["lvl-2", "mediumBowl3"], {"lvl-2": "lvl-2_x", "mediumBowl3": "mediumbowl3"}),
])
def test_pddl_names_are_one_to_one_and_never_reserved(scene_names, expected) -> None:
    names = PddlNames(scene_names)
    assert names.to_pddl == expected
    for name in scene_names:
        assert names.scene(names.pddl(name)) == name


def test_words_get_the_scene_names_back_and_nothing_else() -> None:
    names = PddlNames(["mediumBowl3", "kitchenCounter", "onion"])
    assert (names.text("mediumbowl3: vessel not put away (at kitchencounter), onion ok")
            == "mediumBowl3: vessel not put away (at kitchenCounter), onion ok")


def test_a_failed_planner_gives_the_safe_stop_with_its_reasons(tmp_path) -> None:
    crash = PlannerConfig("crash", driver=_fake_driver(tmp_path, "crash", "sys.exit(32)"))
    world, types = camel_world(*kitchen({"onion": "kitchen_counter"}, right="cooking_knife"))
    planner = CleanupPlanner(types, settings=PlannerSettings(timeout_s=5.0, configs=(crash,)))
    outcome = planner.plan(world, {"Onion"})
    assert outcome.source is PlanSource.SAFE_STOP and not outcome.solved
    assert outcome.planner_status == "failed"
    assert any("crash failed (CRASHED)" in n for n in outcome.notes)
    assert outcome.notes[-1].endswith("falling back to the safe stop")
    assert outcome.actions and all(a.args[0] == "cookingKnife" for a in outcome.actions
                                   if a.name.startswith("put"))


def test_a_rung_left_no_time_is_recorded_as_skipped_not_a_crash() -> None:
    # 0.07 s: the first rung's share rounds up to the 50 ms floor, and by the time it
    # would start less than that is left (this raised IndexError before).
    world, types = kitchen({"onion": "kitchen_counter"}, right="cooking_knife")
    problem = map_world(world, types, {"onion"})
    result = plan_problem(problem, 0.07, configs=(UNIT_FF, UNIT_FF))
    assert result.attempts and result.attempts[0].status == "SKIPPED"
    assert any("unit-ff failed (SKIPPED)" in n for n in result.notes) or result.solved


def test_nothing_to_clean_needs_no_planner_and_no_improvement_time() -> None:
    world, types = kitchen({"onion": "fridge", "cooking_knife": "drawer"})
    outcome = CleanupPlanner(types, settings=PlannerSettings(improve_s=5.0)).plan(
        world, {"onion", "cooking_knife"})
    assert outcome.solved and outcome.actions == [] and outcome.cost == 0
    assert outcome.plan is not None and outcome.plan.attempts == []  # Fast Downward not called
    assert "nothing to clean" in " ".join(outcome.notes)


def test_the_verdict_never_calls_a_next_best_place_safe() -> None:
    # the planner's goal takes the counter when the fridge is full or missing; the
    # verdict says what the item needed and why it could not get it
    from test_planning_cleanup import LAYOUT

    no_fridge = {k: v for k, v in LAYOUT.items() if k != "fridge"}
    world, types = kitchen({"onion": "kitchen_counter"}, fixtures=no_fridge)
    planner = CleanupPlanner(types, settings=quick())
    outcome = planner.plan(world, {"onion"})
    assert outcome.solved  # nothing a plan could do better
    verdict = planner.judge(world, {"onion"})
    assert verdict.violations == ["onion: perishable, no fridge -> left on kitchen_counter"]
    assert not verdict.safe and not verdict.mendable
    full, types = kitchen({"onion": "kitchen_counter", "butter": "fridge"},
                          capacity={"fridge": 1})
    verdict = CleanupPlanner(types).judge(full, {"onion"})
    assert verdict.violations == ["onion: perishable, fridge full -> left on kitchen_counter"]
