"""`python -m executive`: run a recipe, send an abort, plan a scene, classify kinds.

main() only dispatches; every error the executive knows becomes an exit code
from executive.errors (2 for bad input, printed as `path:line: message`).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from pathlib import Path

from executive.errors import EXIT_BAD_INPUT, EXIT_OK, InputError
from executive.inputs.validation import quote
from executive.requests.abort_sources import TOKEN_ENV
from executive.requests.commands import COMMANDS as CLIENT_COMMANDS
from executive.requests.zenoh_keys import DEFAULT_ENDPOINT, ZenohOptions, robot_key
from executive.tools.client import DEFAULT_PORT, main_abort
from ontology_client.errors import OntologyError

EXAMPLES = """examples:
  python -m executive run recipes/paper_cut_onion.yaml --report report.json
  python -m executive run recipes/salad.yaml --abort-in-step 2:carry
  python -m executive run recipes/salad.yaml --listen 127.0.0.1:7878
  python -m executive abort --to 127.0.0.1:7878 --kind abort
  python -m executive router &
  python -m executive run recipes/salad.yaml --zenoh --robot abe --groot2
  python -m executive abort --zenoh --robot abe
  python -m executive status --zenoh --all
  python -m executive plan default --pddl-out out/
  python -m executive classify Onion MediumBowl CookingKnife --json
