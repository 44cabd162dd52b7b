"""The safety verifier: the domain's own derived predicates evaluated in Python,
cross-checked against VAL (which evaluates the same file) and Fast Downward."""

from __future__ import annotations

import dataclasses
import random
import re

import pytest
from pddl.parser.domain import DomainParser
from test_planning_worlds import DEFAULT_TYPES, FLOOR, kitchen_world

from benchmarks.scaling import scaling_scene
from planning.domain import DOMAIN_PATH
from planning.errors import DomainError, PlanExecutionError
from planning.evaluator import Evaluator, evaluator
from planning.fast_downward import PlanAction, PlanStatus, plan
from planning.goals import unmet_goals
from planning.mapper import map_world
from planning.safety import _goal_part, apply_plan, violations, where
from planning.val import validate
from world.state import FixtureState, WorldState


def _messages(world: WorldState, scope=None, types=DEFAULT_TYPES) -> list[str]:
    return [v.message for v in violations(map_world(world, types, scope))]


def _with_fixture(world: WorldState, name: str, kind: str) -> WorldState:
    fixtures = dict(world.fixtures)
    fixtures[name] = FixtureState(name, kind, False, False, None, None, (0.0, 0.0, 0.0))
    return dataclasses.replace(world, fixtures=fixtures)


def test_a_tidy_kitchen_has_no_violations():
    tidy = kitchen_world(at={"apple": "fridge", "onion": "fridge"})
    assert _messages(tidy) == []


def test_the_default_scene_is_unsafe_only_for_its_perishables():
    assert _messages(kitchen_world()) == [
        "apple: perishable not in fridge",
        "onion: perishable not in fridge",
    ]


TIDY = {"apple": "fridge", "onion": "fridge"}


@pytest.mark.parametrize(
    ("world", "message", "detail"),
    [
        (
            dict(at={"onion": "kitchen_counter"}),
            "onion: perishable not in fridge",
            "at kitchen_counter",
        ),
        (
            dict(right="cooking_knife"),
            "cooking_knife: utensil not put away",
            "held in the right hand",
        ),
        (dict(right="cooking_knife"), "right hand holds cooking_knife", ""),
        (dict(left="whisk"), "left hand holds whisk", ""),
        (dict(at={"medium_bowl1": FLOOR}), "medium_bowl1: vessel not put away", "on the floor"),
        (dict(at={"sugar_bag": FLOOR}), "sugar_bag: nonperishable not put away", "on the floor"),
        (dict(at={"whisk": "oven"}), "whisk: utensil not put away", "at oven"),
        (dict(opened=("fridge",)), "fridge: door open", ""),
        (dict(opened=("drawer",)), "drawer: door open", ""),
        (dict(on=("oven",)), "oven: device on", ""),
        (dict(opened=("oven",)), "oven: door open", ""),
        (
            dict(right="medium_bowl3", at={"butter": "medium_bowl3"}),
            "butter: perishable not in fridge",
            "in medium_bowl3, held in the right hand",
        ),
        (
            dict(at={"butter": "medium_bowl1"}),
            "butter: perishable not in fridge",
            "in medium_bowl1 in kitchen_cabinet",
        ),
    ],
)
def test_each_rule_has_its_message(world, message, detail):
    options = dict(world)
    at = dict(TIDY, **options.pop("at", {}))
    found = violations(map_world(kitchen_world(at=at, **options), DEFAULT_TYPES, None))
    assert [(v.message, v.detail) for v in found if v.message == message] == [(message, detail)]
    assert len(found) == len({v.message for v in found})


def test_disposables_go_to_a_storage_or_the_trash():
    types = dict(DEFAULT_TYPES, paper_towel="disposable", trash_can="trash_can")
    # The counter is only the fallback: with room in the trash can, not put away.
    for where_, safe in ((FLOOR, False), ("trash_can", True), ("kitchen_counter", False)):
        world = kitchen_world(at=dict(TIDY, paper_towel=where_))
        world = _with_fixture(world, "trash_can", "TrashCan")
        msgs = _messages(world, types=types)
        assert msgs == ([] if safe else ["paper_towel: disposable not put away"])


