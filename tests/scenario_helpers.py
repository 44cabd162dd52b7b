"""Running bundled recipes in-process for the scenario tests, quietly, with
the tree snapshots shown in pytest's output (without -s)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import pytest

from executive.inputs.recipe import AbortTrigger, Recipe, load_recipe
from executive.runner import RunOptions, RunResult, run_recipe

ROOT = Path(__file__).resolve().parent.parent


def recipe(name: str, abort: AbortTrigger | str | None = "keep") -> Recipe:
    loaded = load_recipe(ROOT / "recipes" / f"{name}.yaml")
    if abort != "keep":
        loaded = dataclasses.replace(loaded, abort=abort)
    return loaded


def run_quietly(r: Recipe, **options: Any) -> RunResult:
    options.setdefault("keyboard", False)
    options.setdefault("signals", False)
    # first plans only: the tests judge safety, not cost; the paper scenario tests and
    # benchmarks/plan_quality.py exercise the cost-aware improvement
    options.setdefault("improve_s", 0.0)
    lines: list[str] = []
    result = run_recipe(r, RunOptions(echo=lines.append, **options))
    return result


def show_snapshots(capsys: pytest.CaptureFixture[str], result: RunResult, title: str) -> None:
    """Print the tree snapshots past pytest's capture, so they appear in the test output."""
    with capsys.disabled():
        print(f"\n==== {title}: tree snapshots ====")
        for label, text in result.snapshots:
            print(f"-- {label} --\n{text}")
        print(f"==== {title}: outcome {result.report['outcome']}, safe {result.report['safe']}, "
              f"plan {result.report['plan']} ====")


def plan_scene_cleanup(scene: Any) -> Any:
    """Build `scene`, look, judge it unsafe, plan a cleanup of every item through
    the planning face, and check the plan: solved, VAL-valid on its problem, and
    safe once applied. Returns the CleanupOutcome (scene names)."""
    from executive.inputs.knowledge import classify_scene
    from ontology_client import Classifier
    from planning import safety
    from planning.domain import DOMAIN_PATH
    from planning.planner import CleanupPlanner, PlannerSettings
    from planning.val import validate
    from sim.kitchen import Kitchen
    from sim.room import look

    knowledge = classify_scene(scene, Classifier())
    planner = CleanupPlanner(knowledge.types, settings=PlannerSettings(
        timeout_s=60.0, improve_s=0.0, prune=False))
    with Kitchen(scene) as kitchen:  # room measured as a run measures it
        world = look(kitchen, lambda seen: planner.room_wanted(seen, None))
    for item in scene.items:  # the sim laid every item where the scene says
        assert world.items[item.name].at == item.at, item.name
    assert not planner.judge(world, None).safe, "the scene starts unsafe"
    outcome = planner.plan(world, None)
    assert outcome.solved, outcome.notes
    plan = outcome.plan
    assert validate(DOMAIN_PATH, plan.problem.text, plan.actions).ok
    # every goal the plan can reach is reached (a full storage may leave a next-best place)
    assert not safety.unmet(plan.problem, safety.apply_plan(plan.problem, plan.actions))
    return outcome