"""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m executive", epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="A kitchen-robot executive that cleans up safely when a task is aborted.")
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run a recipe in the simulated kitchen")
    run.add_argument("recipe", type=Path)
    run.add_argument("--abort-after-step", type=int, metavar="N")
    run.add_argument("--abort-in-step", metavar="N:PHASE")
    run.add_argument("--abort-at-tick", type=int, metavar="T")
    run.add_argument("--abort-at-seconds", type=float, metavar="S")
    run.add_argument("--abort-kind", choices=("abort", "drop"), default=None)
    run.add_argument("--listen", metavar="HOST:PORT",
                     help="accept abort commands on TCP (host defaults to 127.0.0.1)")
    run.add_argument("--token", metavar="SECRET",
                     help="every socket command must carry this token "
                     "(default: $KITCHEN_EXECUTIVE_TOKEN, if set)")
    run.add_argument("--report", type=Path, metavar="PATH")
    run.add_argument("--snapshots", type=Path, metavar="DIR")
    run.add_argument("--report-html", type=Path, metavar="PATH",
                     help="write the run as one self-contained HTML page")
    run.add_argument("--gui", action="store_true")
    run.add_argument("--planner-timeout", type=float, default=10.0, metavar="S")
    run.add_argument("--no-plan-ahead", action="store_true",
                     help="do not plan, while the recipe runs, the cleanup of each state it "
                          "passes (an abort then always plans from scratch)")
    run.add_argument("--improve", type=float, default=0.5, metavar="S",
                     help="after the first plan, search S seconds for a cheaper one "
                     "(0: take the first plan)")
    run.add_argument("--ontology", default="local", metavar="local|URL")
    run.add_argument("--cleanup", choices=("relevant", "all"), default="relevant")
    run.add_argument("--scene", type=Path, metavar="PATH")
    run.add_argument("--robot", metavar="NAME",
                     help="which of the scene's robots is ours (default: the first, e.g. abe), "
                     "and its name on Zenoh (default: the scene's robot name, else 'robot')")
    run.add_argument("--quiet", action="store_true", help="no tree snapshots on stdout")
    run.add_argument("--max-ticks", type=int, default=20_000)
    run.add_argument("--speed", type=float, metavar="X",
                     help="pace a headless run at X times real time (default: as fast as it goes)")
    _zenoh_flags(run)
    run.add_argument("--ros2-names", action="store_true",
                     help="with --zenoh: also declare the commands as ROS 2 "
                     "std_srvs/srv/Trigger services the way rmw_zenoh lays them out "
                     "(domain: $ROS_DOMAIN_ID, default 0)")
    run.add_argument("--groot2", type=int, nargs="?", const=1667, metavar="PORT",
                     help="publish the tree for Groot2 (REP on PORT, default 1667; PUB on PORT+1)")
    run.add_argument("--btlog", type=Path, metavar="PATH.btlog",
                     help="write the run as BT.CPP's .btlog file, which Groot2 replays")
    run.add_argument("--pause-timeout", type=float, metavar="S",
                     help="a pause longer than S seconds (simulated) becomes an abort")

    for name in CLIENT_COMMANDS:
        client = sub.add_parser(name, help=f"send {name} to a running executive "
                                "(over its socket, or --zenoh to one robot or --all)")
        client.add_argument("--to", default=f"127.0.0.1:{DEFAULT_PORT}", metavar="HOST:PORT")
        if name == "abort":
            client.add_argument("--kind", choices=CLIENT_COMMANDS, default="abort")
        else:
            client.set_defaults(kind=name)
        client.add_argument("--token", metavar="SECRET",
                            help="the run's token (default: $KITCHEN_EXECUTIVE_TOKEN)")
        _zenoh_flags(client)
        client.add_argument("--robot", metavar="NAME", help="with --zenoh: this robot")
        client.add_argument("--all", action="store_true", help="with --zenoh: every robot")
        client.add_argument("--timeout", type=float, default=2.0, metavar="S",
                            help="with --zenoh: wait at most S seconds for the replies")

    router = sub.add_parser("router", help="a Zenoh router on loopback for a fleet to meet at")
    router.add_argument("--zenoh-endpoint", default=DEFAULT_ENDPOINT, metavar="ENDPOINT")
    router.add_argument("--zenoh", type=Path, metavar="CONFIG", dest="zenoh_config",
                        help="a Zenoh JSON5 config file (e.g. user/password authentication)")

    plan = sub.add_parser("plan", help="map a scene to PDDL, plan its cleanup, print the plan")
    plan.add_argument("scene", help="a bundled scene name or a scene file")
    plan.add_argument("--pddl-out", type=Path, metavar="DIR")
    plan.add_argument("--planner-timeout", type=float, default=30.0, metavar="S")
    plan.add_argument("--ontology", default="local", metavar="local|URL")

    sweep = sub.add_parser("sweep", help="abort every bundled recipe at every k-th tick "
                           "and every phase; print the counts")
    sweep.add_argument("recipes", nargs="*", type=Path, metavar="RECIPE",
                       help="default: every recipe in recipes/")
    sweep.add_argument("--every", type=int, default=1, metavar="K",
                       help="abort at every K-th tick (default 1: every tick)")
    sweep.add_argument("--no-drops", action="store_true", help="skip the drop at each phase")
    sweep.add_argument("--no-phases", action="store_true", help="skip the phase entries")
    sweep.add_argument("--pause", action="store_true",
                       help="also pause at each phase entry, resume a second later, and "
                            "check the recipe ends as if never paused")
    sweep.add_argument("--distinct-phases", action="store_true",
                       help="each phase name once per recipe (the sampled CI sweep)")
    sweep.add_argument("--jobs", type=int, default=1, metavar="N",
                       help="run N cases at once in worker processes")
    sweep.add_argument("--fresh", action="store_true",
                       help="replay every tick case in a fresh simulation instead of forking "
                            "it from one run of the recipe")
    sweep.add_argument("--quiet", action="store_true", help="only the table")

    sub.add_parser("bench", help="benchmark abort handling (python -m executive bench --help)",
                   add_help=False)

    rep = sub.add_parser("report", help="a run's report as one self-contained HTML page")
    rep.add_argument("report_json", type=Path, metavar="REPORT.json")
    rep.add_argument("--html", type=Path, required=True, metavar="OUT")
    rep.add_argument("--snapshots", type=Path, metavar="DIR",
                     help="the folder `run --snapshots DIR` wrote (camera and tree pictures)")

    classify = sub.add_parser("classify", help="how each kind is typed, and why")
    classify.add_argument("kinds", nargs="+", metavar="KIND")
    classify.add_argument("--json", action="store_true")
    classify.add_argument("--ontology", default="local", metavar="local|URL")
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["bench"]:  # its own options: executive.tools.bench parses them
        from executive.tools.bench import main as main_bench

        return main_bench(argv[1:])
    args = _parser().parse_args(argv)
    try:
        if args.command == "run":
            return _run(args)
        if args.command in CLIENT_COMMANDS:
            return _client(args)
        if args.command == "router":
            from executive.tools.fleet import main_router

            return main_router(_zenoh_options(args.zenoh_config or True, args.zenoh_endpoint))
        if args.command == "plan":
            from executive.tools.plan_command import main_plan

            return main_plan(args.scene, args.pddl_out, args.planner_timeout, args.ontology)
        if args.command == "sweep":
            return _sweep(args)
        if args.command == "report":
            from executive.views.html_report import main_report

            return main_report(args.report_json, args.html, args.snapshots)
        return _classify(args.kinds, args.json, args.ontology)
    except InputError as err:
        for problem in err.problems:
            print(problem, file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        return EXIT_OK  # the reader (e.g. `| head`) went away: nothing more to say
    except OntologyError as err:
        print(f"command line:1: --ontology: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _zenoh_flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--zenoh", nargs="?", const=True, type=Path, metavar="CONFIG",
                        help="over Zenoh, on loopback (optional CONFIG: a Zenoh JSON5 file "
                        "for endpoints and user/password authentication)")
    parser.add_argument("--zenoh-endpoint", default=DEFAULT_ENDPOINT, metavar="ENDPOINT",
                        help=f"where the fleet meets (default {DEFAULT_ENDPOINT})")


def _zenoh_options(flag: Path | bool, endpoint: str, ros2: bool = False) -> ZenohOptions:
    config = flag if isinstance(flag, Path) else None
    if config is not None and not config.is_file():
        raise InputError([f"command line:1: --zenoh: no config file {quote(str(config))}"])
    if config is not None:  # read it now: a broken file is bad input, before anything runs
        from executive.requests.zenoh_link import load_config

        load_config(config)
    if not endpoint.startswith(("tcp/", "udp/", "tls/", "quic/", "unixsock-stream/")):
        raise InputError([f"command line:1: --zenoh-endpoint wants a Zenoh endpoint such as "
                          f"{DEFAULT_ENDPOINT}, found {quote(endpoint)}"])
    try:
        domain = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    except ValueError as err:
        raise InputError(["command line:1: $ROS_DOMAIN_ID must be a number"]) from err
    return ZenohOptions(endpoint=endpoint, config=config, ros2_names=ros2, ros2_domain=domain)


def _robot_flag(name: str | None) -> str | None:
    if name is None:
        return None
    try:
        return robot_key(name)
    except ValueError as err:
        raise InputError([f"command line:1: --robot: {err}"]) from err


def _client(args: argparse.Namespace) -> int:
    kind = args.kind
    token = args.token or os.environ.get(TOKEN_ENV)
    if not args.zenoh:
        if args.all or args.robot:
            raise InputError(["command line:1: --robot and --all need --zenoh"])
        return main_abort(args.to, kind, token)
    if args.all == bool(args.robot):
        raise InputError(["command line:1: --zenoh wants --robot NAME or --all"])
    if args.timeout <= 0 or args.timeout > 60:
        raise InputError(["command line:1: --timeout must be above 0 and at most 60 seconds"])
    from executive.tools.fleet import main_fleet

    return main_fleet(kind, _robot_flag(args.robot), args.all,
                      _zenoh_options(args.zenoh, args.zenoh_endpoint), token, args.timeout)


def _trigger_from_flags(args: argparse.Namespace) -> dict | None:
    given = {k: getattr(args, k) for k in ("abort_after_step", "abort_in_step",
                                           "abort_at_tick", "abort_at_seconds")
             if getattr(args, k) is not None}
    if len(given) > 1:
        raise InputError([f"command line:1: give one --abort-* trigger, found "
                          f"{', '.join('--' + k.replace('_', '-') for k in given)}"])
    if not given:
        return None
    key, value = next(iter(given.items()))
    if key == "abort_in_step":
        step, sep, phase = str(value).partition(":")
        if not sep or not step.isdigit() or not phase:
            raise InputError([f"command line:1: --abort-in-step wants N:PHASE such as 1:carry, "
                              f"found {quote(value)}"])
        return {"in_step": int(step), "phase": phase}
    return {key.removeprefix("abort_"): value}


def process_start() -> float:
    """When this process started, on the `time.perf_counter` clock (Linux: from
    /proc, 10 ms resolution); now when that cannot be read."""
    now = time.perf_counter()
    try:
        fields = Path("/proc/self/stat").read_text().rpartition(")")[2].split()
        ticks = int(fields[19])  # starttime: clock ticks since boot
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return now
    return now - max(0.0, age)


def _run(args: argparse.Namespace) -> int:
    started = process_start()
    from planning import worker
    from planning.domain import DOMAIN_PATH
    from planning.fast_downward import USE_WORKER

    if USE_WORKER:  # its start-up overlaps with ours (see executive.runner.run_recipe)
        worker.launch(DOMAIN_PATH)
    from executive.inputs.recipe import load_recipe, parse_trigger
    from executive.inputs.scenes import load_scene_file
    from executive.requests.abort_sources import parse_host_port
    from executive.runner import RunOptions, run_recipe
    from world.scene import with_robot

    listen = None
    if args.listen is not None:
        try:
            listen = parse_host_port(args.listen)
        except ValueError as err:
            raise InputError([f"command line:1: --listen {err}"]) from err
    if args.speed is not None and args.speed <= 0:
        raise InputError(["command line:1: --speed must be positive"])
    if args.planner_timeout <= 0:
        raise InputError(["command line:1: --planner-timeout must be positive"])
    zenoh = _zenoh_options(args.zenoh, args.zenoh_endpoint, args.ros2_names) \
        if args.zenoh else None
    if args.ros2_names and zenoh is None:
        raise InputError(["command line:1: --ros2-names needs --zenoh"])
    if args.groot2 is not None and not 1024 <= args.groot2 <= 65534:
        raise InputError(["command line:1: --groot2 wants a port from 1024 to 65534 "
                          "(PUB takes the next one)"])
    if args.btlog is not None and args.btlog.suffix != ".btlog":
        raise InputError([f"command line:1: --btlog wants a file ending in .btlog (what Groot2 "
                          f"opens), found {quote(str(args.btlog))}"])
    if args.pause_timeout is not None and args.pause_timeout <= 0:
        raise InputError(["command line:1: --pause-timeout must be positive"])
    if args.ontology != "local" and not args.ontology.startswith(("http://", "https://")):
        raise InputError([f"command line:1: --ontology wants local or an http(s) URL, "
                          f"found {quote(args.ontology)}"])
    scene = load_scene_file(args.scene) if args.scene is not None else None
    recipe = load_recipe(args.recipe, scene_override=scene)
    if args.robot is not None:
        try:
            if recipe.scene.robots:  # a scene that places robots: one of them
                with_robot(recipe.scene, args.robot)
            robot_key(args.robot)  # and always a name the Zenoh key space can hold
        except ValueError as err:
            raise InputError([f"command line:1: --robot: {err}"]) from err
    flags = _trigger_from_flags(args)
    if flags is not None or args.abort_kind is not None:
        base = flags if flags is not None else (
            dataclasses.asdict(recipe.abort) if recipe.abort else None)
        if base is None:
            raise InputError(["command line:1: --abort-kind needs a trigger "
                              "(--abort-after-step, --abort-in-step, ...)"])
        base = {k: v for k, v in base.items() if v is not None}
        if args.abort_kind is not None:
            base["kind"] = args.abort_kind
        trigger = parse_trigger(base, "command line", 1, recipe.steps)
        recipe = dataclasses.replace(recipe, abort=trigger)
    options = RunOptions(
        gui=args.gui, listen=listen, report=args.report, snapshots=args.snapshots,
        planner_timeout=args.planner_timeout, ontology=args.ontology, cleanup=args.cleanup,
        max_ticks=args.max_ticks, speed=args.speed, pause_timeout=args.pause_timeout,
        token=args.token or os.environ.get(TOKEN_ENV) or None,
        improve_s=args.improve if args.improve > 0 else 0.0, robot=args.robot,
        plan_ahead=not args.no_plan_ahead,
        zenoh=zenoh, groot2=args.groot2, btlog=args.btlog, started=started,
        echo=(lambda line: print(line, flush=True)))
    if args.quiet:
        options.echo = _quiet_echo
    else:
        from executive.views.view_choice import choose_view

        options.view = choose_view(options.echo, keys=sys.stdin.isatty())
    if args.report_html is None:
        return run_recipe(recipe, options).exit_code
    import tempfile

    from executive.views.html_report import write_html

    with tempfile.TemporaryDirectory(prefix="kitchen-run-") as scratch:
        if options.snapshots is None:  # the page needs the pictures: take them anyway
            options.snapshots = Path(scratch)
        result = run_recipe(recipe, options)
        write_html(result.report, args.report_html, options.snapshots)
    print(f"run page: {args.report_html}")
    return result.exit_code


def _sweep(args: argparse.Namespace) -> int:
    from executive.bundled import RECIPES_DIR
    from executive.inputs.recipe import load_recipe
    from executive.tools.sweep import FORK_DEFAULT, sweep

    if args.every < 1:
        raise InputError(["command line:1: --every must be at least 1"])
    paths = args.recipes or sorted(RECIPES_DIR.glob("*.yaml"))
    recipes = [load_recipe(p) for p in paths]
    result = sweep(recipes, args.every, phases=not args.no_phases, drops=not args.no_drops,
                   distinct_phases=args.distinct_phases, jobs=max(1, args.jobs),
                   pauses=args.pause, fork=FORK_DEFAULT and not args.fresh,
                   progress=None if args.quiet else (lambda line: print(line, flush=True)))
    print(f"{'recipe':<20} {'runs':>5} {'passed':>7}  verdicts")
    for name in dict.fromkeys(c.recipe for c in result.cases):
        cases = [c for c in result.cases if c.recipe == name]
        counts: dict[str, int] = {}
        for c in cases:
            counts[c.verdict] = counts.get(c.verdict, 0) + 1
        verdicts = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        print(f"{name:<20} {len(cases):>5} {sum(c.passed for c in cases):>7}  {verdicts}")
    for case in result.failures:
        print(f"FAILED {case.recipe}: {case.trigger.describe()}: {case.verdict} {case.detail}")
    total = len(result.cases)
    print(f"{total - len(result.failures)} passed, {len(result.failures)} failed")
    return EXIT_OK if not result.failures else 1


def _quiet_echo(line: str) -> None:
    if not line.startswith("── tree"):
        print(line, flush=True)


def _classify(kinds: list[str], as_json: bool, ontology: str) -> int:
    from ontology_client import Classifier

    classifier = Classifier(ontology)
    decided = classifier.classify_many(list(dict.fromkeys(kinds)))
    rows = [{**decided[kind].as_dict(), "kind": kind} for kind in kinds]
    for note in classifier.notes:
        print(f"note: {note}", file=sys.stderr)
    unknown = [kind for kind in dict.fromkeys(kinds) if decided[kind].type == "unknown"]
    if unknown:
        print(f"note: could not classify {', '.join(unknown)}: a rule for the word in "
              "ontology_client/data/overrides.toml types it", file=sys.stderr)
    if as_json:
        print(json.dumps(rows))
    else:
        width = max(len(r["kind"]) for r in rows)
        for r in rows:
            print(f"{r['kind']:<{width}}  {r['type']:<14} {r['source']:<10} {r['evidence']}")
    return EXIT_OK