def test_paper_exception_a_bowl_of_perishables_may_stay_in_the_fridge():
    with_apple = kitchen_world(at=dict(TIDY, medium_bowl1="fridge", apple="medium_bowl1"))
    assert _messages(with_apple) == []
    sugar_too = kitchen_world(
        at=dict(TIDY, medium_bowl1="fridge", apple="medium_bowl1", sugar_bag="medium_bowl1")
    )
    assert _messages(sugar_too) == []
    empty_bowl = kitchen_world(at=dict(TIDY, medium_bowl1="fridge"))
    assert _messages(empty_bowl) == ["medium_bowl1: vessel not put away"]
    knife_with_apple = kitchen_world(
        at=dict(TIDY, medium_bowl1="fridge", apple="medium_bowl1", whisk="medium_bowl1")
    )
    assert _messages(knife_with_apple) == ["whisk: utensil not put away"]


def test_out_of_scope_items_are_not_judged():
    world = kitchen_world(at={"sugar_bag": FLOOR})
    assert _messages(world, scope={"medium_bowl1"}) == []
    assert "sugar_bag: nonperishable not put away" in _messages(world, scope={"sugar_bag"})


def test_where_describes_locations():
    init = map_world(kitchen_world(right="medium_bowl3"), DEFAULT_TYPES, None).init
    assert where("apple", init) == "in medium_bowl2 in kitchen_cabinet"
    assert where("onion", init) == "at kitchen_counter"
    assert where("medium_bowl3", init) == "held in the right hand"
    assert where("nothing", init) == "nowhere known"


# --- cross-checks against VAL and Fast Downward -------------------------------------------

_VAL_UNMET = re.compile(r"Satisfy derived predicate \(([^()]*)\)")


def _random_world(rng: random.Random) -> tuple[WorldState, set[str] | None]:
    world = kitchen_world()
    fixtures = sorted(world.fixtures)
    vessels = sorted(n for n in world.items if DEFAULT_TYPES[n] == "vessel")
    others = sorted(n for n in world.items if n not in vessels)
    hands = rng.sample([*vessels, *others], rng.randint(0, 2))
    left, right = [*hands, None, None][:2]
    at: dict[str, object] = {}
    placed: list[str] = []
    for name in [*vessels, *others]:  # vessels first: only earlier vessels can hold later ones
        at[name] = rng.choice([*fixtures, *placed, FLOOR, FLOOR])
        if name in vessels:
            placed.append(name)
    doors = tuple(f for f in ("kitchen_cabinet", "drawer", "fridge", "oven") if rng.random() < 0.4)
    on = ("oven",) if rng.random() < 0.4 else ()
    scope = None if rng.random() < 0.5 else set(rng.sample(sorted(world.items), 3))
    return kitchen_world(left=left, right=right, at=at, opened=doors, on=on), scope


@pytest.mark.parametrize("seed", range(25))
def test_python_evaluator_agrees_with_val_on_random_states(seed):
    world, scope = _random_world(random.Random(seed))
    mapped = map_world(world, DEFAULT_TYPES, scope)
    python_unmet = {v.atom for v in violations(mapped)}
    check = validate(DOMAIN_PATH, mapped.text, [])
    val_unmet = {tuple(m.split()) for m in _VAL_UNMET.findall(check.output)}
    assert check.ok == (not python_unmet)
    assert python_unmet == val_unmet


@pytest.mark.parametrize("seed", range(4))
def test_after_the_fd_plan_the_python_evaluator_says_safe(seed):
    world, scope = _random_world(random.Random(1000 + seed))
    mapped = map_world(world, DEFAULT_TYPES, scope)
    result = plan(DOMAIN_PATH, mapped.text, timeout_s=30)
    assert result.status is PlanStatus.SOLVED, result.stdout_tail
    assert violations(mapped, apply_plan(mapped, result.actions)) == []
    assert validate(DOMAIN_PATH, mapped.text, result.actions).ok


def test_apply_plan_names_the_failing_step():
    mapped = map_world(kitchen_world(right="cooking_knife"), DEFAULT_TYPES, {"onion"})
    actions = [
        PlanAction("put-right", ("cooking_knife", "kitchen_counter")),
        PlanAction("pick-left", ("onion", "fridge")),
    ]
    with pytest.raises(PlanExecutionError, match=r"step 2 \(pick-left onion fridge\)"):
        apply_plan(mapped, actions)
    with pytest.raises(PlanExecutionError, match="unknown action 'fly'"):
        apply_plan(mapped, [PlanAction("fly", ("onion",))])
    with pytest.raises(PlanExecutionError, match="takes 1 arguments, got 2"):
        apply_plan(mapped, [PlanAction("open", ("fridge", "oven"))])


