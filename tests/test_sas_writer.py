"""planning/sas_writer.py against Fast Downward's translator: the same task, state
by state (tests/sas_tasks.py steps both), on the paper scenes, generated
kitchens (held items, the floor, a hot oven, a small fridge, hot food) and a
large kitchen's batches; and the warm worker planning with it."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest
from sas_tasks import SasTask, compare_walks

from benchmarks.generated_scenes import generated_scene
from benchmarks.scaling import scaling_scene
from planning.batches import batch_problem, split_scope
from planning.check import check_plan
from planning.domain import DOMAIN_PATH, PROBLEMS_DIR
from planning.evaluator import evaluator
from planning.fd_domain import planner_domain
from planning.mapper import map_world
from planning.sas_writer import DOMAIN_DIGEST, Declined, domain_digest, sas_text
from planning.worker import PlanningWorker
from world.state import HOT_C

PRUNE = {"prune_stowed": True, "prune_ranks": True, "prune_objects": True}


def _view(problem_text: str) -> str:
    return planner_domain(DOMAIN_PATH, problem_text).read_text()


def _translated(tmp_path: Path, domain_text: str, problem_text: str) -> str:
    """The translator's task, from a fresh translator process (as the driver runs it)."""
    (tmp_path / "d.pddl").write_text(domain_text)
    (tmp_path / "p.pddl").write_text(problem_text)
    out = tmp_path / "t.sas"
    subprocess.run([sys.executable, "-m", "fast_downward.translate", "d.pddl", "p.pddl",
                    "--sas-file", str(out)], cwd=tmp_path, check=True, capture_output=True)
    return out.read_text()


def _generated(n: int, seed: int, hot: bool = False):
    scene = generated_scene(n, seed=100 * n + seed, held=seed % 3, open_doors=0.3,
                            oven_on=seed == 2, fridge_capacity=2 if seed == 1 else None)
    world = scene.world
    if hot:  # the first two things, hot (a vessel among them when there is one)
        names = sorted(world.items, key=lambda x: scene.types[x] != "vessel")[:2]
        items = {n_: dataclasses.replace(s, temperature=HOT_C + 40 if n_ in names
                                         else s.temperature)
                 for n_, s in world.items.items()}
        world = dataclasses.replace(world, items=items)
    return map_world(world, scene.types, scene.scope).text


def _batches(n: int, count: int, monkeypatch) -> list[str]:
    """The texts of the batches a real batched cleanup plans: `count` item
    batches, the last one and a door batch, each from the state the batches
    before it leave."""
    import planning.batches as batches

    texts: list[str] = []
    real = batches.plan_problem

    def recorded(sub, *args, **kwargs):
        texts.append(sub.text)
        return real(sub, *args, **kwargs)

    monkeypatch.setattr(batches, "plan_problem", recorded)
    scene = scaling_scene(n)
    problem = map_world(scene.world, scene.types, None, **PRUNE)
    assert batches.plan_in_batches(problem, deadline_s=60.0, improve_s=0.0).solved
    monkeypatch.undo()
    doors = [t for t in texts if "(in-scope" not in t]
    items = [t for t in texts if "(in-scope" in t]
    assert doors and len(items) > count
    return [*items[:count], items[-1], doors[0]]


CORPUS = {
    **{f"gen-{n}-{seed}": (lambda n=n, seed=seed: _generated(n, seed))
       for n, seed in [(2, 0), (3, 1), (5, 2), (7, 2), (8, 1)]},
    "gen-6-hot": lambda: _generated(6, 2, hot=True),
    "gen-4-hot": lambda: _generated(4, 0, hot=True),
    **{path.stem: path.read_text for path in sorted(PROBLEMS_DIR.glob("*.pddl"))},
}


def _plan_steps(task: SasTask, plan_text: str):
    by_name = {}
    for op in task.operators:
        by_name.setdefault(op.name, []).append(op)
    state = task.closed(task.init)
    for line in plan_text.splitlines():
        if line.startswith(";") or not line.strip():
            continue
        name = line.strip()[1:-1]
        op = next(o for o in by_name[name] if o in task.applicable(state))
        state = task.apply(op, state)
    return state


def _agree(tmp_path: Path, problem_text: str, seed: int) -> int:
    domain = _view(problem_text)
    theirs = SasTask.parse(_translated(tmp_path, domain, problem_text))
    ours = SasTask.parse(sas_text(domain, problem_text))
    return compare_walks(theirs, ours, walks=4, steps=50, seed=seed)


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_the_written_task_steps_like_the_translators(tmp_path, name):
    assert _agree(tmp_path, CORPUS[name](), seed=len(name)) >= 40


