"""The bench's scale rows in the real simulation and the real tree.

A generated YAML kitchen (benchmarks.generated_scenes.yaml_kitchen: per ten
items a counter, a fridge, a cabinet and a drawer, laid out by
sim.floor_plan) runs a one-step recipe (fetch an item to counter1) that is
aborted at tick 1, with `--cleanup all` or `relevant`, exactly as
`python -m executive run` runs it (run_recipe: the pybullet kitchen, the
py_trees tree, the warm planner worker, the streamed batches). The report
gives the first motion (`timings_ms.abort_to_first_motion`), the first plan
in hand and the first batch's insertion; the whole plan (mapping and every
batch, the planner's own `planning_ms`, what `timings_ms.planning` says once
the robot reaches the last batch) is read from the planner's outcome as soon
as it is done, because the robot would take minutes of simulated work to get
there: the run is then stopped at once, so a row costs the kitchen's build
and the planning, not the cleanup.

The symbolic rows (benchmarks/scaling.py: no simulation, no tree) stay in
the bench as a comparison.
"""

from __future__ import annotations

import re
import resource
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from executive.bundled import REPO_ROOT

SLACK_S = 15.0  # past the planner's own bound, the observer gives the run up


def write_kitchen(folder: Path, n_items: int, seed: int | None = None) -> Path:
    """The generated kitchen as a YAML scene file and a recipe next to it that
    fetches one item to counter1 and is aborted at tick 1; the recipe's path."""
    repo = str(REPO_ROOT)  # benchmarks/ are scripts in the repository, not a package
    if repo not in sys.path:
        sys.path.insert(0, repo)
    from benchmarks.generated_scenes import yaml_kitchen

    scene = yaml_kitchen(n_items, seed)
    folder.mkdir(parents=True, exist_ok=True)
    scene_path = folder / f"kitchen_{n_items}.yaml"
    scene_path.write_text(yaml.safe_dump(scene, sort_keys=False), encoding="utf-8")
    items: list[dict[str, Any]] = scene["items"]  # type: ignore[assignment]
    fixtures = {f["name"] for f in scene["fixtures"]}  # type: ignore[attr-defined]
    target = next((i["name"] for i in items if i["at"] in fixtures and i["at"] != "counter1"),
                  items[0]["name"] if items else None)
    recipe = {"name": f"bench-scale-{n_items}", "scene": scene_path.name,
              "steps": [{"fetch": {"object": target, "to": "counter1"}}] if target else
              [{"wait": {"seconds": 1}}],
              "abort": {"at_tick": 1}}
    recipe_path = folder / f"recipe_{n_items}.yaml"
    recipe_path.write_text(yaml.safe_dump(recipe, sort_keys=False), encoding="utf-8")
    return recipe_path


@dataclass
class _Observer:
    """A run view that watches the first cleanup's planner call and stops the
    run once it is done and the robot has moved (or the call is given up)."""

    inbox: Any
    limit_s: float
    replan: Any = None
    outcome: Any = None
    status: str = "running"
    done_after_ms: float | None = None  # the request to the planner call's end, as seen
    ticks: int = 0
    started: float = field(default_factory=time.perf_counter)

    def start(self, root: Any, ctx: Any) -> None:
        from behaviours.replan import Replan

        self.replan = next(n for n in root.iterate() if isinstance(n, Replan))

    def tick(self, root: Any, ctx: Any) -> None:
        self.ticks = ctx.tick
        stream = self.replan.stream if self.replan is not None else None
        future = stream.future if stream is not None else None
        landed = ctx.requests.landed
        if self.outcome is None and future is not None and future.done():
            try:
                self.outcome = future.result()
                self.status = "solved" if self.outcome.solved else "failed"
            except Exception as err:  # the run reports it too
                self.status = f"raised {type(err).__name__}"
            if landed is not None:
                self.done_after_ms = (time.perf_counter() - landed.requested_wall) * 1000
        moved = "abort_to_first_motion" in ctx.timings_ms
        if ctx.cleanup.attempts > 1 and self.outcome is None:
            self.status = "retried"  # the first attempt was given up: look no further
            self.inbox.hard_stop.set()
        elif self.outcome is not None and (moved or not self.outcome.actions):
            self.inbox.hard_stop.set()
        elif time.perf_counter() - self.started > self.limit_s:
            self.status = "timeout"
            self.inbox.hard_stop.set()

    def line(self, text: str) -> None:
        pass

    def stop(self) -> None:
        pass


