"""`python -m executive.tools.bench`: how fast abort-to-plan, planning at scale and the sim are.

    python -m executive.tools.bench [--runs 5] [--sizes 10 25 50 100 200 400]
                                    [--real-sizes 100 400] [--json out.json]
    python -m executive.tools.bench --quick          # CI: paper scenarios, 10 and 50 items, 1 run

Three sections, printed as tables and written as JSON with `--json`:

- `paper`: the two paper scenarios run end to end (real pybullet, real
  planner) `--runs` times: the abort's reaction (ticks and ms from the
  request to the preemption), `abort_to_plan` (snapshot, mapping, planning,
  check: report["timings_ms"]; classification happened at scene load) and
  `abort_to_first_motion` (to the first step of the first cleanup skill),
  median and range, against a plain `fast-downward.py --alias lama-first`
  subprocess call on the same domain and problem timed in the same run, and
  their ratio (< 1: faster than the plain call); then one run paced at
  PACED_SPEED x real time for the tick period, normal and while planning.
- `scaling`: generated kitchens (benchmarks/scaling.py) of `--sizes` items,
  scope `relevant` and `all`: map and plan ms (plan_cleanup's checked plan,
  first plan of each batch), when the first batch was ready, how many
  batches, the planner's peak memory and this process's (its peak so far:
  sizes grow), plan length; "timeout" after `--size-timeout` seconds.
- `scale`: generated YAML kitchens of `--real-sizes` items (per ten items a
  counter, fridge, cabinet and drawer: 100 items, 40 fixtures) run as
  `run --cleanup relevant|all` runs them, in the real simulation and tree,
  aborted at tick 1 (executive.tools.bench_scale): the first plan, the first
  batch in the tree and the first motion from the report, the whole plan
  from the planner's outcome; the `scaling` rows stay as the symbolic
  comparison, and the targets judge these rows when they ran.
- `sim`: ticks per second and real-time factor of `sim.kitchen.Kitchen` in
  DIRECT mode over `--ticks` ticks with a skill running (the bundled scenes,
  and the first of `--real-sizes`' generated kitchens).
- `remote`: one paced run with Zenoh and Groot2 on loopback and a client in
  another process: the round trips of a Zenoh status query and of Groot2's
  status request, and the tick period while 1000 queries arrive beside the
  normal one, in the same run (executive.tools.bench_remote).

- `targets`: every performance target, as a ratio to the plain Fast Downward
  call on the paper problem timed in this run, with pass/fail: the paper
  scenarios' abort-to-plan and run start in CLI runs (`python -m executive
  run` subprocesses, read from their reports), and the `scale` rows' first
  motion, whole plan and peak memory (the symbolic `scaling` rows', marked
  so, when no real run was made).

No thresholds are asserted: the numbers are this machine's, now.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from executive.bundled import REPO_ROOT

PAPER_SCENARIOS = ("paper_fetch_bowl", "paper_cut_onion")
QUICK_SIZES = (10, 50)
DEFAULT_SIZES = (10, 25, 50, 100, 200, 400)
REAL_SIZES = (100, 400)  # executive.tools.bench_scale: the real simulation and tree
PACED_SPEED = 10.0  # one paced run per scenario (10x real time) for the tick periods


def plain_driver_ms(problem_text: str, domain: Path | None = None) -> tuple[float, int]:
    """Wall ms of a plain `fast-downward.py --alias lama-first` call, and its exit code."""
    from planning.domain import DOMAIN_PATH
    from planning.fast_downward import driver_path

    with tempfile.TemporaryDirectory(prefix="bench-fd-") as tmp:
        problem = Path(tmp) / "problem.pddl"
        problem.write_text(problem_text)
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, str(driver_path()), "--alias", "lama-first",
             "--plan-file", str(Path(tmp) / "plan"), str(domain or DOMAIN_PATH), str(problem)],
            cwd=tmp, capture_output=True, check=False)
        return (time.perf_counter() - t0) * 1000, proc.returncode


def _spread(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "min": None, "max": None}
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def _plan_valid(report: dict[str, Any]) -> bool:
    from planning.check import check_plan
    from planning.pddl_names import PddlNames
    from planning.plan import PlanAction
    from planning.problem import problem_from_pddl

    if report.get("plan") is None or not report.get("problem_pddl"):
        return False
    final = report.get("final_state") or {}
    # the report names things as the scene does (cookingKnife), the problem as PDDL does
    names = PddlNames([*final.get("items", {}), *final.get("fixtures", {})]).to_pddl
    actions = [PlanAction(name, tuple(names.get(a, a) for a in args))
               for name, args in report["plan"]]
    return check_plan(problem_from_pddl(report["problem_pddl"]), actions).ok


def bench_paper(runs: int) -> list[dict[str, Any]]:
    from executive.inputs.recipe import load_recipe
    from executive.runner import RunOptions, run_recipe

    rows = []
    for name in PAPER_SCENARIOS:
        recipe = load_recipe(REPO_ROOT / "recipes" / f"{name}.yaml")
        a2p: list[float] = []
        motion: list[float] = []
        reaction_ms: list[float] = []
        planning: list[float] = []
        plain: list[float] = []
        reaction: list[float] = []
        valid = True
        safe = True
        length = None
        for _ in range(runs):
            report = run_recipe(recipe, RunOptions(echo=None, keyboard=False,
                                                   signals=False)).report
            timings = report["timings_ms"]
            a2p.append(float(timings["abort_to_plan"]))
            if "abort_to_first_motion" in timings:
                motion.append(float(timings["abort_to_first_motion"]))
            if "reaction" in timings:
                reaction_ms.append(float(timings["reaction"]))
            if "planning" in report["timings_ms"]:
                planning.append(float(report["timings_ms"]["planning"]))
            ticks = (report.get("abort") or {}).get("reaction_ticks")
            if ticks is not None:
                reaction.append(float(ticks))
            safe = safe and bool(report.get("safe"))
            valid = valid and _plan_valid(report)
            length = len(report["plan"]) if report.get("plan") is not None else None
            ms, code = plain_driver_ms(report["problem_pddl"])
            if code == 0:
                plain.append(ms)
        paced = run_recipe(recipe, RunOptions(echo=None, keyboard=False, signals=False,
                                              speed=PACED_SPEED)).report["timings_ms"]
        a2p_s, plain_s = _spread(a2p), _spread(plain)
        ratio = (a2p_s["median"] / plain_s["median"]
                 if a2p_s["median"] is not None and plain_s["median"] else None)
        motion_s = _spread(motion)
        motion_ratio = (motion_s["median"] / plain_s["median"]
                        if motion_s["median"] is not None and plain_s["median"] else None)
        rows.append({
            "scenario": name, "runs": runs, "abort_to_plan_ms": a2p_s,
            "planning_ms": _spread(planning), "reaction_ticks": _spread(reaction),
            "reaction_ms": _spread(reaction_ms), "abort_to_first_motion_ms": motion_s,
            "first_motion_ratio": motion_ratio,
            "paced_speed": PACED_SPEED,
            "tick_period_ms": paced.get("tick_period_median"),
            "tick_period_planning_ms": paced.get("tick_period_median_planning"),
            "tick_period_planning_max_ms": paced.get("tick_period_max_planning"),
            "plain_driver_ms": plain_s, "ratio": ratio, "plan_length": length,
            "plan_valid": valid, "safe": safe,
        })
    return rows


def bench_cli(runs: int) -> list[dict[str, Any]]:
    """Each paper scenario run as a user runs it, in a fresh process: abort-to-plan
    and run start (process start to first tick) from the report."""
    rows = []
    for name in PAPER_SCENARIOS:
        a2p: list[float] = []
        start: list[float] = []
        with tempfile.TemporaryDirectory(prefix="bench-cli-") as tmp:
            report_path = Path(tmp) / "report.json"
            for _ in range(runs):
                subprocess.run([sys.executable, "-m", "executive", "run",
                                str(REPO_ROOT / "recipes" / f"{name}.yaml"), "--quiet",
                                "--report", str(report_path)], cwd=REPO_ROOT,
                               capture_output=True, check=False, timeout=300)
                if not report_path.exists():
                    continue
                timings = json.loads(report_path.read_text())["timings_ms"]
                report_path.unlink()
                if "abort_to_plan" in timings:
                    a2p.append(float(timings["abort_to_plan"]))
                if "run_start" in timings:
                    start.append(float(timings["run_start"]))
        rows.append({"scenario": name, "runs": runs, "abort_to_plan_ms": _spread(a2p),
                     "run_start_ms": _spread(start)})
    return rows


def targets(out: dict[str, Any]) -> list[dict[str, Any]]:
    """Every target against the plain call on the paper problem of this run."""
    plain = [r["plain_driver_ms"]["median"] for r in out.get("paper", [])
             if r["plain_driver_ms"]["median"]]
    base = statistics.median(plain) if plain else None
    rows: list[dict[str, Any]] = []

    def add(what: str, ms: float | None, limit: float, unit: str = "x") -> None:
        ratio = ms / base if ms is not None and base and unit == "x" else ms
        rows.append({"target": what, "measured": ms, "ratio": ratio, "limit": limit,
                     "unit": unit, "pass": ratio is not None and ratio <= limit})

    for r in out.get("cli", []):
        add(f"{r['scenario']}: abort to plan (CLI)", r["abort_to_plan_ms"]["median"], 0.2)
    for r in out.get("cli", []):
        add(f"{r['scenario']}: run start (CLI)", r["run_start_ms"]["median"], 3.0)
    # The real runs (simulation and tree) are what the targets judge; without them
    # (--quick, --only scaling) the symbolic rows stand in, and say so.
    real = {(r["size"], r["scope"]): r for r in out.get("scale", [])}
    scaled = {(r["size"], r["scope"]): r for r in out.get("scaling", [])}
    for size, motion, whole in ((100, 1.0, 3.0), (400, 2.0, 20.0)):
        r = real.get((size, "all"))
        if r is not None:
            add(f"{size} items, scope all: first motion", r["first_motion_ms"], motion)
            add(f"{size} items, scope all: whole plan", r["whole_ms"], whole)
            if size == 400:
                mem = max(r["peak_rss_mb"] or 0.0, r["executive_rss_mb"])
                add("400 items, scope all: peak memory MB", mem, 400.0, unit="MB")
            continue
        r = scaled.get((size, "all"))
        if r is None:
            continue
        first = (r["map_ms"] + r["first_plan_ms"]) if r["first_plan_ms"] is not None else None
        add(f"{size} items, scope all: first motion (symbolic)", first, motion)
        add(f"{size} items, scope all: whole plan (symbolic)",
            r["total_ms"] if r["status"] == "solved" else None, whole)
        if size == 400:
            mem = max(r["peak_rss_mb"] or 0.0, r["executive_rss_mb"])
            add("400 items, scope all: peak memory MB (symbolic)", mem, 400.0, unit="MB")
    r = real.get((400, "relevant"))
    if r is not None:
        add("400 items, scope relevant: plan", r["whole_ms"], 1.0)
    elif (r := scaled.get((400, "relevant"))) is not None:
        add("400 items, scope relevant: plan (symbolic)",
            r["total_ms"] if r["status"] == "solved" else None, 1.0)
    return rows


def bench_scaling(sizes: list[int], timeout_s: float, use_worker: bool | None = None,
                  prune: bool = True) -> list[dict[str, Any]]:
    repo = str(REPO_ROOT)  # benchmarks/ are scripts in the repository, not a package
    if repo not in sys.path:
        sys.path.insert(0, repo)
    from benchmarks.scaling import measure

    rows = []
    for size in sizes:
        for scope in ("relevant", "all"):
            rows.append(measure(size, scope, timeout_s=timeout_s, prune=prune,
                                use_worker=use_worker).to_json())
    return rows


ABESIM_TARGETS = ("fridge", "kitchenCounter", "kitchenCabinet", "oven")
SIM_SCENES = (  # the default kitchen (AbeSim's default scene and an onion), the YAML
    # kitchen, and AbeSim's scene files (defaultScene is the largest)
    ("default.json", ABESIM_TARGETS),
    ("yaml_kitchen.yaml", ("fridge", "kitchen_counter", "kitchen_cabinet", "drawer")),
    ("defaultScene.json", ABESIM_TARGETS),
    ("saladScene.json", ABESIM_TARGETS),
)


def _sim_run(scene_file: str | Path, targets: tuple[str, ...], ticks: int) -> dict[str, Any]:
    """Scene load (file read and validated, then the kitchen built), then `ticks`
    ticks of the robot driving between fixtures, headless. A bare file name is
    a bundled scene's."""
    from executive.inputs.scenes import load_scene_file
    from sim.kitchen import Kitchen
    from sim.skill import SkillStatus

    path = REPO_ROOT / "scenes" / scene_file if isinstance(scene_file, str) else scene_file
    parse_ms: list[float] = []
    build_ms: list[float] = []
    for _ in range(3):
        t0 = time.perf_counter()
        scene = load_scene_file(path)
        t1 = time.perf_counter()
        Kitchen(scene).close()
        parse_ms.append((t1 - t0) * 1000)
        build_ms.append((time.perf_counter() - t1) * 1000)
    with Kitchen(scene) as kitchen:
        i = 0
        skill = kitchen.navigate(targets[i])
        t0 = time.perf_counter()
        for _ in range(ticks):
            if skill.step() is not SkillStatus.RUNNING:
                i += 1
                skill = kitchen.navigate(targets[i % len(targets)])
            kitchen.tick()
        wall = time.perf_counter() - t0
        tick_s = kitchen.tick_seconds
        bodies = kitchen.client.getNumBodies()
    return {"scene": str(scene_file), "bodies": bodies, "parse_ms": statistics.median(parse_ms),
            "build_ms": statistics.median(build_ms), "ticks": ticks, "wall_s": wall,
            "ticks_per_s": ticks / wall, "real_time_factor": ticks * tick_s / wall,
            "tick_seconds": tick_s, "skills_run": i + 1}


