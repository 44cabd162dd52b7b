"""The cleanup planner end to end on hand-built kitchens: the right place, capacity,
costs, two hands, checks, the fallback ladder, explanations, the safe stop.

Real Fast Downward, real VAL: every plan here is checked by VAL (plan_cleanup's
use_val, or validate on the safe stop's plans)."""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import pytest

from planning import check_plan, plan_cost
from planning.cleanup import COSTED_LAMA, UNIT_FF, CleanupPlan, PlannerConfig, plan_cleanup
from planning.domain import DOMAIN_PATH
from planning.errors import MappingError
from planning.mapper import map_world
from planning.places import fixture_roles, role_of_kind
from planning.plan import PlanAction
from planning.planner import CleanupPlanner
from planning.problem import MappedProblem, problem_from_pddl
from planning.safety import apply_plan, violations
from planning.val import validate
from world.state import FixtureState, ItemState, RobotState, WorldState

# The default scene's layout (metres), as the simulation lays it out.
LAYOUT = {
    "kitchen_counter": ("KitchenCounter", (0.0, -4.5), False, False),
    "kitchen_cabinet": ("KitchenCabinet", (0.0, 4.5), True, False),
    "drawer": ("Drawer", (2.0, -4.5), True, False),
    "fridge": ("Fridge", (-3.6, 1.0), True, False),
    "oven": ("Oven", (-4.0, -2.2), True, True),
}
FIXTURE_TYPES = {
    "KitchenCounter": "notclopenablestorage", "KitchenCabinet": "clopenablestorage",
    "Drawer": "clopenablestorage", "Fridge": "fridge", "Oven": "device",
    "Pantry": "clopenablestorage",
}  # fmt: skip
ITEMS = {  # name: (kind, type, properties)
    "cooking_knife": ("CookingKnife", "utensil", {"canCut": True}),
    "whisk": ("Whisk", "utensil", {}),
    "baking_tray": ("BakingTray", "utensil", {"canBake": True}),
    "medium_bowl1": ("MediumBowl", "vessel", {}),
    "medium_bowl3": ("MediumBowl", "vessel", {}),
    "sugar_bag": ("SugarBag", "nonperishable", {}),
    "onion": ("Onion", "perishable", {}),
    "butter": ("Butter", "perishable", {}),
}
EVIDENCE = {"onion": "dbc:Root_vegetables", "cooking_knife": "canCut", "butter": "dbc:Dairy"}


def kitchen(
    at: dict[str, str],
    *,
    left: str | None = None,
    right: str | None = None,
    robot: str = "kitchen_counter",
    opened: tuple[str, ...] = (),
    on: tuple[str, ...] = (),
    fixtures: dict[str, tuple[str, tuple[float, float], bool, bool]] | None = None,
    capacity: dict[str, int] | None = None,
    extra: dict[str, tuple[str, str, dict]] | None = None,
) -> tuple[WorldState, dict[str, str]]:
    """A kitchen with the default layout (or `fixtures`), items `at` places or in hands."""
    fixtures = LAYOUT if fixtures is None else fixtures
    catalogue = {**ITEMS, **(extra or {})}
    fx = {
        name: FixtureState(
            name=name, kind=kind, opens=opens, switchable=switch,
            open=(name in opened) if opens else None, on=(name in on) if switch else None,
            position=(x, y, 0.0), capacity=(capacity or {}).get(name),
        )
        for name, (kind, (x, y), opens, switch) in fixtures.items()
    }  # fmt: skip
    items = {}
    types = {name: FIXTURE_TYPES[kind] for name, (kind, *_rest) in fixtures.items()}
    for name in sorted({*at, *(n for n in (left, right) if n)}):
        kind, typ, props = catalogue[name]
        hand = "left" if name == left else "right" if name == right else None
        where = None if hand else at[name]
        pos = fx[where].position if where in fx else (0.0, 0.0, 0.0)
        items[name] = ItemState(name, kind, where, hand, pos, (pos, pos), dict(props))
        types[name] = typ
    state = RobotState(at=robot, left=left, right=right, position=fx[robot].position)
    return WorldState(sim_time=0.0, robot=state, items=items, fixtures=fx), types


