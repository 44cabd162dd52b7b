"""Where an abort's planning time goes in the real simulation: a timeline.

    python benchmarks/planner_timeline.py [--items 400] [--scope all] [--lines 40]

Runs the bench's real-simulation row (executive.tools.bench_scale.measure_real:
a generated YAML kitchen, `run --cleanup SCOPE`, aborted at tick 1) with the
planner's steps timed as they happen: the looks (tick thread), the mappings,
the judgements, each batch's problem, Fast Downward call and check (planner
thread). Times are ms from the start look. It prints the row's figures, how
the batches ended, and the first `--lines` steps. Timing wrappers only: the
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
        row = measure_real(args.items, args.scope, Path(tmp))
    for key in ("status", "first_motion_ms", "whole_ms", "batches", "cost"):
        print(f"{key}: {row[key]}")
    print(*ended, sep="\n")
    for label, at, took, thread in steps[:args.lines]:
        print(f"{label:<20} at {at:8.1f} took {took:7.1f}  {thread}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
