"""Planning time: the paper's two scenarios and generated kitchens of 10/25/50 items.

    python benchmarks/plan_timing.py [--repeat 3] [--sizes 10 25 50]

For each problem: mapping (ms), the first plan (LAMA-first on the costed
domain, wall ms of the whole Fast Downward call: driver, translator, search),
the checked plan of planning.cleanup.plan_cleanup with `--improve` seconds of
cost-aware improvement (its first plan and total ms, cost), and check_plan's
Python replay (ms). Every item of a generated kitchen is in scope; with
`--prune` the mapper leaves out items already in their best place. Medians of
`--repeat` runs. No timing assertions: numbers are this machine's.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.generated_scenes import generated_scene
from planning import fast_downward
from planning.check import check_plan, plan_cost
from planning.cleanup import plan_cleanup
from planning.domain import DOMAIN_PATH, PROBLEMS_DIR
from planning.mapper import map_world
from planning.problem import MappedProblem, problem_from_pddl


def _problems(sizes: list[int], prune: bool) -> list[tuple[str, float, MappedProblem]]:
    out: list[tuple[str, float, MappedProblem]] = []
    for stem in ("paper_fetch_bowl", "paper_cut_onion"):
        out.append((stem, 0.0, problem_from_pddl((PROBLEMS_DIR / f"{stem}.pddl").read_text())))
    for n in sizes:
        scene = generated_scene(n, seed=n, held=1, open_doors=0.2)
        t0 = time.perf_counter()
        problem = map_world(scene.world, scene.types, scene.scope, prune_stowed=prune)
        out.append((f"gen-{n}", (time.perf_counter() - t0) * 1000, problem))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sizes", type=int, nargs="*", default=[10, 25, 50])
    parser.add_argument("--improve", type=float, default=0.5)
    parser.add_argument("--prune", action="store_true")
    args = parser.parse_args()
    header = (f"{'problem':<17} {'scope':>5} {'map ms':>6} {'first ms':>8} "
              f"{'first cost':>10} {'ladder 1st ms':>13} {'ladder ms':>9} {'cost':>6} "
              f"{'check ms':>8}")
    print(header)
    print("-" * len(header))
    for name, map_ms, problem in _problems(args.sizes, args.prune):
        firsts, costs, ladder_first, ladder_total, checks = [], [], [], [], []
        final_cost = None
        for _ in range(args.repeat):
            r = fast_downward.plan(DOMAIN_PATH, problem.text, 120)
            firsts.append(r.planner_ms)
            costs.append(plan_cost(problem, r.actions) if r.solved else -1)
            c = plan_cleanup(problem, 120.0, improve_s=args.improve)
            ladder_first.append(c.first_plan_ms or 0.0)
            ladder_total.append(c.total_ms)
            final_cost = c.cost
            t0 = time.perf_counter()
            assert check_plan(c.problem, c.actions).ok
            checks.append((time.perf_counter() - t0) * 1000)
        print(f"{name:<17} {len(problem.scope):>5} {map_ms:>6.0f} "
              f"{statistics.median(firsts):>8.0f} {statistics.median(costs):>10.0f} "
              f"{statistics.median(ladder_first):>13.0f} {statistics.median(ladder_total):>9.0f} "
              f"{final_cost!s:>6} {statistics.median(checks):>8.0f}", flush=True)
    print("\n(ms are wall-clock medians; `first` = one LAMA-first call, subprocess start to exit;"
          " `ladder` = plan_cleanup with its improvement time and checks)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
