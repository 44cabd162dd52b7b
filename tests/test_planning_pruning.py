"""What the mapper leaves out of the planner's problem, and why the plans stay right.

`prune_objects` hides the items no plan can touch and the fixtures no plan
needs; check_plan then replays on the shown objects plus the unchanged facts
about the hidden ones. These tests pin both halves against the whole world.
"""

from __future__ import annotations

import dataclasses

from test_planning_worlds import DEFAULT_TYPES, kitchen_world

from benchmarks.scaling import relevant_scope, scaling_scene
from planning.check import check_plan, states
from planning.cleanup import plan_cleanup
from planning.mapper import map_world
from planning.plan import PlanAction

PRUNE = {"prune_stowed": True, "prune_ranks": True, "prune_objects": True}


def test_closed_fixtures_no_plan_needs_are_hidden_open_ones_kept():
    scene = scaling_scene(100)
    problem = map_world(scene.world, scene.types, relevant_scope(scene), **PRUNE)
    world = scene.world
    hidden_fixtures = problem.hidden & set(world.fixtures)
    assert hidden_fixtures, "a 100-item kitchen has fixtures a 5-item cleanup never visits"
    assert all(not world.fixtures[f].open and not world.fixtures[f].on for f in hidden_fixtures)
    opened = {f for f, s in world.fixtures.items() if s.open}
    assert not opened & problem.hidden
    assert world.robot.at not in problem.hidden
    for f in hidden_fixtures:  # gone from the text: objects, walking costs, goals
        assert f" {f} " not in problem.text and f" {f})" not in problem.text
    # ... but not from the facts check_plan replays on
    assert {f for f in world.fixtures} <= set(problem.objects)


def test_every_scoped_item_keeps_a_place_with_room_of_its_best_rank():
    scene = scaling_scene(100)
    problem = map_world(scene.world, scene.types, relevant_scope(scene), **PRUNE)
    shown_ranks = {(a[0], a[1]) for a in problem.init
                   if a[0].startswith("rank") and a[2] not in problem.hidden}
    for item in problem.scope:
        best = min(int(a[0][-1]) for a in problem.init if a[0].startswith("rank")
                   and a[1] == item)
        assert (f"rank{best}", item) in shown_ranks


def test_shown_replay_equals_the_whole_world_replay():
    scene = scaling_scene(100)
    problem = map_world(scene.world, scene.types, relevant_scope(scene), **PRUNE)
    result = plan_cleanup(problem, 60, improve_s=0.0)
    assert result.solved
    whole = dataclasses.replace(result.problem, hidden=frozenset())
    assert states(result.problem, result.actions) == states(whole, result.actions)
    assert check_plan(whole, result.actions).ok
    unpruned = map_world(scene.world, scene.types, relevant_scope(scene))
    assert check_plan(unpruned, result.actions).ok


def test_pruning_keeps_the_plan_cost_on_a_large_kitchen():
    scene = scaling_scene(50)
    scope = relevant_scope(scene)
    pruned = plan_cleanup(map_world(scene.world, scene.types, scope, **PRUNE), 60,
                          improve_s=0.0)
    full = plan_cleanup(map_world(scene.world, scene.types, scope, prune_stowed=True), 60,
                        improve_s=0.0)
    assert pruned.solved and full.solved
    assert len(pruned.problem.text) < len(full.problem.text) / 2
    # the greedy first plans may differ; neither is worse by much
    assert pruned.cost <= full.cost * 1.25 and full.cost <= pruned.cost * 1.25


def test_a_plan_naming_a_hidden_fixture_is_replayed_on_the_whole_world():
    world = kitchen_world(right="cooking_knife")
    problem = map_world(world, DEFAULT_TYPES, {"cooking_knife"}, **PRUNE)
    assert "fridge" in problem.hidden  # closed, and no place for a knife
    walk = [PlanAction("navigate", (world.robot.at, "fridge"))]
    trace = states(problem, walk)
    assert ("robot-at", "fridge") in trace[-1]
    assert not check_plan(problem, walk).ok  # still holding the knife: unsafe, not a crash


def test_a_place_is_kept_until_it_has_room_for_what_may_come_to_it():
    from planning.mapper import SLOT_MARGIN, needed_fixtures

    drawers = [f"drawer{i}" for i in range(1, 5)]
    fixtures = [*drawers, "cabinet", "fridge", "counter"]
    caps = {**dict.fromkeys(drawers, 3), "cabinet": 10, "fridge": 10, "counter": 20}
    direct = {**dict.fromkeys(drawers, 2), "cabinet": 0, "fridge": 0, "counter": 0}
    apples = [f"apple{i}" for i in range(5)]
    init = {("robot-at", "counter"), ("at", "spoon", "counter"),
            *{("at", a, "counter") for a in apples}}
    ranked = {"spoon": [[], drawers, ["cabinet"], ["counter"]],
              **{a: [[], ["fridge"], [], ["counter"]] for a in apples}}
    travel = {("travel-cost", "counter", f): 10 * (i + 1) for i, f in enumerate(fixtures)}
    kept = needed_fixtures(fixtures, init, {"spoon", *apples}, {"spoon", *apples}, caps,
                           direct, travel, ranked=ranked)
    # Only the spoon may come to a drawer: the nearest drawers with room for it and
    # two things set down on the way are kept, not room for all six movable items
    # (which took every drawer and the cabinet too).
    assert SLOT_MARGIN == 2
    assert kept == {"counter", "fridge", "drawer1", "drawer2", "drawer3"}
    # with the apples ranked in the drawers too, they may fill them: all are kept,
    # and the next rank as well
    ranked_too = {**ranked, **{a: [[], ["fridge", *drawers], [], ["counter"]]
                               for a in apples}}
    kept_too = needed_fixtures(fixtures, init, {"spoon", *apples}, {"spoon", *apples}, caps,
                               direct, travel, ranked=ranked_too)
    assert {*drawers, "cabinet", "fridge", "counter"} <= kept_too