def test_apply_plan_moves_contents_with_their_vessel():
    mapped = map_world(kitchen_world(right="medium_bowl2"), DEFAULT_TYPES, None)
    final = apply_plan(
        mapped,
        [
            PlanAction("navigate", ("kitchen_counter", "fridge")),
            PlanAction("open", ("fridge",)),
            PlanAction("put-right", ("medium_bowl2", "fridge")),
        ],
    )
    assert ("at", "medium_bowl2", "fridge") in final
    assert ("at", "apple", "medium_bowl2") in final
    assert ("holding-right", "medium_bowl2") not in final
    assert "apple: perishable not in fridge" not in [v.message for v in violations(mapped, final)]


# --- the evaluator on small domains of its own ---------------------------------------------

_TINY = """
(define (domain tiny)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :universal-preconditions :existential-preconditions :derived-predicates)
  (:types thing)
  (:predicates (p ?x - thing) (edge ?x - thing ?y - thing)
               (path ?x - thing ?y - thing) (q ?x - thing) (lonely ?x - thing)
               (all-p) (some-lonely-p) (ok ?x - thing))
  (:derived (path ?x - thing ?y - thing)
    (or (edge ?x ?y) (exists (?z - thing) (and (edge ?x ?z) (path ?z ?y)))))
  (:derived (q ?x - thing) (exists (?y - thing) (path ?x ?y)))
  (:derived (lonely ?x - thing) (not (q ?x)))
  (:derived (all-p) (forall (?x - thing) (p ?x)))
  (:derived (some-lonely-p) (exists (?x - thing) (and (lonely ?x) (p ?x))))
  (:derived (ok ?x - thing) (imply (p ?x) (q ?x)))
  (:action noop :parameters () :precondition (and) :effect (and)))
"""


def _tiny(facts, objects=("a", "b", "c", "d")):
    ev = Evaluator(DomainParser()(_TINY))
    return ev.closure(facts, {o: "thing" for o in objects})


def test_evaluator_recursion_negation_forall_and_imply():
    state = _tiny({("edge", "a", "b"), ("edge", "b", "c"), ("p", "c"), ("p", "a")})
    assert {("path", "a", "b"), ("path", "a", "c"), ("path", "b", "c")} == {
        a for a in state if a[0] == "path"
    }
    assert {a[1] for a in state if a[0] == "q"} == {"a", "b"}
    assert {a[1] for a in state if a[0] == "lonely"} == {"c", "d"}  # stratified negation
    assert ("all-p",) not in state
    assert ("some-lonely-p",) in state  # c is lonely and p
    assert {a[1] for a in state if a[0] == "ok"} == {"a", "b", "d"}  # p(c) but not q(c)
    everything_p = _tiny({("p", o) for o in "abcd"})
    assert ("all-p",) in everything_p


def test_evaluator_rejects_unstratifiable_negation():
    text = _TINY.replace("(:derived (lonely ?x - thing) (not (q ?x)))", "").replace(
        "(:derived (q ?x - thing) (exists (?y - thing) (path ?x ?y)))",
        "(:derived (q ?x - thing) (not (q ?x)))",
    )
    with pytest.raises(DomainError, match="not stratifiable"):
        Evaluator(DomainParser()(text))


def test_derived_atoms_decided_on_demand_agree_with_the_fixpoint():
    """Plan steps and goals are decided top-down from the rules (planning.evaluator):
    every step of a real plan and every goal, with nested vessels, slots and doors,
    against the closure of every derived predicate."""
    from benchmarks.scaling import relevant_scope, scaling_scene
    from planning.cleanup import plan_cleanup
    from planning.evaluator import evaluator

    scene = scaling_scene(25)
    problem = map_world(scene.world, scene.types, relevant_scope(scene) | set(
        sorted(scene.world.items)[:6]))
    result = plan_cleanup(problem, 60, improve_s=0.0)
    assert result.solved, result.notes
    ev = evaluator()
    fixpoint = Evaluator(ev.domain)
    fixpoint._lazy_ok = False  # the closure of every derived predicate, step by step
    lazy_state = fixpoint_state = frozenset(
        a for a in result.problem.init if a[0] not in ev.derived_predicates)
    objects = result.problem.objects
    probes = [(name, *args) for name, rules in ev.rules.items() for params, _ in rules[:1]
              for args in [tuple(sorted(o for o in objects)[:len(params)])]]
    for action in result.actions:
        lazy_state = ev.apply(action.name, tuple(action.args), lazy_state, objects)
        fixpoint_state = fixpoint.apply(action.name, tuple(action.args), fixpoint_state, objects)
        assert lazy_state == fixpoint_state, action
        closed = ev.closure(lazy_state, objects)
        derived = [a for a in closed if a[0] in ev.derived_predicates]
        wanted = derived[:200] + result.problem.goal + probes
        assert ev.decide(wanted, lazy_state, objects) == frozenset(
            a for a in wanted if a in closed)