def bench_sim(ticks: int, generated: list[int] | tuple[int, ...] = ()) -> dict[str, Any]:
    """Simulation speed and scene load: the first row's keys at the top level
    (the default kitchen), every scene's row under `scenes`, the generated YAML
    kitchens of `generated` items last."""
    from executive.tools.bench_scale import write_kitchen

    rows = [_sim_run(name, targets, ticks) for name, targets in SIM_SCENES]
    for size in generated:  # the robot driving between fixtures of every role
        with tempfile.TemporaryDirectory(prefix="bench-scale-") as tmp:
            write_kitchen(Path(tmp), size)
            row = _sim_run(Path(tmp) / f"kitchen_{size}.yaml",
                           ("counter1", "fridge1", "cabinet1", "drawer1"), ticks)
        rows.append({**row, "scene": f"generated {size} items"})
    return {**rows[0], "scenes": rows}


def _fmt(v: float | None, spec: str = ".0f") -> str:
    return "-" if v is None else format(v, spec)


def print_tables(out: dict[str, Any]) -> None:
    if out.get("paper"):
        print(f"{'scenario':<18} {'abort_to_plan ms (min-max)':>27} {'first motion':>12} "
              f"{'plain FD ms':>11} {'ratio':>6} {'react ticks/ms':>14} {'plan':>4} {'valid':>5}")
        for r in out["paper"]:
            a, p = r["abort_to_plan_ms"], r["plain_driver_ms"]
            a2p = f"{_fmt(a['median'], '.1f')} ({_fmt(a['min'])}-{_fmt(a['max'])})"
            react = (f"{_fmt(r['reaction_ticks']['median'])}/"
                     f"{_fmt(r['reaction_ms']['median'], '.2f')}")
            print(f"{r['scenario']:<18} {a2p:>27} "
                  f"{_fmt(r['abort_to_first_motion_ms']['median'], '.1f'):>12} "
                  f"{_fmt(p['median'], '.1f'):>11} {_fmt(r['ratio'], '.2f'):>6} "
                  f"{react:>14} {r['plan_length']!s:>4} {r['plan_valid']!s:>5}")
        for r in out["paper"]:
            normal, during = r["tick_period_ms"], r["tick_period_planning_ms"]
            ratio = during / normal if normal and during else None
            print(f"{r['scenario']}: at {r['paced_speed']:g}x real time the tick period is "
                  f"{_fmt(normal, '.2f')} ms, {_fmt(during, '.2f')} ms while planning "
                  f"(max {_fmt(r['tick_period_planning_max_ms'], '.2f')}; "
                  f"ratio {_fmt(ratio, '.2f')})")
        print()
    if out.get("scaling"):
        print(f"{'items':>5} {'scope':<8} {'in scope':>8} {'map ms':>7} {'plan ms':>8} "
              f"{'total ms':>8} {'1st batch':>9} {'batches':>7} {'FD MB':>5} {'exec MB':>7} "
              f"{'length':>6} {'cost':>6} "
              f"{'status':<8} {'valid':>5} via")
        for r in out["scaling"]:
            first = (r["map_ms"] + r["first_plan_ms"]) if r["first_plan_ms"] is not None else None
            print(f"{r['size']:>5} {r['scope']:<8} {r['scope_items']:>8} {r['map_ms']:>7.0f} "
                  f"{_fmt(r['plan_ms']):>8} {r['total_ms']:>8.0f} {_fmt(first):>9} "
                  f"{r['batches']:>7} "
                  f"{_fmt(r['peak_rss_mb'], '.0f'):>5} {r['executive_rss_mb']:>7.0f} "
                  f"{r['plan_length']!s:>6} {r['cost']!s:>6} "
                  f"{r['status']:<8} {r['valid']!s:>5} {r['via']}")
        print()
    if out.get("scale"):
        from executive.tools.bench_scale import print_table as print_scale

        print_scale(out["scale"])
        print()
    if out.get("targets"):
        print(f"targets against the plain call on the paper problem "
              f"({_fmt(out['plain_fd_ms'], '.0f')} ms in this run)")
        print(f"{'target':<44} {'measured':>9} {'ratio':>7} {'limit':>7} {'':>4}")
        for t in out["targets"]:
            unit = "MB" if t["unit"] == "MB" else "ms"
            ratio = "-" if t["unit"] == "MB" else _fmt(t["ratio"], ".2f")
            print(f"{t['target']:<44} {_fmt(t['measured'], '.0f'):>6} {unit} {ratio:>7} "
                  f"{t['limit']:>6g}{'' if t['unit'] == 'MB' else 'x'} "
                  f"{'pass' if t['pass'] else 'FAIL':>4}")
        print()
    if out.get("sim"):
        print(f"{'sim (DIRECT) scene':<24} {'bodies':>6} {'parse ms':>8} {'build ms':>8} "
              f"{'ticks/s':>8} {'x real time':>11}")
        for s in out["sim"]["scenes"]:
            print(f"{s['scene']:<24} {s['bodies']:>6} {s['parse_ms']:>8.0f} "
                  f"{s['build_ms']:>8.0f} {s['ticks_per_s']:>8.0f} "
                  f"{s['real_time_factor']:>10.1f}x")
    if out.get("remote"):
        from executive.tools.bench_remote import print_table

        print_table(out["remote"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m executive bench",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=None, help="paper runs (default 5)")
    default_sizes = " ".join(map(str, DEFAULT_SIZES))
    parser.add_argument("--sizes", type=int, nargs="*", default=None,
                        help=f"generated kitchen sizes (default {default_sizes})")
    parser.add_argument("--size-timeout", type=float, default=20.0,
                        help="seconds per size and scope before it counts as a timeout")
    parser.add_argument("--ticks", type=int, default=500)
    parser.add_argument("--quick", action="store_true",
                        help="paper scenarios, 10 and 50 items, 1 run (for CI)")
    parser.add_argument("--real-sizes", type=int, nargs="*", default=None,
                        help="generated YAML kitchens run in the real simulation and tree "
                        "(default 100 400; none with --quick)")
    parser.add_argument("--only", choices=("paper", "scaling", "scale", "sim", "remote"),
                        action="append",
                        help="run only these sections (repeatable)")
    parser.add_argument("--driver", action="store_true",
                        help="plan with the driver subprocess, not the warm worker")
    parser.add_argument("--no-prune", action="store_true",
                        help="map every item, also those already stowed")
    parser.add_argument("--json", type=Path, metavar="PATH")
    args = parser.parse_args(argv)
    runs = args.runs if args.runs is not None else (1 if args.quick else 5)
    sizes = args.sizes if args.sizes is not None else list(
        QUICK_SIZES if args.quick else DEFAULT_SIZES)
    sections = set(args.only or ("paper", "scaling", "scale", "sim", "remote"))
    real_sizes = args.real_sizes if args.real_sizes is not None else (
        [] if args.quick else list(REAL_SIZES))
    if runs < 1:
        parser.error("--runs must be at least 1")

    from planning import fast_downward, worker

    if args.driver:
        fast_downward.USE_WORKER = False
    else:
        worker.start()  # what the executive does at start-up: the first abort is warm
    out: dict[str, Any] = {"machine": {"python": sys.version.split()[0]},
                           "planner": "driver" if args.driver else "worker"}
    t0 = time.perf_counter()
    if "paper" in sections:
        out["paper"] = bench_paper(runs)
        out["cli"] = bench_cli(runs)
    if "scaling" in sections:
        out["scaling"] = bench_scaling(sizes, args.size_timeout,
                                       use_worker=False if args.driver else None,
                                       prune=not args.no_prune)
    if "scale" in sections and real_sizes:
        from executive.tools.bench_scale import bench_real_scaling

        out["scale"] = bench_real_scaling(real_sizes)
    if "sim" in sections:
        out["sim"] = bench_sim(args.ticks, real_sizes[:1])
    if "remote" in sections:
        from executive.tools.bench_remote import bench_remote

        out["remote"] = bench_remote()
    plain = [r["plain_driver_ms"]["median"] for r in out.get("paper", [])
             if r["plain_driver_ms"]["median"]]
    out["plain_fd_ms"] = statistics.median(plain) if plain else None
    out["targets"] = targets(out)
    out["children_max_rss_mb"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    out["bench_s"] = time.perf_counter() - t0
    print_tables(out)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
