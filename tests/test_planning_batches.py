"""Large cleanups in batches (planning.batches): how the scope is split, what each
batch asks for, and that the joined plan is right for the whole problem."""

from __future__ import annotations

import dataclasses

from test_planning_worlds import DEFAULT_TYPES, kitchen_world

from benchmarks.generated_scenes import generated_scene
from benchmarks.scaling import scaling_scene
from planning.batches import (
    BATCH_ABOVE,
    BATCH_ITEMS,
    batch_problem,
    door_batches,
    doors_to_close,
    plan_in_batches,
    split_scope,
)
from planning.check import check_plan
from planning.cleanup import COSTED, batched, plan_cleanup
from planning.evaluator import evaluator
from planning.mapper import map_world
from planning.undone import ChangeLog

PRUNE = {"prune_stowed": True, "prune_ranks": True, "prune_objects": True}


def _problem(n: int):
    scene = scaling_scene(n)
    return map_world(scene.world, scene.types, None, **PRUNE)


def test_batches_cover_the_scope_once_held_first_contents_with_their_vessel():
    problem = _problem(50)
    batches = split_scope(problem, 6)
    flat = [x for b in batches for x in b]
    assert sorted(flat) == problem.scope and len(flat) == len(set(flat))
    held = {a[1] for a in problem.init if a[0] in ("holding-left", "holding-right")}
    assert held and held <= set(batches[0])
    where = {x: i for i, b in enumerate(batches) for x in b}
    nested = [(a[1], a[2]) for a in problem.init if a[0] == "at" and a[2] in where]
    assert nested, "the generated kitchen nests items in vessels"
    assert all(where[x] == where[v] for x, v in nested)
    assert all(len(b) <= 6 + 2 for b in batches)  # a vessel's contents may overflow a batch


def test_only_the_last_batch_asks_for_doors_and_devices():
    problem = _problem(50)
    batches = split_scope(problem)
    state = frozenset(a for a in problem.init if a[0] not in evaluator().derived_predicates)
    first = batch_problem(problem, state, batches[0], last=False)
    last = batch_problem(problem, state, batches[-1], last=True, index=len(batches) - 1)
    fixtures = set(problem.roles)
    assert not [g for g in first.goal if len(g) > 1 and g[1] in fixtures]
    assert [g for g in last.goal if g[0] == "safe-clopenable"]
    assert {g[1] for g in first.goal if len(g) > 1} == set(batches[0])
    assert {a[1] for a in first.init if a[0] == "in-scope"} == set(batches[0])
    assert first.goal[-1] == ("hands-empty",) == last.goal[-1]
    # a batch states its own facts: of a hidden item, only where it rests (the counts)
    hidden_items = first.hidden - fixtures
    assert hidden_items
    about_hidden = {a[0] for a in first.init if any(x in hidden_items for x in a[1:])}
    assert about_hidden <= {"at"}
    assert len(first.init) < len(state)


def test_a_large_scope_is_planned_in_batches_and_the_joined_plan_checks_on_the_whole():
    problem = _problem(50)
    assert len(problem.scope) > BATCH_ABOVE
    result = plan_cleanup(problem, 120, improve_s=0.0)
    assert result.solved, result.notes
    assert result.config.startswith("batches of")
    assert any("[batch 2/" in a.config for a in result.attempts)
    assert any(n.startswith("planned in") for n in result.notes)
    assert result.first_plan_ms is not None and result.first_plan_ms < result.total_ms
    assert len(result.explanation) == len(result.actions)
    # the doors come last, in batches of their own: no item moves after the first of them
    opened = {a[1] for a in problem.init if a[0] == "opened"}
    assert opened
    first_close = min(i for i, a in enumerate(result.actions) if a.name == "close")
    tail = result.actions[first_close:]
    assert not [a for a in tail if a.name.startswith(("pick", "put"))]
    assert {a.args[0] for a in tail if a.name == "close"} >= opened - {
        a.args[0] for a in result.actions[:first_close] if a.name == "close"}
    # the independent check: replay the whole plan on the whole world, and VAL
    assert check_plan(problem, result.actions, use_val=None).ok
    scene = scaling_scene(50)
    unpruned = map_world(scene.world, scene.types, None, prune_stowed=True)
    assert check_plan(unpruned, result.actions).ok