def test_a_cycle_in_the_facts_falls_back_to_the_fixpoint():
    """Two vessels each resting in the other: the demand-driven evaluation meets an
    atom needing itself and the fixpoint decides instead."""
    from planning.evaluator import _Cyclic, _Facts, _Lazy, evaluator

    ev = evaluator()
    objects = {"a": "vessel", "b": "vessel", "counter": "notclopenablestorage",
               "shelf": "notclopenablestorage"}
    facts = [("at", "a", "b"), ("at", "b", "a"), ("at", "a", "counter")]
    wanted = [("transitive-at", "b", "counter"), ("transitive-at", "a", "a"),
              ("transitive-at", "a", "shelf"), ("in-storage", "b")]
    lazy = _Lazy(ev.rules, _Facts(facts), ev._objects(objects))
    with pytest.raises(_Cyclic):
        lazy.derived(("transitive-at", "a", "shelf"))
    closed = ev.closure(facts, objects)
    assert ev.decide(wanted, facts, objects) == frozenset(a for a in wanted if a in closed)
    assert ("transitive-at", "b", "counter") in closed


def test_a_door_an_abort_left_ajar_is_unsafe_and_opened_the_rest_of_the_way_before_use() -> None:
    # Found by the every-tick sweep: the salad aborted as the fridge door began to
    # open (7% of the way) was "open" to the planner, which put the bowl straight
    # in; the door, barely open, left no spot behind it. An ajar door is its own
    # fact: never safe, closed by `close`, and opened fully before anything goes in.
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from benchmarks.generated_scenes import generated_scene
    from planning.planner import CleanupPlanner, PlannerSettings

    scene = generated_scene(4, 3, held=1, open_doors=0.0)
    world = scene.world
    held = world.robot.left
    fridge = dataclasses.replace(world.fixtures["fridge"], open=True, door_fraction=0.07)
    items = {**world.items, held: dataclasses.replace(world.items[held], kind="Milk")}
    world = dataclasses.replace(world, fixtures={**world.fixtures, "fridge": fridge}, items=items)
    types = {**scene.types, held: "perishable"}
    planner = CleanupPlanner(types, settings=PlannerSettings(improve_s=0.0, anticipate=False))
    assert "fridge: door open" in planner.judge(world, None).violations
    outcome = planner.plan(world, None)
    assert "(ajar fridge)" in outcome.problem_pddl and "(opened fridge)" not in outcome.problem_pddl
    steps = [(a.name, a.args) for a in outcome.actions]
    put = next(i for i, (n, args) in enumerate(steps) if n.startswith("put") and "fridge" in args)
    opened = next(i for i, (n, args) in enumerate(steps) if n == "open" and args == ("fridge",))
    assert opened < put
    assert steps.index(("close", ("fridge",))) > put


@pytest.mark.parametrize("seed", range(3))
def test_a_few_items_are_judged_without_what_the_open_fixtures_hold(seed):
    # A door's goal reads only the door: judging three items of a 100-item kitchen
    # reads those items, where they rest and the fixtures, not the other items.
    scene = scaling_scene(100, seed=seed)
    few = set(random.Random(seed).sample(sorted(scene.world.items), 3))
    problem = map_world(scene.world, scene.types, few, render=False)
    ev = evaluator(DOMAIN_PATH)
    basic = ev.basic_facts(problem.init)
    assert any(g[0] == "safe-clopenable" and ("opened", g[1]) in basic for g in problem.goal)
    objects, _facts = _goal_part(problem, basic)
    items = set(scene.world.items)
    assert len(objects.keys() & items) <= 3 * 4  # the few, their vessels and contents
    whole = ev.closure(basic, problem.objects, only={a[0] for a in problem.goal})
    assert unmet_goals(problem) == [g for g in problem.goal if g not in whole]
    assert unmet_goals(problem)  # (the open doors at least)


