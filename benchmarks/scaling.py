"""Map + plan time of generated kitchens as they grow (used by `executive.tools.bench`).

    python benchmarks/scaling.py [--sizes 10 25 50 100] [--timeout 20]

Scenes come from benchmarks.generated_scenes, made harder the way an abort
finds a kitchen: both hands full, some items nested in bowls and cups, doors
open, the oven on. Each size is planned for scope `relevant` (the held items
plus three named ones: what a task touched) and `all` (every item), with
the run's planning face (planning.planner) asked for its first plan (`improve_s=0`)
within `--timeout` seconds; a size that does not finish says "timeout". A
scope of more than planning.batches.BATCH_ABOVE items is planned in batches
(the `batches` column); `first_plan_ms` is when the first one was ready.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import sys
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.generated_scenes import Scene, generated_scene
from planning.check import verify_plan
from planning.plan import PlanAction
from planning.planner import CleanupPlanner, PlannerSettings
from planning.problem import MappedProblem
from world.state import ItemState, WorldState

SIZES = (10, 25, 50, 100, 200, 400)
_NESTABLE = ("perishable", "utensil", "nonperishable")


def scaling_scene(n_items: int, seed: int | None = None) -> Scene:
    """A generated kitchen with two held items, ~1 item in 8 nested in a vessel,
    30% of the doors open and the oven on."""
    scene = generated_scene(n_items, seed=n_items if seed is None else seed, held=2,
                            open_doors=0.3, oven_on=True)
    world = scene.world
    items = dict(world.items)
    vessels = [n for n, s in items.items() if scene.types[n] == "vessel" and s.at is not None]
    load: dict[str, int] = dict.fromkeys(vessels, 0)
    for i, (name, state) in enumerate(sorted(items.items())):
        if not vessels or state.at is None or scene.types[name] not in _NESTABLE or i % 8:
            continue
        vessel = vessels[i % len(vessels)]
        if load[vessel] >= 2 or vessel == name:
            continue
        load[vessel] += 1
        host = items[vessel]
        items[name] = ItemState(name, state.kind, vessel, None, host.position, host.aabb,
                                dict(state.properties))
    nested = WorldState(sim_time=world.sim_time, robot=world.robot, items=items,
                        fixtures=world.fixtures)
    return Scene(nested, scene.types, set(items))


def relevant_scope(scene: Scene) -> set[str]:
    """What a task touched: the held items and three named others."""
    held = {n for n, s in scene.world.items.items() if s.held_by is not None}
    others = sorted(n for n in scene.world.items if n not in held)
    return held | set(others[:3])


@dataclass(frozen=True)
class ScaleRow:
    size: int
    scope: str
    scope_items: int
    map_ms: float
    plan_ms: float | None  # plan_cleanup total (first plan, checked); None: timeout/failed
    first_plan_ms: float | None  # to the first plan the robot could start on (first batch)
    batches: int  # planner problems (1: the whole scope at once)
    total_ms: float
    peak_rss_mb: float | None  # the planner's (translator or search, the larger)
    executive_rss_mb: float  # this process's peak so far (mapping, checking: sizes grow)
    plan_length: int | None
    cost: int | None  # the joined plan's cost (planning.check.plan_cost)
    status: str  # "solved", "timeout", "failed"
    valid: bool | None
    via: str

    def to_json(self) -> dict[str, object]:
        return dict(self.__dict__)


def _valid_in_child(problem: MappedProblem, actions: list[PlanAction]) -> bool:
    """The plan replayed on the whole problem (planning.check.verify_plan: one state
    kept, not all), in a forked child, so that what the replay holds never counts
    as this process's peak in the rows after it."""
    pid = os.fork()
    if pid == 0:  # the child: answer by exit code only
        code = 1
        try:
            code = 0 if verify_plan(problem, actions).ok else 1
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    return os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0


def measure(size: int, scope: str, *, timeout_s: float = 20.0, prune: bool = True,
            use_worker: bool | None = None) -> ScaleRow:
    """One size and scope: map, plan (first plan), check."""
    scene = scaling_scene(size)
    items = relevant_scope(scene) if scope == "relevant" else set(scene.world.items)
    planner = CleanupPlanner(scene.types, settings=PlannerSettings(
        timeout_s=timeout_s, improve_s=0.0, use_worker=use_worker, prune=prune))
    outcome = planner.plan(scene.world, items)
    map_ms, plan_ms = outcome.mapping_ms, outcome.planning_ms
    result = outcome.plan
    assert result is not None
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    rss = [a.peak_rss_kb for a in result.attempts if a.peak_rss_kb]
    via = ",".join(sorted({a.via for a in result.attempts if a.via}))
    batches = max([1] + [int(m.group(1)) for a in result.attempts
                         if (m := re.search(r"\[batch \d+/(\d+)\]", a.config))])
    peak = max(rss) / 1024 if rss else None
    if not result.solved:
        timed_out = any(a.status in ("TIMEOUT", "SKIPPED") for a in result.attempts)
        return ScaleRow(size, scope, len(items), map_ms, None, None, batches, map_ms + plan_ms,
                        peak, own, None, None, "timeout" if timed_out else "failed", None, via)
    valid = _valid_in_child(result.problem, result.actions)
    return ScaleRow(size, scope, len(items), map_ms, plan_ms, result.first_plan_ms, batches,
                    map_ms + plan_ms, peak, own, len(result.actions), result.cost, "solved",
                    valid, via)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=list(SIZES))
    parser.add_argument("--timeout", type=float, default=20.0)
    parser.add_argument("--no-prune", action="store_true")
    parser.add_argument("--driver", action="store_true", help="the driver subprocess, no worker")
    args = parser.parse_args(argv)
    for size in args.sizes:
        for scope in ("relevant", "all"):
            row = measure(size, scope, timeout_s=args.timeout, prune=not args.no_prune,
                          use_worker=False if args.driver else None)
            print(row, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