def test_each_checked_batch_is_handed_over_at_once_and_they_join_into_the_plan():
    problem = _problem(25)
    handed: list[list] = []
    result = plan_cleanup(problem, 120, improve_s=0.0, on_batch=handed.append)
    assert result.solved, result.notes
    batches = max(int(a.config.rsplit("/", 1)[1].rstrip("]")) for a in result.attempts
                  if "[batch " in a.config)
    assert 1 < len(handed) <= batches  # (a batch with nothing to do hands nothing over)
    assert [a for b in handed for a in b] == result.actions
    assert check_plan(problem, result.actions, use_val=None).ok


def test_cancelling_stops_the_batches_not_yet_planned():
    problem = _problem(25)
    handed: list[list] = []
    result = plan_cleanup(problem, 120, improve_s=0.0, on_batch=handed.append,
                          cancelled=lambda: bool(handed))
    assert not result.solved and result.actions == []
    assert len(handed) == 1
    assert {a.config.rsplit("[batch ", 1)[1].split("/")[0] for a in result.attempts} == {"1"}
    assert any(n.startswith("cancelled before batch 2 of") for n in result.notes)


def test_a_cancel_while_a_batch_is_planned_stops_that_planner_call():
    problem = _problem(25)
    asked = [0]

    def cancelled() -> bool:  # true from its third question on: inside batch 1's call
        asked[0] += 1
        return asked[0] >= 3

    result = plan_cleanup(problem, 120, improve_s=0.0, cancelled=cancelled)
    assert not result.solved and result.actions == []
    assert [a.status for a in result.attempts] == ["CANCELLED"]
    assert "[batch 1/" in result.attempts[0].config
    assert any(n.startswith("cancelled while planning batch 1 of") for n in result.notes)


def test_batches_cost_little_more_than_one_problem():
    problem = _problem(25)
    batched = plan_cleanup(problem, 120, improve_s=0.0)
    single = plan_cleanup(problem, 120, improve_s=0.0, batch_items=0)
    assert batched.solved and single.solved
    assert batched.config.startswith("batches") and not single.config.startswith("batches")
    assert batched.cost <= single.cost * 1.5, (batched.cost, single.cost)


def test_door_batches_walk_nearest_first_and_cover_every_open_door():
    problem = _problem(100)
    state = frozenset(a for a in problem.init if a[0] not in evaluator().derived_predicates)
    batches = door_batches(problem, state, 4)
    flat = [f for b in batches for f in b]
    wanted = {a[1] for a in state if a[0] in ("opened", "turned-on")}
    assert sorted(flat) == sorted(wanted) and all(len(b) <= 4 for b in batches)
    robot = next(a[1] for a in state if a[0] == "robot-at")
    costs = {f: problem.functions.get(("travel-cost", robot, f), 0) for f in wanted}
    assert costs[flat[0]] == min(costs.values())
    door = batch_problem(problem, state, [], doors=batches[0], index=0)
    assert {g[1] for g in door.goal if len(g) > 1} == set(batches[0])
    assert not {a[1] for a in door.init if a[0] == "in-scope"}


