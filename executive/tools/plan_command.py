"""`python -m executive plan SCENE`: what the robot would do if aborted right now.

The scene is built in the simulation and looked at, exactly as on an abort,
so the problem printed is the one a run would plan on.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

from executive.errors import EXIT_OK, EXIT_UNSAFE, InputError
from executive.inputs.knowledge import classify_scene
from executive.inputs.scenes import build_kitchen, bundled_scene_path, load_scene_file
from ontology_client import Classifier
from planning.domain import DOMAIN_PATH
from planning.planner import CleanupPlanner, PlannerSettings


def _scene_path(ref: str) -> Path:
    bundled = bundled_scene_path(ref) if "/" not in ref and not ref.endswith(
        (".yaml", ".yml", ".json")) else None
    path = bundled or Path(ref)
    if not path.is_file():
        raise InputError([f"{ref}:1: no such scene file or bundled scene"])
    return path


def main_plan(ref: str, pddl_out: Path | None, timeout: float, ontology: str,
              improve_s: float = 1.0) -> int:
    scene = load_scene_file(_scene_path(ref))
    knowledge = classify_scene(scene, Classifier(ontology))
    with build_kitchen(scene) as kitchen:
        world = kitchen.snapshot()
    planner = CleanupPlanner(  # as a run's planner: the same pruning, ladder and batches
        knowledge.types, store_in={i.name: i.store_in for i in scene.items if i.store_in},
        evidence={n: r["evidence"] for n, r in knowledge.records.items()},
        settings=PlannerSettings(timeout_s=timeout, improve_s=improve_s))
    before = planner.judge(world, None)
    print(f"scene {scene.name}: {len(scene.items)} items, {len(scene.fixtures)} fixtures")
    for name, record in knowledge.records.items():
        print(f"  {name:<18} {record['type']:<22} {record['source']:<10} {record['evidence']}")
    for note in knowledge.notes:
        print(f"knowledge: {note}")
    print("unsafe now: " + ("; ".join(before.violations) if before.violations else "nothing"))
    t0 = time.perf_counter()
    result = planner.plan(world, None)
    elapsed = (time.perf_counter() - t0) * 1000
    if pddl_out is not None and result.problem_pddl is not None:
        pddl_out.mkdir(parents=True, exist_ok=True)
        (pddl_out / "problem.pddl").write_text(result.problem_pddl, encoding="utf-8")
        shutil.copyfile(DOMAIN_PATH, pddl_out / "domain.pddl")
        print(f"wrote {pddl_out / 'domain.pddl'} and {pddl_out / 'problem.pddl'}")
    for note in result.notes:
        print(f"note: {note}")
    if not result.solved:
        print(f"no plan after {elapsed:.0f} ms: " + "; ".join(result.attempts))
        print("safe stop instead:")
        for i, line in enumerate(result.explanation, 1):
            print(f"  {i}. {line}")
        return EXIT_UNSAFE
    print(f"plan ({len(result.actions)} actions, cost {result.cost}, by {result.config}, "
          f"{elapsed:.0f} ms):")
    for i, line in enumerate(result.explanation or [str(a) for a in result.actions], 1):
        print(f"  {i}. {line}")
    return EXIT_OK
