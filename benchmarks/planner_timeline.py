"""Where an abort's planning time goes in the real simulation: a timeline.

    python benchmarks/planner_timeline.py [--items 400] [--scope all] [--lines 40]
                                          [--improve 0.5]

Runs the bench's real-simulation row (executive.tools.bench_scale.measure_real:
a generated YAML kitchen, `run --cleanup SCOPE`, aborted at tick 1) with the
planner's steps timed as they happen: the looks (tick thread), the mappings,
the judgements, each batch's problem, Fast Downward call and check (planner
thread). Times are ms from the start look. It prints the row's figures, how
the batches ended, the first `--lines` steps, and a summary: each step's
calls and total, and the planner thread's time between its steps (the change
log, replays, the tree's insertions, the interpreter's lock). `--improve` is
the run's improvement time. Timing wrappers only: the
planning is the run's own. No timing assertions: numbers are this machine's.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import behaviours.context as context
import planning.batches as batches
import planning.cleanup as cleanup
import planning.ladder as ladder
import planning.planner as planner

Step = tuple[str, float, float, str]  # what, ms from the start look, ms it took, thread


def _timed(owner: Any, name: str, label: str, steps: list[Step], t0: list[float]) -> None:
    real: Callable[..., Any] = getattr(owner, name)

    def timed(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        if not t0 and label == "look":
            t0.append(start)
        try:
            return real(*args, **kwargs)
        finally:
            if t0:
                steps.append((label, (start - t0[0]) * 1000,
                              (time.perf_counter() - start) * 1000,
                              threading.current_thread().name))

    setattr(owner, name, timed)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--items", type=int, default=400)
    parser.add_argument("--scope", choices=("relevant", "all"), default="all")
    parser.add_argument("--lines", type=int, default=40)
    parser.add_argument("--improve", type=float, default=0.5)
    args = parser.parse_args(argv)
    steps: list[Step] = []
    t0: list[float] = []
    for owner, name, label in (
            (context.RunContext, "look", "look"),
            (planner.CleanupPlanner, "_map", "map"),
            (cleanup, "first_pending", "first batch chosen"),
            (batches, "unmet_goals", "kitchen judged"),
            (batches, "batch_problem", "batch problem"),
            (ladder, "_call", "Fast Downward"),
            (ladder, "check_plan", "plan checked")):
        _timed(owner, name, label, steps, t0)
    ended: list[str] = []
    real_batches = cleanup.plan_in_batches

    def batches_ended(*a: Any, **k: Any) -> Any:
        result = real_batches(*a, **k)
        ended.append(f"batches: solved {result.solved}; " + "; ".join(result.notes[-2:]))
        return result

    cleanup.plan_in_batches = batches_ended
    from executive.tools.bench_scale import measure_real

    with tempfile.TemporaryDirectory(prefix="timeline-") as tmp:
        row = measure_real(args.items, args.scope, Path(tmp), improve_s=args.improve)
    for key in ("status", "first_motion_ms", "whole_ms", "batches", "cost"):
        print(f"{key}: {row[key]}")
    print(*ended, sep="\n")
    for label, at, took, thread in steps[:args.lines]:
        print(f"{label:<20} at {at:8.1f} took {took:7.1f}  {thread}")
    _summary(steps)
    return 0


def _summary(steps: list[Step]) -> None:
    """Calls and ms per step, and the planner thread's span not in any step."""
    planning = [s for s in steps if s[3] != "MainThread"]
    if not planning:
        return
    print(f"\n{'step':<20} {'calls':>5} {'total ms':>9} {'median':>7}")
    for label in dict.fromkeys(s[0] for s in planning):
        took = sorted(s[2] for s in planning if s[0] == label)
        print(f"{label:<20} {len(took):>5} {sum(took):>9.1f} {took[len(took) // 2]:>7.1f}")
    span = max(s[1] + s[2] for s in planning) - min(s[1] for s in planning)
    # (steps nest: a judgement inside a batch problem is counted once, in the outer)
    covered, end = 0.0, -1.0
    for _, at, took, _ in sorted(planning, key=lambda s: s[1]):
        if at + took > end:
            covered += at + took - max(at, end)
            end = at + took
    print(f"{'between the steps':<20} {'':>5} {span - covered:>9.1f}")
    print(f"{'planner thread span':<20} {'':>5} {span:>9.1f}")


if __name__ == "__main__":
    raise SystemExit(main())