def test_a_batch_gives_the_planner_no_slots_for_a_fixture_it_cannot_fill():
    problem = _problem(50)
    state = frozenset(a for a in problem.init if a[0] not in evaluator().derived_predicates)
    batches = split_scope(problem)
    relaxed_any = False
    for i, batch in enumerate(batches[:3]):
        sub = batch_problem(problem, state, batch, index=i)
        counted = {a[1] for a in sub.init if a[0] == "cap-level"}
        shown_caps = {f for f in counted if f not in sub.hidden}
        relaxed = {f for f in shown_caps if f"(cap-level {f} " not in sub.text}
        for f in relaxed:  # the planner reads it as uncapped, the facts keep its slots
            assert f"(uncapped {f})" in sub.text
            assert ("uncapped", f) not in sub.init
        relaxed_any |= bool(relaxed)
        # the planner's plan for the batch is checked on the batch's own facts
        result = plan_cleanup(sub, 60, improve_s=0.0, batch_items=0)
        assert result.solved, result.notes
        assert check_plan(sub, result.actions).ok
    assert relaxed_any, "some batch has a counted fixture it cannot fill"


def test_the_first_batch_is_planned_before_the_whole_kitchen_is_judged(monkeypatch):
    import planning.batches as batches
    import planning.cleanup as cleanup

    problem = _problem(50)
    full = len(problem.goal)
    judged: list[int] = []  # goal atoms per judgement, in order
    seen_at_first_batch: list[list[int]] = []
    real = batches.unmet_goals

    def spy(p, facts=None, **kw):
        judged.append(len(p.goal))
        return real(p, facts, **kw)

    monkeypatch.setattr(batches, "unmet_goals", spy)
    monkeypatch.setattr(cleanup, "unmet_goals", spy)

    def on_batch(actions):
        if not seen_at_first_batch:
            seen_at_first_batch.append(list(judged))

    first, more = batches.first_pending(problem)
    pending = batches.pending_items(problem)
    held = {a[1] for a in problem.init if a[0] in ("holding-left", "holding-right")}
    assert more and held <= set(first) and set(first) <= pending
    judged.clear()
    result = plan_cleanup(problem, 120, improve_s=0.0, on_batch=on_batch)
    assert result.solved, result.notes
    assert seen_at_first_batch and seen_at_first_batch[0]
    assert all(n < full for n in seen_at_first_batch[0])  # only a few units' goals
    assert full in judged  # the whole kitchen is judged after it (and at the end)
    assert check_plan(problem, result.actions).ok