def planned(problem: MappedProblem, **kw) -> CleanupPlan:
    kw.setdefault("improve_s", 0.4)
    result = plan_cleanup(problem, 20.0, use_val=True, evidence=EVIDENCE, **kw)
    assert result.solved, [str(a) for a in result.attempts]
    ok, reason = check_plan(result.problem, result.actions)
    assert ok, reason
    assert validate(DOMAIN_PATH, result.problem.text, result.actions).ok
    return result


def final_place(result: CleanupPlan, item: str) -> str | None:
    end = apply_plan(result.problem, result.actions)
    return next((a[2] for a in end if a[0] == "at" and a[1] == item), None)


def steps(result: CleanupPlan) -> list[str]:
    return [str(a) for a in result.actions]


# --- the right place ----------------------------------------------------------------------


def test_knife_goes_into_the_drawer_and_the_explanation_says_why():
    world, types = kitchen({"onion": "kitchen_counter"}, right="cooking_knife")
    result = planned(map_world(world, types, {"onion", "cooking_knife"}))
    assert final_place(result, "cooking_knife") == "drawer"
    assert final_place(result, "onion") == "fridge"
    lines = dict(line.split(": ", 1) for line in result.explanation)
    assert lines["put-right cooking_knife drawer"] == (
        "cooking_knife is a utensil (canCut) and belongs in the drawer")
    assert lines["put-left onion fridge"] == (
        "onion is perishable (dbc:Root_vegetables) and belongs in the fridge")
    assert lines["open fridge"] == "needed to put onion in"
    assert lines["close fridge"] == "fridge must end closed"
    assert len(result.explanation) == len(result.actions)


def test_bowl_goes_into_the_cabinet_not_onto_the_counter():
    world, types = kitchen({}, right="medium_bowl3")
    result = planned(map_world(world, types, {"medium_bowl3"}))
    assert steps(result) == [
        "(navigate kitchen_counter kitchen_cabinet)",
        "(open kitchen_cabinet)",
        "(put-right medium_bowl3 kitchen_cabinet)",
        "(close kitchen_cabinet)",
    ]
    assert result.cost == plan_cost(result.problem, result.actions) == 92 + 5 + 4 + 5


def test_cookware_goes_to_the_cabinet_and_pantry_goods_to_the_pantry():
    fixtures = {**LAYOUT, "pantry": ("Pantry", (1.0, 4.0), True, False)}
    world, types = kitchen({"baking_tray": "kitchen_counter", "sugar_bag": "kitchen_counter"},
                           fixtures=fixtures)
    problem = map_world(world, types, None)
    assert problem.categories["baking_tray"] == "cookware"
    result = planned(problem)
    assert final_place(result, "baking_tray") == "kitchen_cabinet"
    assert final_place(result, "sugar_bag") in {"kitchen_cabinet", "pantry"}


def test_roles_come_from_kinds_not_names():
    fixtures = {
        "kitchen_counter": LAYOUT["kitchen_counter"],
        "box_a": ("Drawer", (2.0, -4.5), True, False),
        "box_b": ("KitchenCabinet", (0.0, 4.5), True, False),
        "cold_one": ("Fridge", (-3.6, 1.0), True, False),
    }
    world, types = kitchen({}, right="cooking_knife", fixtures=fixtures)
    assert fixture_roles(world, types) == {
        "box_a": "drawer", "box_b": "cabinet", "cold_one": "fridge", "kitchen_counter": "counter",
    }  # fmt: skip
    assert role_of_kind("WallCupboard") == "cabinet" and role_of_kind("MiniFridge") == "fridge"
    result = planned(map_world(world, types, None))
    assert final_place(result, "cooking_knife") == "box_a"