def measure_real(size: int, scope: str, folder: Path, planner_timeout: float = 10.0,
                 improve_s: float = 0.5) -> dict[str, Any]:
    """One real run: a generated kitchen of `size` items, aborted at tick 1, with
    the CLI's defaults (`--planner-timeout 10 --improve 0.5`) unless told."""
    from executive.inputs.recipe import load_recipe
    from executive.requests.abort_sources import AbortQueue
    from executive.runner import RunOptions, run_recipe

    t0 = time.perf_counter()
    recipe = load_recipe(write_kitchen(folder, size))
    inbox = AbortQueue()
    observer = _Observer(inbox, limit_s=planner_timeout + SLACK_S + 0.02 * size)
    result = run_recipe(recipe, RunOptions(
        echo=None, keyboard=False, signals=False, cleanup=scope, inbox=inbox, view=observer,
        planner_timeout=planner_timeout, improve_s=improve_s, started=t0))
    wall = time.perf_counter() - t0
    report = result.report
    timings = report["timings_ms"]
    outcome = observer.outcome
    plan = outcome.plan if outcome is not None else None
    peaks = [a.peak_rss_kb for a in plan.attempts if a.peak_rss_kb] if plan is not None else []
    batches = max([1] + [int(m.group(1)) for a in (plan.attempts if plan is not None else [])
                         if (m := re.search(r"\[batch \d+/(\d+)\]", a.config))])
    solved = outcome is not None and outcome.solved
    return {
        "size": size, "scope": scope, "improve_s": improve_s,
        "fixtures": len(recipe.scene.fixtures), "items": len(recipe.scene.items),
        "scope_items": len(report.get("scope") or []),
        "run_start_ms": timings.get("run_start"),
        "abort_to_plan_ms": timings.get("abort_to_plan"),
        "batch_1_inserted_ms": timings.get("batch_1_inserted"),
        "first_motion_ms": timings.get("abort_to_first_motion"),
        "map_ms": outcome.mapping_ms if outcome is not None else None,
        "plan_ms": outcome.planning_ms if solved else None,
        "whole_ms": (outcome.mapping_ms + outcome.planning_ms) if solved else None,
        "done_after_ms": observer.done_after_ms,
        "batches": batches, "plan_length": len(outcome.actions) if solved else None,
        "cost": outcome.cost if solved else None, "status": observer.status,
        "valid": _valid(plan) if solved and plan is not None else None,
        "peak_rss_mb": max(peaks) / 1024 if peaks else None,
        "executive_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "ticks": report["ticks"], "wall_s": wall,
        "tick_period_ms": timings.get("tick_period_median"),
        "tick_period_planning_ms": timings.get("tick_period_median_planning"),
    }


def _valid(plan: Any) -> bool:
    repo = str(REPO_ROOT)
    if repo not in sys.path:
        sys.path.insert(0, repo)
    from benchmarks.scaling import _valid_in_child

    return _valid_in_child(plan.problem, plan.actions)


def bench_real_scaling(sizes: list[int], planner_timeout: float = 10.0,
                       improve_s: float = 0.5) -> list[dict[str, Any]]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-scale-") as tmp:
        for size in sizes:
            for scope in ("relevant", "all"):
                rows.append(measure_real(size, scope, Path(tmp), planner_timeout, improve_s))
    return rows


def print_table(rows: list[dict[str, Any]]) -> None:
    def f(v: float | None, spec: str = ".0f") -> str:
        return "-" if v is None else format(v, spec)

    print("real simulation and tree (run --cleanup SCOPE, aborted at tick 1; ms from the "
          "request)")
    print(f"{'items':>5} {'fixt':>4} {'scope':<8} {'in scope':>8} {'1st plan':>8} "
          f"{'1st batch':>9} {'1st motion':>10} {'whole':>6} {'batches':>7} {'length':>6} "
          f"{'cost':>6} {'FD MB':>5} {'start ms':>8} {'tick ms':>7} {'status':<8} valid")
    for r in rows:
        print(f"{r['size']:>5} {r['fixtures']:>4} {r['scope']:<8} {r['scope_items']:>8} "
              f"{f(r['abort_to_plan_ms']):>8} {f(r['batch_1_inserted_ms']):>9} "
              f"{f(r['first_motion_ms']):>10} {f(r['whole_ms']):>6} {r['batches']:>7} "
              f"{r['plan_length']!s:>6} {r['cost']!s:>6} {f(r['peak_rss_mb']):>5} "
              f"{f(r['run_start_ms']):>8} {f(r['tick_period_planning_ms'], '.1f'):>7} "
              f"{r['status']:<8} {r['valid']!s}")
