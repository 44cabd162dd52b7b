"""Abort-to-plan on the paper's two scenarios, against a plain Fast Downward call.

    python benchmarks/paper_scenarios.py [--runs N]

Each scenario runs N times in-process (real pybullet, real planner); the
problem each run planned on is then given to a plain
`fast-downward.py --alias lama-first` call, timed in the same process, so the
ratio compares like with like on this machine at this moment.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from executive.inputs.recipe import load_recipe  # noqa: E402
from executive.runner import RunOptions, run_recipe  # noqa: E402
from planning.domain import DOMAIN_PATH  # noqa: E402
from planning.fast_downward import driver_path  # noqa: E402


def plain_driver_ms(problem_text: str) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        problem = Path(tmp) / "problem.pddl"
        problem.write_text(problem_text)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, str(driver_path()), "--alias", "lama-first",
                        "--plan-file", str(Path(tmp) / "plan"), str(DOMAIN_PATH), str(problem)],
                       cwd=tmp, check=True, capture_output=True)
        return (time.perf_counter() - t0) * 1000


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    print(f"{'scenario':<18} {'abort_to_plan ms':>18} {'planning ms':>12} "
          f"{'plain FD ms':>12} {'ratio':>6} {'plan':>5}")
    for name in ("paper_fetch_bowl", "paper_cut_onion"):
        recipe = load_recipe(ROOT / "recipes" / f"{name}.yaml")
        a2p, planning, plain, length = [], [], [], 0
        for _ in range(args.runs):
            report = run_recipe(recipe, RunOptions(echo=None, keyboard=False,
                                                   signals=False)).report
            assert report["safe"], report["violations"]
            a2p.append(report["timings_ms"]["abort_to_plan"])
            planning.append(report["timings_ms"]["planning"])
            plain.append(plain_driver_ms(report["problem_pddl"]))
            length = len(report["plan"])
        med = statistics.median
        print(f"{name:<18} {med(a2p):>10.1f} ({min(a2p):.0f}-{max(a2p):.0f}) "
              f"{med(planning):>12.1f} {med(plain):>12.1f} {med(a2p) / med(plain):>6.2f} "
              f"{length:>5}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