def test_without_a_drawer_the_knife_goes_to_the_cabinet_never_the_fridge():
    fixtures = {k: v for k, v in LAYOUT.items() if k != "drawer"}
    world, types = kitchen({}, right="cooking_knife", robot="fridge", opened=("fridge", "oven"),
                           fixtures=fixtures)
    result = planned(map_world(world, types, None))
    assert final_place(result, "cooking_knife") == "kitchen_cabinet"
    assert not any(a.args[-1] in ("fridge", "oven") for a in result.actions if a.name[:3] == "put")
    (line,) = [x for x in result.explanation if x.startswith("put-right cooking_knife")]
    assert "no drawer" in line
    assert "no drawer: cooking_knife goes to kitchen_cabinet" in result.notes
    # Nor the counter: it is only the fallback, after the cabinet.
    assert final_place(result, "cooking_knife") != "kitchen_counter"


def test_store_in_overrides_the_category():
    world, types = kitchen({"onion": "kitchen_counter"}, right="cooking_knife")
    problem = map_world(world, types, {"onion", "cooking_knife"},
                        store_in={"cooking_knife": "kitchen_cabinet"})
    result = planned(problem)
    assert final_place(result, "cooking_knife") == "kitchen_cabinet"
    assert any("as the scene's store_in says" in x for x in result.explanation)
    with pytest.raises(MappingError, match="not a fixture"):
        map_world(world, types, None, store_in={"onion": "nowhere"})


# --- capacity -------------------------------------------------------------------------------


def _full_fridge(n: int = 8) -> tuple[WorldState, dict[str, str]]:
    extra = {f"milk{i}": ("Milk", "perishable", {}) for i in range(n)}
    return kitchen({f"milk{i}": "fridge" for i in range(n)}, right="onion", extra=extra)


def test_full_fridge_sends_the_onion_to_the_counter_and_says_so():
    world, types = _full_fridge()
    problem = map_world(world, types, {"onion"})
    assert "fridge full (8/8)" in problem.notes
    assert ("cap-level", "fridge", "lvl-8") in problem.init  # the fridge is counted
    result = planned(problem)
    assert final_place(result, "onion") == "kitchen_counter"
    assert "fridge full (8/8): onion goes to kitchen_counter" in result.notes
    assert "put-right onion kitchen_counter: fridge full (8/8): onion goes to kitchen_counter" \
        in result.explanation
    # With one place free, the fridge it is.
    world7, types7 = _full_fridge(7)
    assert final_place(planned(map_world(world7, types7, {"onion"})), "onion") == "fridge"


def test_a_plan_that_overfills_is_rejected_and_replanned_with_slots():
    world, types = _full_fridge(7)
    extra = {**ITEMS, "apple": ("Apple", "perishable", {})}
    world, types = kitchen({**{f"milk{i}": "fridge" for i in range(7)},
                            "apple": "kitchen_counter"}, right="onion",
                           extra={**extra, **{f"milk{i}": ("Milk", "perishable", {})
                                              for i in range(7)}})
    problem = map_world(world, types, {"onion", "apple"})
    over = [PlanAction.parse(s) for s in (
        "(navigate kitchen_counter fridge)", "(open fridge)", "(put-right onion fridge)",
        "(navigate fridge kitchen_counter)", "(pick-left apple kitchen_counter)",
        "(navigate kitchen_counter fridge)", "(put-left apple fridge)", "(close fridge)")]
    ok, reason = check_plan(problem, over)
    assert not ok
    assert "fridge" in reason
    result = planned(problem)
    places = {final_place(result, "onion"), final_place(result, "apple")}
    assert places == {"fridge", "kitchen_counter"}


# --- doors and devices ------------------------------------------------------------------------


def test_open_fridge_ends_closed():
    world, types = kitchen({"onion": "fridge"}, opened=("fridge",))
    result = planned(map_world(world, types, None))
    assert steps(result) == ["(navigate kitchen_counter fridge)", "(close fridge)"]


