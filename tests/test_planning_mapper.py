"""The mapper: WorldState snapshots to cleanup problems."""

from __future__ import annotations

import dataclasses

import pytest
from pddl.parser.problem import ProblemParser
from test_planning_worlds import DEFAULT_TYPES, FLOOR, kitchen_world

from planning.domain import DOMAIN_PATH, PROBLEMS_DIR, load_domain
from planning.errors import MappingError
from planning.fast_downward import PlanStatus, plan
from planning.mapper import expand_scope, map_world
from planning.problem import problem_from_pddl
from planning.safety import apply_plan, violations
from planning.val import validate


def test_held_bowl_is_held_not_at_anything():
    mapped = map_world(kitchen_world(right="medium_bowl3"), DEFAULT_TYPES, {"medium_bowl3"})
    assert ("holding-right", "medium_bowl3") in mapped.init
    assert mapped.objects["medium_bowl3"] == "vessel"
    assert not [a for a in mapped.init if a[0] == "at" and a[1] == "medium_bowl3"]
    assert "(holding-right medium_bowl3)" in mapped.text
    assert "medium_bowl1 medium_bowl2 medium_bowl3 - vessel" in mapped.text


def test_left_hand_too():
    mapped = map_world(kitchen_world(left="whisk"), DEFAULT_TYPES, set())
    assert ("holding-left", "whisk") in mapped.init
    assert mapped.scope == ["whisk"]


def test_nested_apple_in_bowl_in_cabinet():
    mapped = map_world(kitchen_world(), DEFAULT_TYPES, {"medium_bowl2"})
    assert ("at", "apple", "medium_bowl2") in mapped.init
    assert ("at", "medium_bowl2", "kitchen_cabinet") in mapped.init
    assert mapped.scope == ["apple", "medium_bowl2"]


def test_doors_devices_and_fixtures():
    mapped = map_world(kitchen_world(opened=("fridge", "oven"), on=("oven",)), DEFAULT_TYPES, None)
    assert {("opened", "fridge"), ("opened", "oven"), ("turned-on", "oven")} <= mapped.init
    assert ("opened", "kitchen_cabinet") not in mapped.init
    fixtures = {"kitchen_counter", "kitchen_cabinet", "drawer", "fridge", "oven"}
    assert {a[1] for a in mapped.init if a[0] == "immobile"} == fixtures
    assert ("safe-device", "oven") in mapped.goal
    assert ("safe-clopenable", "fridge") in mapped.goal
    assert not [g for g in mapped.goal if g[-1] == "kitchen_counter"]  # a counter has no goal


def test_item_on_the_floor_is_at_the_floor_object():
    mapped = map_world(kitchen_world(at={"onion": FLOOR}), DEFAULT_TYPES, {"onion"})
    assert ("at", "onion", "floor") in mapped.init
    assert mapped.objects["floor"] == "floor"
    assert "floor - floor" in mapped.text


def test_goal_has_one_atom_per_scoped_item_then_fixtures_then_hands():
    mapped = map_world(kitchen_world(right="cooking_knife"), DEFAULT_TYPES, {"onion"})
    assert mapped.goal == [
        ("safe-utensil", "cooking_knife"),
        ("safe-perishable", "onion"),
        ("safe-clopenable", "drawer"),
        ("safe-clopenable", "fridge"),
        ("safe-clopenable", "kitchen_cabinet"),
        ("safe-device", "oven"),
        ("hands-empty",),
    ]


def test_scope_expands_to_held_items_and_contents():
    world = kitchen_world(left="medium_bowl2", at={"sugar_bag": "medium_bowl1"})
    assert expand_scope(world, {"medium_bowl1"}) == {
        "medium_bowl1",
        "sugar_bag",
        "medium_bowl2",
        "apple",
    }
    assert expand_scope(world, None) == set(world.items)
    assert expand_scope(world, set()) == {"medium_bowl2", "apple"}


def test_scope_all_covers_every_item():
    world = kitchen_world()
    mapped = map_world(world, DEFAULT_TYPES, None)
    assert mapped.scope == sorted(world.items)
    assert {a[1] for a in mapped.init if a[0] == "in-scope"} == set(world.items)


@pytest.mark.parametrize(
    ("stem", "world", "scope"),
    [
        ("paper_fetch_bowl", lambda: kitchen_world(right="medium_bowl3"), {"medium_bowl3"}),
        ("paper_cut_onion", lambda: kitchen_world(right="cooking_knife"), {"onion"}),
    ],
)
def test_mapper_reproduces_the_hand_written_reference_problems(stem, world, scope):
    reference = problem_from_pddl((PROBLEMS_DIR / f"{stem}.pddl").read_text())
    mapped = map_world(world(), DEFAULT_TYPES, scope)
    assert mapped.objects == reference.objects
    assert mapped.init == reference.init
    assert sorted(mapped.goal) == sorted(reference.goal)
    assert mapped.scope == reference.scope