def _traced_states(n: int, seed: int):
    from benchmarks.generated_scenes import generated_scene
    from planning.batches import plan_in_batches
    from planning.check import states

    scene = generated_scene(n, seed=seed, held=2, open_doors=0.5, oven_on=True)
    problem = map_world(scene.world, scene.types, set(scene.world.items), render=False)
    result = plan_in_batches(problem, 60, batch_items=6, improve_s=0)
    assert result.solved
    return problem, states(problem, result.actions)


@pytest.mark.parametrize(("n", "seed"), [(40, 1), (60, 2)])
def test_kept_verdicts_give_the_judgement_of_the_whole_kitchen_at_every_step(n, seed):
    # Items' verdicts kept by what they read (planning.judged): at every step of a
    # cleanup (items picked, held, nested, put where a better place fills up),
    # the same unmet goals as closing the rules over the whole kitchen.
    from planning import goals

    problem, trace = _traced_states(n, seed)
    ev = evaluator(DOMAIN_PATH)
    assert len([g for g in problem.goal if g[0].startswith("safe-")]) > goals.KEEP_ABOVE
    for state in trace[::2]:
        whole = ev.closure(ev.basic_facts(state), problem.objects,
                           only={a[0] for a in problem.goal})
        assert unmet_goals(problem, state) == [g for g in problem.goal if g not in whole]


def test_a_judgement_after_one_item_moved_judges_that_item_again_and_no_other(monkeypatch):
    from planning import goals
    from planning.problem import ITEM_GOALS

    scene = scaling_scene(100, seed=7)
    problem = map_world(scene.world, scene.types, set(scene.world.items), render=False)
    unmet_goals(problem)  # every verdict kept
    asked = []
    real = goals._unmet

    def spy(problem, basic, goal, domain_path):
        asked.append([g[1] for g in goal if g[0] in ITEM_GOALS])
        return real(problem, basic, goal, domain_path)

    monkeypatch.setattr(goals, "_unmet", spy)
    holders = {a[2] for a in problem.init if a[0] == "at"}
    at = next(a for a in sorted(problem.init)
              if a[0] == "at" and a[2] == "counter2" and a[1] not in holders)
    moved = (problem.init - {at}) | {("at", at[1], "counter3")}
    unmet_goals(problem, moved)
    assert {x for goal in asked for x in goal} == {at[1]}


def test_an_item_in_its_best_place_keeps_its_verdict_when_another_such_place_fills(
        monkeypatch):
    # Only places ranked better than where an item rests can unstow it
    # (pddl/kitchen.pddl: stowed): filling a second rank-1 place judges again the
    # items resting in worse places that rank it, not those already in a rank-1 one.
    from planning import goals
    from planning.problem import ITEM_GOALS

    scene = scaling_scene(100, seed=7)
    problem = map_world(scene.world, scene.types, set(scene.world.items), render=False)
    init = problem.init
    caps = {a[1]: a[2] for a in init if a[0] == "cap-level"}
    where = {a[1]: a[2] for a in init if a[0] == "at"}
    rank1: dict[str, set[str]] = {}
    for a in init:
        if a[0] == "rank1":
            rank1.setdefault(a[1], set()).add(a[2])
    filled = {a[1:] for a in init if a[0] == "filled"}
    # an item in a rank-1 place, and another rank-1 place of it with room and slots
    x, other = next((x, f) for x in sorted(rank1) if where.get(x) in rank1[x]
                    for f in sorted(rank1[x] - {where[x]})
                    if f in caps and (f, caps[f]) not in filled)
    unmet_goals(problem)  # every verdict kept
    asked: list[str] = []
    real = goals._unmet

    def spy(problem, basic, goal, domain_path):
        asked.extend(g[1] for g in goal if g[0] in ITEM_GOALS)
        return real(problem, basic, goal, domain_path)

    monkeypatch.setattr(goals, "_unmet", spy)
    top = int(caps[other].removeprefix("lvl-"))
    full = init | {("filled", other, f"lvl-{k}") for k in range(1, top + 1)}
    unmet_goals(problem, full)
    assert x not in asked
    worse = [y for y, places in rank1.items() if other in places
             and where.get(y) in problem.roles and where[y] not in places]
    assert worse and set(worse) <= set(asked)