def test_oven_on_is_turned_off_before_anything_comes_out():
    # a bowl, not cookware: cookware in an oven is where it belongs (tests/test_heat.py)
    world, types = kitchen({"medium_bowl1": "oven"}, on=("oven",))
    result = planned(map_world(world, types, None))
    names = steps(result)
    off = names.index("(turn-off oven)")
    picks = [i for i, s in enumerate(names) if s.startswith("(pick") and s.endswith(" oven)")]
    assert picks and off < min(picks)
    assert final_place(result, "medium_bowl1") == "kitchen_cabinet"
    assert names[-1] in ("(close kitchen_cabinet)", "(close oven)")
    assert violations(result.problem, apply_plan(result.problem, result.actions)) == []


# --- costs and two hands ----------------------------------------------------------------------


def test_two_hands_carry_two_bowls_in_one_walk():
    world, types = kitchen({"medium_bowl1": "kitchen_counter", "medium_bowl3": "kitchen_counter"},
                           opened=("kitchen_cabinet",))
    problem = map_world(world, types, None)
    result = planned(problem, improve_s=1.0)
    one_hand = [PlanAction.parse(s) for s in (
        "(pick-left medium_bowl1 kitchen_counter)", "(navigate kitchen_counter kitchen_cabinet)",
        "(put-left medium_bowl1 kitchen_cabinet)", "(navigate kitchen_cabinet kitchen_counter)",
        "(pick-left medium_bowl3 kitchen_counter)", "(navigate kitchen_counter kitchen_cabinet)",
        "(put-left medium_bowl3 kitchen_cabinet)", "(close kitchen_cabinet)")]
    assert check_plan(problem, one_hand).ok
    assert result.cost < plan_cost(problem, one_hand)
    walks = [a for a in result.actions if a.name == "navigate"]
    assert len(walks) == 1
    assert {a.name for a in result.actions} >= {"pick-left", "pick-right"}


def test_first_plan_is_fast_on_the_paper_scenario():
    world, types = kitchen({"onion": "kitchen_counter"}, right="cooking_knife")
    result = planned(map_world(world, types, {"onion", "cooking_knife"}))
    assert result.first_plan_ms is not None and result.first_plan_ms < 5000  # no timing claim
    assert result.attempts[0].config == "costed" and result.config == "costed"


# --- the ladder -------------------------------------------------------------------------------


def _fake_driver(tmp_path: Path, name: str, body: str) -> Path:
    path = tmp_path / f"{name}.py"
    path.write_text(f"import sys, time\n{body}\n")
    return path


def test_a_crashing_planner_hands_over_to_the_second_configuration(tmp_path):
    crash = PlannerConfig("crash", driver=_fake_driver(tmp_path, "crash", "sys.exit(32)"))
    world, types = kitchen({"onion": "kitchen_counter"}, right="cooking_knife")
    problem = map_world(world, types, {"onion", "cooking_knife"})
    result = planned(problem, configs=(crash, UNIT_FF))
    assert [a.status for a in result.attempts] == ["CRASHED", "SOLVED"]
    assert result.config == "unit-ff"
    assert any("planned by the fallback configuration unit-ff" in n for n in result.notes)
    assert final_place(result, "cooking_knife") == "drawer"


def test_a_hanging_planner_times_out_and_then_the_safe_stop_is_the_callers(tmp_path):
    hang = PlannerConfig("hang", driver=_fake_driver(tmp_path, "hang", "time.sleep(60)"))
    crash = PlannerConfig("crash", driver=_fake_driver(tmp_path, "crash", "sys.exit(35)"))
    world, types = kitchen({"onion": "kitchen_counter"}, right="cooking_knife")
    problem = map_world(world, types, {"onion", "cooking_knife"})
    result = plan_cleanup(problem, 1.0, configs=(hang, crash))
    assert not result.solved and result.actions == []
    assert [a.status for a in result.attempts] == ["TIMEOUT", "CRASHED"]
    assert result.total_ms < 3000
    # The caller's last rung:
    stop = CleanupPlanner(types).safe_stop(world, "test").actions
    assert validate(DOMAIN_PATH, problem.text, stop).executed
    apply_plan(problem, stop)