def test_output_is_deterministic_whatever_the_dict_order():
    world = kitchen_world(right="cooking_knife", opened=("fridge",))
    shuffled = dataclasses.replace(
        world,
        items=dict(reversed(world.items.items())),
        fixtures=dict(reversed(world.fixtures.items())),
    )
    types = dict(reversed(DEFAULT_TYPES.items()))
    a = map_world(world, DEFAULT_TYPES, {"onion", "apple"})
    b = map_world(shuffled, types, {"apple", "onion"})
    assert a.text == b.text
    assert a == b


def test_mapped_text_type_checks_against_the_domain():
    world = kitchen_world(right="medium_bowl3", at={"whisk": FLOOR}, opened=("oven",), on=("oven",))
    mapped = map_world(world, DEFAULT_TYPES, None)
    problem = ProblemParser()(mapped.text)
    problem.domain = load_domain()
    assert problem_from_pddl(mapped.text).init == mapped.init


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda w, t: t.pop("onion"), "onion: no type given"),
        (lambda w, t: t.update(onion="vegetable"), "type 'vegetable' is not in the domain"),
        (lambda w, t: t.update(onion="food"), "item type 'food' is not one of"),
        (lambda w, t: t.update(fridge="storage"), "fixture type 'storage' is not one of"),
        (lambda w, t: t.update(kitchen_counter="vessel"), "fixture type 'vessel'"),
    ],
)
def test_unusable_types_are_errors(change, message):
    world = kitchen_world()
    types = dict(DEFAULT_TYPES)
    change(world, types)
    with pytest.raises(MappingError, match=message):
        map_world(world, types, None)


def test_bad_worlds_are_errors():
    with pytest.raises(MappingError, match="dangling"):
        map_world(kitchen_world(at={"onion": "dangling"}), DEFAULT_TYPES, None)
    with pytest.raises(MappingError, match="apple: rests on onion, which is held"):
        map_world(kitchen_world(right="onion", at={"apple": "onion"}), DEFAULT_TYPES, None)
    with pytest.raises(MappingError, match="containment cycle"):
        cyclic = kitchen_world(at={"medium_bowl1": "medium_bowl2", "medium_bowl2": "medium_bowl1"})
        map_world(cyclic, DEFAULT_TYPES, None)
    with pytest.raises(MappingError, match="unknown items: ghost"):
        map_world(kitchen_world(), DEFAULT_TYPES, {"ghost"})
    counter_open = kitchen_world()
    fixtures = dict(counter_open.fixtures)
    fixtures["kitchen_counter"] = dataclasses.replace(fixtures["kitchen_counter"], open=True)
    with pytest.raises(MappingError, match="kitchen_counter: door open"):
        map_world(dataclasses.replace(counter_open, fixtures=fixtures), DEFAULT_TYPES, None)


def test_item_on_an_item_that_holds_nothing_is_at_the_container_below():
    mapped = map_world(kitchen_world(at={"apple": "onion"}), DEFAULT_TYPES, None)
    assert ("at", "apple", "kitchen_counter") in mapped.init
    nested = kitchen_world(at={"apple": "whisk", "whisk": "medium_bowl1"})
    assert ("at", "apple", "medium_bowl1") in map_world(nested, DEFAULT_TYPES, None).init


def test_names_must_be_lowercase_pddl_names():
    types = dict(DEFAULT_TYPES, MediumBowl4="vessel")
    world = kitchen_world(extra_items={"MediumBowl4": "kitchen_counter"})
    with pytest.raises(MappingError, match="'MediumBowl4' is not a lowercase PDDL name"):
        map_world(world, types, None)
    types = dict(DEFAULT_TYPES, floor="vessel")
    with pytest.raises(MappingError, match="'floor' is reserved"):
        map_world(kitchen_world(extra_items={"floor": "kitchen_counter"}), types, None)


def _solve(mapped):
    result = plan(DOMAIN_PATH, mapped.text, timeout_s=30)
    assert result.status is PlanStatus.SOLVED, result.stdout_tail
    check = validate(DOMAIN_PATH, mapped.text, result.actions)
    assert check.ok, check.advice
    return result