def test_the_one_state_replay_gives_check_plans_verdicts():
    from planning.check import verify_plan

    problem = _problem(50)
    result = plan_cleanup(problem, 120, improve_s=0.0)
    assert result.solved, result.notes
    plan = list(result.actions)
    first_put = next(i for i, a in enumerate(plan) if a.name.startswith("put"))
    cases = {
        "whole": plan,
        "a step left out": plan[:first_put - 1] + plan[first_put:],
        "stopped halfway": plan[:len(plan) // 2],
    }
    verdicts = {name: (verify_plan(problem, acts), check_plan(problem, acts))
                for name, acts in cases.items()}
    for name, (one_state, traced) in verdicts.items():
        assert (one_state.ok, one_state.reason) == (traced.ok, traced.reason), name
    assert verdicts["whole"][0].ok
    assert verdicts["a step left out"][0].reason.startswith("not applicable")
    assert verdicts["stopped halfway"][0].reason.startswith("unsafe after the plan")


def test_many_open_doors_are_closed_in_streamed_door_batches_each_at_its_cheapest():
    # nothing in scope, 14 doors and the oven: more than one batch of doors
    scene = generated_scene(100, seed=100, held=0, open_doors=0.6, oven_on=True)
    problem = map_world(scene.world, scene.types, [], **PRUNE)
    state = frozenset(a for a in problem.init if a[0] not in evaluator().derived_predicates)
    doors = doors_to_close(problem)
    assert not problem.scope and len(doors) > BATCH_ITEMS
    assert batched(problem)
    handed: list[list] = []
    quick = plan_cleanup(problem, 120, improve_s=0.0, on_batch=handed.append)
    assert quick.solved and quick.config.startswith("batches"), quick.notes
    assert len(handed) == len(door_batches(problem, state)) > 1
    assert [a for b in handed for a in b] == quick.actions
    assert all(sum(a.name in ("close", "turn-off") for a in b) <= BATCH_ITEMS for b in handed)
    assert check_plan(problem, quick.actions, use_val=None).ok
    # each door batch by A* (its cheapest walk), so improving has nothing to add
    assert {a.config.split(" [")[0] for a in quick.attempts} == {"optimal"}, quick.attempts
    improved = plan_cleanup(problem, 120, improve_s=0.5)
    assert improved.solved and improved.cost == quick.cost
    # and no dearer than the costed search's walks, batch by batch
    costed = plan_cleanup(problem, 120, improve_s=0.5, configs=[COSTED])
    assert costed.solved and quick.cost <= costed.cost, (quick.cost, costed.cost)


def _full_fridge_world():
    """A fridge of room 3 holding the knife, the apple and the butter: the onion on
    the counter is put away while the fridge is full, and not once it has room."""
    world = kitchen_world(at={"cooking_knife": "fridge", "apple": "fridge",
                              "onion": "kitchen_counter"})
    fixtures = dict(world.fixtures)
    fixtures["fridge"] = dataclasses.replace(fixtures["fridge"], capacity=3)
    return dataclasses.replace(world, fixtures=fixtures), DEFAULT_TYPES


def test_a_batch_that_frees_room_sends_an_item_safe_only_while_it_was_full_there():
    from planning.goals import unmet_goals

    world, types = _full_fridge_world()
    problem = map_world(world, types, {"cooking_knife", "apple", "onion"})
    assert [g[1] for g in unmet_goals(problem)] == ["cooking_knife"]  # the onion is safe now
    result = plan_in_batches(problem, 30, batch_items=1, improve_s=0)
    assert result.solved, result.notes
    assert "1 item(s) a later batch made misplaced: one more batch" in result.notes
    steps = [(a.name.split("-")[0], *a.args) for a in result.actions]  # (either hand)
    knife_out = steps.index(("pick", "cooking_knife", "fridge"))
    assert steps.index(("put", "onion", "fridge")) > knife_out
    assert check_plan(problem, result.actions).ok


def test_the_items_judged_again_are_those_a_later_batch_can_have_undone():
    log = ChangeLog({"onion": [("rank1", "onion", "fridge"), ("rank3", "onion", "counter")],
                     "cup": [("rank1", "cup", "cabinet")],
                     "tea": [("rank1", "tea", "cabinet")],
                     "spoon": [("rank0", "spoon", "drawer")]},
                    stops={"fridge", "counter", "cabinet", "drawer", "floor"})
    start = frozenset({("at", "onion", "counter"), ("at", "cup", "cabinet"),
                       ("at", "tea", "cup"), ("at", "spoon", "drawer"),
                       ("filled", "fridge", "l1"), ("filled", "drawer", "l1")})
    log.known_safe(["onion", "cup", "tea", "spoon"], 1)
    # batch 2 takes something out of the fridge and out of the drawer (their slots
    # change) and puts a fork into the cup
    after = (start - {("filled", "fridge", "l1"), ("filled", "drawer", "l1")}) | {
        ("at", "fork", "cup")}
    log.record(start, after, 2)
    # the onion rests in a place of rank 3: the fridge's room decides it; the cup
    # and the tea move with the fork; the spoon is in its best place already
    assert log.suspects(["onion", "cup", "tea", "spoon"], after) == {"onion", "cup", "tea"}
    log.known_safe(["onion", "cup", "tea"], 2)  # what batch 2 left safe is safe after it
    assert log.suspects(["onion", "cup", "tea", "spoon"], after) == set()


def test_no_item_a_later_batch_undid_is_left_out_of_the_judgement(monkeypatch):
    from planning import undone
    from planning.goals import unmet_goals

    checked = []
    real = undone.ChangeLog.suspects

    def spy(self, items, state):
        out = real(self, items, state)
        items = set(items)
        whole = {a[1] for a in unmet_goals(problem, frozenset(state) | ranks)
                 if len(a) > 1 and a[1] in items}
        checked.append(whole - out)
        return out

    monkeypatch.setattr(undone.ChangeLog, "suspects", spy)
    for n, seed in ((40, 1), (60, 2)):
        scene = generated_scene(n, seed=seed, held=1, open_doors=0.5)
        problem = map_world(scene.world, scene.types, set(scene.world.items), render=False)
        ranks = frozenset(a for a in problem.init if a[0].startswith("rank"))
        assert plan_in_batches(problem, 60, batch_items=4, improve_s=0).solved
    world, types = _full_fridge_world()
    problem = map_world(world, types, {"cooking_knife", "apple", "onion"})
    ranks = frozenset(a for a in problem.init if a[0].startswith("rank"))
    assert plan_in_batches(problem, 30, batch_items=1, improve_s=0).solved
    assert checked and all(missed == set() for missed in checked)


def test_batches_are_not_improved_and_one_batch_is(monkeypatch):
    # Several batches: each takes its first plan (the robot waits for them in
    # turn); a scope that is one batch is improved as one problem would be.
    from planning import batches

    real = batches.plan_problem
    asked: list[float | None] = []

    def recorded(sub, left, **kw):
        asked.append(kw["improve_s"])
        return real(sub, left, **kw)

    monkeypatch.setattr(batches, "plan_problem", recorded)
    result = plan_in_batches(_problem(50), 60.0, improve_s=3.0)
    assert result.solved, result.notes
    assert len(asked) > 2 and set(asked) == {0.0}, asked
    asked.clear()
    scene = generated_scene(100, seed=100, held=0, open_doors=0.2)
    problem = map_world(scene.world, scene.types, [], **PRUNE)
    assert 0 < len(doors_to_close(problem)) <= BATCH_ITEMS
    assert plan_in_batches(problem, 60.0, improve_s=0.3).solved
    assert asked == [0.3], asked


def test_a_batch_counts_a_fixtures_slots_from_the_lowest_count_it_can_leave():
    from planning.batches import _rebased_slots

    init = [
        *[("filled", "fridge", f"lvl-{i}") for i in range(1, 8)],  # 7 of 8 full
        ("cap-level", "fridge", "lvl-8"),
        ("at", "milk", "fridge"),  # in scope: the batch may take it out
        ("at", "cheese", "fridge"),  # not in scope: stays
        *[("filled", "drawer", f"lvl-{i}") for i in range(1, 5)],  # 4 of 6, none takeable
        ("cap-level", "drawer", "lvl-6"),
        *[("filled", "shelf", f"lvl-{i}") for i in range(1, 4)],  # overfull: 3 in 2
        ("cap-level", "shelf", "lvl-2"),
        ("uncapped", "counter"),
        ("next", "lvl-1", "lvl-2"),
    ]
    out = set(_rebased_slots(init, {"milk"}))
    # the fridge can go down to 6: one filled slot of two shown
    assert {a for a in out if a[1] == "fridge" and a[0] in ("filled", "cap-level")} == {
        ("filled", "fridge", "lvl-1"), ("cap-level", "fridge", "lvl-2")}
    # the drawer never goes below 4: none filled of two
    assert {a for a in out if a[1] == "drawer"} == {("cap-level", "drawer", "lvl-2")}
    # an overfull shelf with nothing to take shows no free slot, as before
    assert {a for a in out if a[1] == "shelf"} == set()
    assert {("uncapped", "counter"), ("next", "lvl-1", "lvl-2"), ("at", "milk", "fridge"),
            ("at", "cheese", "fridge")} <= out
    # everything counted may be taken out: unchanged
    takeable = [("filled", "fridge", "lvl-1"), ("cap-level", "fridge", "lvl-2"),
                ("at", "milk", "fridge")]
    assert _rebased_slots(takeable, {"milk"}) == takeable


def test_a_batch_with_rebased_slots_plans_what_the_real_counts_allow():
    problem = _problem(100)
    state = frozenset(a for a in problem.init if a[0] not in evaluator().derived_predicates)
    rebased_any = False
    for i, batch in enumerate(split_scope(problem)[:6]):
        sub = batch_problem(problem, state, batch, index=i)
        real = {a[1]: a[2] for a in sub.init if a[0] == "cap-level" and a[1] not in sub.hidden}
        shown = [f for f, level in real.items() if f"(cap-level {f} {level})" not in sub.text
                 and f"(uncapped {f})" not in sub.text]
        rebased_any |= bool(shown)
        result = plan_cleanup(sub, 60, improve_s=0.0, batch_items=0)
        assert result.solved, result.notes
        assert check_plan(sub, result.actions).ok  # the real counts, replayed
    assert rebased_any, "some batch counts a fixture's slots from above zero"




def test_the_next_batch_is_planned_while_this_one_is_checked(monkeypatch):
    # Each batch after the first is planned (on the helper thread) from the state
    # the previous plan leaves, while that plan is checked; every batch once.
    import threading

    planned: list[tuple[str, bool]] = []  # (thread, checked by the ladder)
    overlap: list[bool] = []  # a check made while the next batch was being planned

    def recorded_plan(sub, kw):
        planned.append((threading.current_thread().name, kw["check"]))

    def recorded_check(plan):
        overlap.append(any(t.name.startswith("batch-ahead") and t.is_alive()
                           for t in threading.enumerate()))
        return None

    result = _batches_watched(monkeypatch, recorded_plan, recorded_check)
    solved = [a for a in result.attempts if a.status == "SOLVED"]
    assert len(solved) == len(planned) == len(overlap) > 3  # no batch planned twice
    assert all(not checked for _, checked in planned)  # each checked by the batches
    ahead = [name for name, _ in planned if name.startswith("batch-ahead")]
    assert len(ahead) >= len(planned) // 2, planned
    assert any(overlap)
    assert not [t for t in threading.enumerate() if t.name.startswith("batch-ahead")]


def test_a_batch_that_fails_its_check_drops_the_one_planned_ahead(monkeypatch):
    # The second batch's plan is called bad: the third, planned from the state it
    # would leave, is stopped and dropped; the second is planned again with the
    # ladder's own check, and the third from the state that plan leaves.
    from planning.check import PlanCheck

    checks: list[int] = []
    calls: list[tuple[str, bool]] = []

    def recorded_plan(sub, kw):
        calls.append((sub.name, kw["check"]))

    def failing_second(plan):
        checks.append(1)
        return PlanCheck(False, "called bad by the test") if len(checks) == 2 else None

    result = _batches_watched(monkeypatch, recorded_plan, failing_second)
    bad = [a for a in result.attempts if a.status == "INVALID"]
    assert len(bad) == 1 and bad[0].detail == "called bad by the test"
    assert "[batch 2/" in bad[0].config
    # batch 2 planned twice, the second time checked by the ladder; batch 3 twice
    # (ahead of the failed check, then again)
    names = [name for name, _ in calls]
    assert names.count(names[1]) == 2 and (names[1], True) in calls
    assert names.count(names[2]) == 2


def _batches_watched(monkeypatch, on_plan, on_check):
    """A 50-item kitchen planned in batches with each planner call shown to
    `on_plan(problem, keywords)` and each batch check to `on_check(plan)` (its
    verdict, or None for the real one's); the result, solved and valid."""
    from planning import batches

    real_plan, real_check = batches.plan_problem, batches.check_result

    def plan(sub, left, **kw):
        on_plan(sub, kw)
        return real_plan(sub, left, **kw)

    def check(result, **kw):
        verdict = on_check(result)
        return real_check(result, **kw) if verdict is None else verdict

    monkeypatch.setattr(batches, "plan_problem", plan)
    monkeypatch.setattr(batches, "check_result", check)
    problem = _problem(50)
    result = plan_in_batches(problem, 60.0, improve_s=0)
    assert result.solved, result.notes
    assert check_plan(problem, result.actions).ok
    return result