@pytest.mark.parametrize("use_worker", [True, False], ids=["worker", "driver"])
def test_a_search_with_no_first_plan_in_its_time_hands_over(use_worker):
    # a real search (A* without a heuristic) given no time for a first plan: the
    # rung is stopped as the search starts, and the next one plans
    blind = PlannerConfig("blind", alias=None, search=("--search", "astar(blind())"),
                          first_plan_s=0.001)
    world, types = kitchen({"onion": "kitchen_counter", "medium_bowl1": "kitchen_counter"},
                           right="cooking_knife")
    problem = map_world(world, types, {"onion", "cooking_knife", "medium_bowl1"})
    result = plan_cleanup(problem, 30.0, configs=(blind, COSTED_LAMA), use_worker=use_worker)
    assert result.solved and result.config == "costed-lama"
    first = result.attempts[0]
    assert (first.config, first.status, first.detail) == (
        "blind", "TIMEOUT", "no first plan in its time")
    assert first.via == ("worker" if use_worker else "driver")
    # the same search with time for it plans (the stop was the first plan's limit)
    given = replace(blind, first_plan_s=30.0)
    assert plan_cleanup(problem, 30.0, configs=(given,), use_worker=use_worker).solved


def test_an_unsolvable_problem_goes_down_the_ladder():
    gone = {k: v for k, v in LAYOUT.items() if k in ("kitchen_cabinet", "oven")}
    world, types = kitchen({}, right="onion", fixtures=gone, robot="oven")
    result = plan_cleanup(map_world(world, types, None), 10.0)
    assert not result.solved
    # (LAMA 2011 after `costed` only when that ran out of time: not on a proof)
    assert [(a.config, a.status) for a in result.attempts] == [
        ("costed", "UNSOLVABLE"), ("unit-ff", "UNSOLVABLE")]


def test_check_plan_names_what_is_wrong():
    world, types = kitchen({"onion": "kitchen_counter"}, right="cooking_knife")
    problem = map_world(world, types, {"onion", "cooking_knife"})
    ok, reason = check_plan(problem, [PlanAction("open", ("fridge",))])
    assert not ok and "robot-at fridge" in reason
    ok, reason = check_plan(problem, [])
    assert not ok and "unsafe after the plan" in reason and "cooking_knife" in reason


def test_a_problem_file_round_trips_with_its_costs():
    world, types = kitchen({"onion": "kitchen_counter"}, right="cooking_knife")
    problem = map_world(world, types, {"onion", "cooking_knife"})
    again = problem_from_pddl(problem.text)
    assert again.functions == problem.functions and again.roles == {
        f: r for f, r in problem.roles.items() if r != "appliance"}
    result = planned(again)
    assert final_place(result, "cooking_knife") == "drawer"


# --- the safe stop ----------------------------------------------------------------------------

TRICKY = {
    "both hands full": dict(at={}, left="onion", right="cooking_knife"),
    "both hands full, no counter, fridge open": dict(
        at={}, left="onion", right="cooking_knife", robot="fridge", opened=("fridge",),
        fixtures={k: v for k, v in LAYOUT.items() if k != "kitchen_counter"}),
    "both hands full, no counter, all closed": dict(
        at={}, left="onion", right="cooking_knife", robot="drawer",
        fixtures={k: v for k, v in LAYOUT.items() if k != "kitchen_counter"}),
    "fridge open, oven on, knife held": dict(
        at={"baking_tray": "oven"}, right="cooking_knife", opened=("fridge",), on=("oven",),
        robot="fridge"),
    "oven open and on, bowl held": dict(
        at={}, right="medium_bowl3", opened=("oven",), on=("oven",), robot="oven"),
}