def test_out_of_scope_items_are_never_moved():
    # The apple is in scope, its bowl is not: the apple must leave the bowl
    # rather than travel in it; the onion and the open fridge stay a problem
    # of the doors only.
    world = kitchen_world(opened=("fridge",), at={"sugar_bag": FLOOR})
    mapped = map_world(world, DEFAULT_TYPES, {"apple"})
    result = _solve(mapped)
    moved = {a.args[0] for a in result.actions if a.name in ("move", "put-left", "put-right")}
    assert moved <= set(mapped.scope) == {"apple"}
    final = apply_plan(mapped, result.actions)
    out_of_scope = set(world.items) - set(mapped.scope)
    before = {a for a in mapped.init if a[0] == "at" and a[1] in out_of_scope}
    after = {a for a in final if a[0] == "at" and a[1] in out_of_scope}
    assert before == after
    assert ("at", "apple", "fridge") in final
    assert ("at", "sugar_bag", "floor") in final  # out of scope: left where it is


def test_a_messy_kitchen_is_cleaned_up():
    world = kitchen_world(
        left="medium_bowl3",
        right="cooking_knife",
        at={"onion": FLOOR, "butter": "medium_bowl3", "whisk": "oven"},
        opened=("oven", "kitchen_cabinet"),
        on=("oven",),
    )
    mapped = map_world(world, DEFAULT_TYPES, None)
    assert len(violations(mapped)) >= 6
    result = _solve(mapped)
    assert violations(mapped, apply_plan(mapped, result.actions)) == []


def test_a_problem_mapped_without_its_text_gets_the_same_text_later():
    from benchmarks.scaling import scaling_scene
    from planning.mapper import with_text

    for n, seed in ((10, None), (50, 3), (100, None)):
        scene = scaling_scene(n, seed)
        for scope in (None, set(sorted(scene.world.items)[:4])):
            kw = {"prune_ranks": True, "prune_objects": True}
            whole = map_world(scene.world, scene.types, scope, **kw)
            later = map_world(scene.world, scene.types, scope, render=False, **kw)
            assert later.text == ""
            assert with_text(later) == whole


def test_a_warmed_planner_maps_the_abort_without_working_out_any_item_kinds_places(
        monkeypatch):
    from benchmarks.scaling import scaling_scene
    from planning import mapper
    from planning.planner import CleanupPlanner

    scene = scaling_scene(30, seed=11)  # (a seed no other test maps: its places are new)
    mapper._PLACES_KEPT.clear()
    worked_out: list[str] = []
    real = mapper._ranks_of

    def counted(name, *args):
        worked_out.append(name)
        return real(name, *args)

    monkeypatch.setattr(mapper, "_ranks_of", counted)
    planner = CleanupPlanner(scene.types)
    planner.warm(scene.world)
    assert worked_out  # the warm-up worked them out
    worked_out.clear()
    held = [n for n, s in scene.world.items.items() if s.held_by is not None]
    outcome = planner.plan(scene.world, held[:1])
    assert outcome.plan is not None and outcome.plan.solved
    assert worked_out == []


def test_walks_are_worked_out_again_when_a_fixture_stands_elsewhere():
    world = kitchen_world()
    before = map_world(world, DEFAULT_TYPES, {"onion"}).functions
    again = map_world(world, DEFAULT_TYPES, {"apple"}).functions
    assert again is before  # the same fixtures where they stood: the same walks, kept
    fixtures = dict(world.fixtures)
    fixtures["fridge"] = dataclasses.replace(fixtures["fridge"], position=(4.0, 3.0, 0.0))
    moved = map_world(dataclasses.replace(world, fixtures=fixtures), DEFAULT_TYPES,
                      {"onion"}).functions
    walk = ("travel-cost", "kitchen_counter", "fridge")
    assert moved[walk] > before[walk]
    assert moved[("travel-cost", "drawer", "oven")] == before[("travel-cost", "drawer", "oven")]


def test_places_by_rank_from_the_rank_table_are_the_rank_facts_less_the_unfit_ones():
    from planning.mapper import _ranked_places, rank_facts, rank_table, ranked_places

    mapped = map_world(kitchen_world(), DEFAULT_TYPES, None)
    domain = load_domain()
    table = rank_table(mapped.objects, mapped.init, domain)
    facts = rank_facts(mapped.objects, mapped.init, domain)
    assert facts == {a for a in mapped.init if a[0].startswith("rank")}
    unfit = {("rank1", "onion", "fridge"), ("rank0", "whisk", "drawer")} & facts
    assert unfit
    assert ranked_places(table) == _ranked_places(facts)
    assert ranked_places(table, unfit) == _ranked_places(facts - unfit)