def test_a_large_kitchens_batches_step_like_the_translators(tmp_path, monkeypatch):
    texts = _batches(100, 3, monkeypatch)
    assert len(texts) == 5
    for i, text in enumerate(texts):
        (tmp_path / str(i)).mkdir()
        assert _agree(tmp_path / str(i), text, seed=i) >= 20


def test_the_translators_plan_reaches_the_goal_in_the_written_task(monkeypatch):
    """Random walks seldom reach a goal; a plan does. It is stepped in our task,
    state by state, by name, and the goal holds at its end."""
    from planning.fast_downward import plan

    for text in (_generated(7, 2), _batches(50, 1, monkeypatch)[0]):
        domain = _view(text)
        ours = SasTask.parse(sas_text(domain, text))
        result = plan(DOMAIN_PATH, text, 60, use_worker=False)
        assert result.solved
        plan_text = "\n".join(f"({a.name} {' '.join(a.args)})" for a in result.actions)
        end = _plan_steps(ours, plan_text)
        assert ours.goal_holds(end)
        assert not ours.goal_holds(ours.closed(ours.init))


def test_the_digest_is_the_planner_domains():
    """Failing here means pddl/kitchen.pddl changed: planning/sas_writer.py must
    mirror the change (then set DOMAIN_DIGEST to the digest below)."""
    text = _view(_generated(3, 0))
    assert domain_digest(text) == DOMAIN_DIGEST, domain_digest(text)


def test_it_declines_what_it_is_not_written_for():
    cleanup = _generated(3, 0)
    domain = _view(cleanup)
    with pytest.raises(Declined, match="domain"):
        sas_text(domain.replace("(increase (total-cost) 5)", "(increase (total-cost) 6)", 1),
                 cleanup)
    with pytest.raises(Declined, match="goal"):
        sas_text(domain, cleanup.replace("(hands-empty)", "(opened fridge)"))
    first_cost = next(line for line in cleanup.splitlines() if "(travel-cost" in line)
    with pytest.raises(Declined, match="travel-cost"):
        sas_text(domain, cleanup.replace(first_cost, ""))
    with pytest.raises(Declined, match="predicate"):
        sas_text(domain, cleanup.replace("(:init", "(:init (sticky fridge)"))
    with pytest.raises(Declined, match="undefined object nowhere"):
        sas_text(domain, cleanup.replace("(:init", "(:init (at fridge nowhere)"))
    # a goal no cleanup states: the planner gives the whole domain, not the view
    other = cleanup.replace("(hands-empty)", "(opened fridge)")
    with pytest.raises(Declined, match="domain"):
        sas_text(planner_domain(DOMAIN_PATH, other).read_text(), other)


def test_the_warm_worker_plans_with_it_and_falls_back_to_the_translator():
    scene = scaling_scene(50)
    problem = map_world(scene.world, scene.types, None, **PRUNE)
    state = frozenset(a for a in problem.init if a[0] not in evaluator().derived_predicates)
    first = batch_problem(problem, state, split_scope(problem)[0])
    text = first.text
    other = _generated(3, 0).replace("(hands-empty)", "(hands-empty) (left-free)")
    worker = PlanningWorker()
    try:  # (the domain files as planning/fast_downward.py names them)
        written = worker.plan(planner_domain(DOMAIN_PATH, text), text, 30)
        worker.sas_writer = False
        translated = worker.plan(planner_domain(DOMAIN_PATH, text), text, 30)
        worker.sas_writer = True
        declined = worker.plan(planner_domain(DOMAIN_PATH, other), other, 30)
    finally:
        worker.close()
    assert written.solved and written.sas_by == "sas_writer"
    assert translated.solved and translated.sas_by == "translator"
    assert declined.solved and declined.sas_by == "translator"
    for result in (written, translated):
        assert check_plan(first, result.actions).ok


def test_a_deadline_stops_the_writer_and_the_worker_stays():
    """The writer runs in the worker's own process (no child to kill): a big
    unbatched kitchen takes it about a second, so the deadline interrupts it."""
    from test_planning_fast_downward import _big_problem

    big = _big_problem(120)
    small = _generated(3, 0)
    worker = PlanningWorker()
    try:
        worker.start()
        pid = worker.pid
        stopped = worker.plan(planner_domain(DOMAIN_PATH, big), big, 0.3)
        after = worker.plan(planner_domain(DOMAIN_PATH, small), small, 30)
        same = worker.pid == pid
    finally:
        worker.close()
    assert stopped.status.name == "TIMEOUT" and stopped.sas_by == "sas_writer"
    assert same and worker.restarts == 0
    assert after.solved and after.sas_by == "sas_writer"