@pytest.mark.parametrize("case", sorted(TRICKY))
def test_safe_stop_never_emits_a_rejected_action(case):
    world, types = kitchen(**TRICKY[case])
    stop = CleanupPlanner(types).safe_stop(world, "test").actions
    problem = map_world(world, types, None)
    end = apply_plan(problem, stop)  # raises on the first rejected step
    assert validate(DOMAIN_PATH, problem.text, stop).executed
    assert not any(a.args[-1] == "floor" for a in stop)
    held = {a[1] for a in end if a[0].startswith("holding-")}
    if case != "both hands full, no counter, all closed":
        assert not held, stop
        assert not any(a[0] in ("opened", "turned-on") for a in end), stop
    else:  # both hands full and every door shut: nothing can be done, nothing is tried
        assert stop == [] and held == {"onion", "cooking_knife"}
    assert not any(str(a) == "(put-right cooking_knife fridge)" for a in stop)


def test_safe_stop_puts_one_item_down_before_opening_a_door():
    fixtures = {k: v for k, v in LAYOUT.items() if k != "drawer"}
    world, types = kitchen({}, left="onion", right="medium_bowl3", fixtures=fixtures)
    stop = [str(a) for a in CleanupPlanner(types).safe_stop(world, "test").actions]
    assert stop[0].startswith("(put-") and "kitchen_counter" in stop[0]
    problem = map_world(world, types, None)
    apply_plan(problem, [PlanAction.parse(s) for s in stop])


def test_a_big_kitchens_safe_stop_is_applicable_on_the_whole_kitchen_and_leaves_it_stopped():
    # (its state holds the fixtures and what the hands hold only: the whole
    # kitchen's replay, VAL and the end state say that view was exact)
    from benchmarks.generated_scenes import generated_scene

    scene = generated_scene(60, seed=5, held=2, open_doors=0.5, oven_on=True)
    stop = CleanupPlanner(scene.types).safe_stop(scene.world, "test").actions
    problem = map_world(scene.world, scene.types, None)
    end = apply_plan(problem, stop)  # raises on the first rejected step
    assert validate(DOMAIN_PATH, problem.text, stop).executed
    assert stop and not {a[1] for a in end if a[0].startswith("holding-")}
    assert not any(a[0] in ("opened", "ajar", "turned-on") for a in end), stop


def test_safe_stop_on_an_unmappable_world_does_nothing():
    world, types = kitchen({}, right="cooking_knife")
    broken = replace(world, items={**world.items, "Bad Name": world.items["cooking_knife"]})
    assert CleanupPlanner(types).safe_stop(broken, "test").actions == []


def test_python_runs_this_file():
    assert sys.version_info[:2] == (3, 11)


def test_an_uncapped_fixture_a_plan_overfills_gets_slots_and_a_second_plan():
    from planning.mapper import SLOT_PREDICATES, counted_fixtures, recount
    from planning.problem import render_problem

    extra = {**{f"milk{i}": ("Milk", "perishable", {}) for i in range(7)},
             "apple": ("Apple", "perishable", {})}
    world, types = kitchen({**{f"milk{i}": "fridge" for i in range(7)},
                            "apple": "kitchen_counter"}, right="onion", extra=extra)
    counted = map_world(world, types, {"onion", "apple"})
    assert "fridge" in counted_fixtures(counted)
    # As if the mapper had misjudged the fridge: no slots for anything.
    init = {a for a in counted.init if a[0] not in SLOT_PREDICATES}
    init |= {("uncapped", f) for f in counted.roles}
    objects = {n: t for n, t in counted.objects.items() if t != "level"}
    text = render_problem(objects, init, counted.goal, functions=counted.functions)
    blind = replace(counted, text=text, init=frozenset(init), objects=objects)
    assert counted_fixtures(blind) == set()
    assert "fridge" in counted_fixtures(recount(blind, ["fridge"]))
    result = planned(blind)
    if any(a.status == "INVALID" for a in result.attempts):  # the planner did overfill
        assert "fridge" in counted_fixtures(result.problem)
    assert {final_place(result, "onion"), final_place(result, "apple")} == {
        "fridge", "kitchen_counter"}
