"""`python -m executive plan SCENE`: what the robot would do if aborted right now.

The scene is built in the simulation and looked at, exactly as on an abort,
so the problem printed is the one a run would plan on.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

from executive.errors import EXIT_OK, EXIT_UNSAFE, InputError
from executive.knowledge import classify_scene
from executive.scene_file import bundled_scene_path, load_scene_file
from ontology_client import Classifier
from planning import fast_downward, mapper, safety
from planning.domain import DOMAIN_PATH
from planning.fast_downward import PlanStatus
from sim.kitchen import Kitchen


def _scene_path(ref: str) -> Path:
    bundled = bundled_scene_path(ref) if "/" not in ref and not ref.endswith(
        (".yaml", ".yml", ".json")) else None
    path = bundled or Path(ref)
    if not path.is_file():
        raise InputError([f"{ref}:1: no such scene file or bundled scene"])
    return path


def main_plan(ref: str, pddl_out: Path | None, timeout: float, ontology: str) -> int:
    scene = load_scene_file(_scene_path(ref))
    knowledge = classify_scene(scene, Classifier(ontology))
    with Kitchen(scene) as kitchen:
        world = kitchen.snapshot()
    problem = mapper.map_world(world, knowledge.types, None)
    before = safety.violations(problem)
    print(f"scene {scene.name}: {len(scene.items)} items, {len(scene.fixtures)} fixtures")
    for name, record in knowledge.records.items():
        print(f"  {name:<18} {record['type']:<22} {record['source']:<10} {record['evidence']}")
    print("unsafe now: " + ("; ".join(v.message for v in before) if before else "nothing"))
    if pddl_out is not None:
        pddl_out.mkdir(parents=True, exist_ok=True)
        (pddl_out / "problem.pddl").write_text(problem.text, encoding="utf-8")
        shutil.copyfile(DOMAIN_PATH, pddl_out / "domain.pddl")
        print(f"wrote {pddl_out / 'domain.pddl'} and {pddl_out / 'problem.pddl'}")
    t0 = time.perf_counter()
    result = fast_downward.plan(DOMAIN_PATH, problem.text, timeout_s=timeout)
    elapsed = (time.perf_counter() - t0) * 1000
    if result.status is not PlanStatus.SOLVED:
        print(f"no plan: {result.status.name} after {elapsed:.0f} ms")
        return EXIT_UNSAFE
    print(f"plan ({len(result.actions)} actions, cost {result.cost}, {elapsed:.0f} ms):")
    for i, action in enumerate(result.actions, 1):
        print(f"  {i}. {action}")
    return EXIT_OK
