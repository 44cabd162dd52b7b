"""The tick loop: one run of a recipe in the simulated kitchen, start to report.

Per tick the tree is ticked once (skills set their motion targets), then the
physics advances by one tick. The loop never waits on the planner, the
network or a client: those live in other threads and reach the tree only
through the abort queue or a future the Replan behaviour polls.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Status

from behaviours import keys
from behaviours.context import CleanupScope, RunContext, StepStatus
from behaviours.interruptions import RequestKind
from behaviours.lifecycle import LifecycleState
from executive.errors import EXIT_OK, EXIT_UNSAFE
from executive.inputs.knowledge import classify_scene
from executive.inputs.recipe import Recipe
from executive.inputs.scene_build import build_kitchen
from executive.outcome import Outcome, reasons
from executive.requests.abort_sources import AbortQueue, KeyboardSource, SignalSource, SocketSource
from executive.requests.remote import remote_parts, robot_name
from executive.requests.zenoh_keys import ZenohOptions
from executive.tree import build_tree
from executive.views.report import build_report
from executive.views.run_view import FanOutView, PlainView, RunView
from executive.views.snapshots import TreeSnapshots
from ontology_client import Classifier
from planning import worker as planning_worker
from planning.domain import DOMAIN_PATH
from planning.evaluator import evaluator
from planning.fast_downward import USE_WORKER
from planning.planner import CleanupPlanner, PlannerSettings
from sim.kitchen import Kitchen, write_png
from world.scene import with_robot


@dataclass
class RunOptions:
    gui: bool = False
    listen: tuple[str, int] | None = None
    report: Path | None = None
    snapshots: Path | None = None
    planner_timeout: float = 10.0
    ontology: str = "local"
    cleanup: str = "relevant"
    keyboard: bool = True  # on only when stdin is a terminal
    signals: bool = True  # Ctrl-C handling (main thread only)
    max_ticks: int = 20_000
    speed: float | None = None  # real-time factor to pace DIRECT runs; None: as fast as it goes
    echo: Callable[[str], None] | None = print
    on_listening: Callable[[tuple[str, int]], None] | None = None
    inbox: AbortQueue | None = None  # for library callers that inject requests
    token: str | None = None  # socket commands must carry it when set
    on_kitchen: Callable[[Kitchen], None] | None = None  # tests arm sim faults here
    view: RunView | None = None  # None: PlainView(echo)
    improve_s: float | None = 0.5  # cost-aware plan improvement after the first plan
    plan_ahead: bool = True  # plan the cleanup of each state the recipe passes (planning.forecast)
    planner_configs: Any = None  # the planner's fallback ladder; tests force faults here
    batch_items: int | None = None  # see planning.cleanup.plan_cleanup (tests stream small scopes)
    pause_timeout: float | None = None  # a pause longer than this (sim seconds) aborts
    robot: str | None = None  # which of the scene's robots is ours (None: the first);
    #   also its name in the Zenoh key space (None: the scene's robot name, or `robot`)
    zenoh: ZenohOptions | None = None  # commands and status over Zenoh too
    groot2: int | None = None  # Groot2's live view on this REP port (PUB on the next)
    btlog: Path | None = None  # write BT.CPP's .btlog file for Groot2 to replay
    started: float | None = None  # perf_counter of the process start (CLI); None: this call
    # Called at the top of every tick, before the tree is ticked (ctx.tick is the new
    # tick's number): the sweep forks its abort cases here (executive/tools/sweep_fork.py).
    before_tick: Callable[[RunContext, py_trees.behaviour.Behaviour], None] | None = None


@dataclass
class RunResult:
    report: dict[str, Any]
    exit_code: int
    snapshots: list[tuple[str, str]] = field(default_factory=list)
    log: list[str] = field(default_factory=list)


class _Sources:
    """Starts and always stops the abort sources, whatever happens to the run."""

    def __init__(self, inbox: AbortQueue, options: RunOptions, status: Callable[[], dict],
                 extra: list[Any] | None = None):
        self.started: list[Any] = list(extra or [])
        self.socket: SocketSource | None = None
        if options.listen is not None:
            self.socket = SocketSource(inbox, options.listen[0], options.listen[1], status,
                                       token=options.token)
            self.started.append(self.socket)
        if options.keyboard:
            self.started.append(KeyboardSource(inbox))
        if options.signals:
            self.started.append(SignalSource(inbox))

    def __enter__(self) -> _Sources:
        self.started = [s for s in self.started if s.start()]
        return self

    def __exit__(self, *exc: object) -> None:
        for source in reversed(self.started):
            with contextlib.suppress(Exception):
                source.stop()


def run_recipe(recipe: Recipe, options: RunOptions | None = None) -> RunResult:
    options = options or RunOptions()
    started = options.started if options.started is not None else time.perf_counter()
    # The planner process imports the translator and parses the domain on the other
    # core while this one classifies and builds the kitchen; the first tick waits for
    # it, so that an abort at tick 1 plans warm.
    if USE_WORKER:
        planning_worker.launch(DOMAIN_PATH)
    if options.robot is not None and recipe.scene.robots:  # ValueError: not in the scene
        recipe = dataclasses.replace(recipe, scene=with_robot(recipe.scene, options.robot))
    view = FanOutView([options.view or PlainView(options.echo)])
    echo = view.line
    py_trees.blackboard.Blackboard.clear()
    knowledge = classify_scene(recipe.scene, Classifier(options.ontology), recipe.made_items)
    for note in knowledge.notes:
        echo(f"knowledge: {note}")
    evaluator(DOMAIN_PATH)  # parse the domain now (a disk cache), so that an abort never waits
    inbox = options.inbox or AbortQueue()
    root = build_tree(recipe, inbox)
    snapshots = TreeSnapshots(root, options.snapshots, echo)
    kitchen = build_kitchen(recipe.scene, gui=options.gui)  # InputError: no layout, no room
    for note in kitchen.notes:
        echo(f"scene: {note}")
    switch_interval = sys.getswitchinterval()
    sys.setswitchinterval(RUN_SWITCH_INTERVAL_S)
    try:
        if options.on_kitchen is not None:
            options.on_kitchen(kitchen)
        planner = CleanupPlanner(
            knowledge.types,
            store_in={i.name: i.store_in for i in recipe.scene.items if i.store_in},
            evidence={n: r["evidence"] for n, r in knowledge.records.items()},
            settings=PlannerSettings(timeout_s=options.planner_timeout,
                                     improve_s=options.improve_s,
                                     configs=options.planner_configs,
                                     batch_items=options.batch_items,
                                     anticipate=options.plan_ahead))
        scope = CleanupScope(options.cleanup,
                             {s.index: s.named_items(recipe.scene) for s in recipe.steps})
        ctx = RunContext(kitchen=kitchen, inbox=inbox, planner=planner, scope=scope)
        # (both work out what they keep once, so that an abort's look and mapping are quick)
        planner.warm(ctx.look())
        ctx.requests.pause_timeout_s = options.pause_timeout
        ctx.enter(LifecycleState.RUNNING)
        ctx.timings_ms["ontology"] = knowledge.elapsed_ms
        for node in root.iterate():
            node.setup(context=ctx)
        status = _status_provider(ctx, root)
        if USE_WORKER:
            planning_worker.start()  # (ready by now, as a rule)
        link, extra_views = remote_parts(options.zenoh, options.groot2, options.btlog,
                                         robot_name(options.robot, recipe.scene), inbox,
                                         status, options.token)
        for extra in extra_views:
            view.add(extra)
        view.start(root, ctx)
        with _Sources(inbox, options, status, [link] if link else []) as sources:
            if sources.socket is not None:
                address = sources.socket.address
                echo(f"listening for abort commands on {address[0]}:{address[1]}")
                if options.on_listening:
                    options.on_listening(address)
            if link is not None:
                echo(f"zenoh: robot {link.robot} answers {link.keys.command('*')} "
                     f"(meeting point {link.options.endpoint})")
            if options.groot2 is not None:
                echo(f"groot2: publishing the tree on 127.0.0.1:{options.groot2}")
            ctx.timings_ms["run_start"] = (time.perf_counter() - started) * 1000
            stopped = _tick_loop(ctx, root, kitchen, inbox, snapshots, options, echo, view)
        planner.forecast.stop()  # (nothing planned ahead outlives the run)
        final_world = ctx.look()
        violations = ctx.judge(final_world).violations
        snapshots.take("end", ctx.tick)
        if options.snapshots is not None:
            _camera(kitchen, options.snapshots / "kitchen-end.png")
        outcome = _outcome(ctx, root, stopped)
        if outcome is Outcome.COMPLETED:
            ctx.enter(LifecycleState.COMPLETED)
        report = build_report(recipe, ctx, knowledge.records, final_world, violations, outcome,
                              str(DOMAIN_PATH.relative_to(DOMAIN_PATH.parent.parent)),
                              reasons(ctx, outcome, stopped, violations))
        report["final_state"]["penetrations"] = kitchen.penetrations()
        report["tree_snapshots"] = [label for label, _ in snapshots.taken]
        report["knowledge_notes"] = knowledge.notes
        report["scene_notes"] = kitchen.notes
    finally:
        sys.setswitchinterval(switch_interval)
        view.stop()
        kitchen.close()
    code = EXIT_OK if outcome is Outcome.COMPLETED or (
        outcome is not Outcome.FAILED and report["safe"]) else EXIT_UNSAFE
    report["exit_code"] = code
    if options.report is not None:
        options.report.parent.mkdir(parents=True, exist_ok=True)
        options.report.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    verdict = "safe" if report["safe"] else "NOT safe: " + "; ".join(report["violations"])
    echo(f"outcome: {outcome}; kitchen {verdict}; {ctx.tick} ticks")
    return RunResult(report, code, snapshots.taken, ctx.log)


# An unpaced run (no --speed) ticks at real time while the planner works: as
# fast as it goes, the loop takes the GIL from the planning thread's mapping and
# plan check (measured, paper cut-onion abort_to_plan: unpaced 177 ms, a 5 ms
# floor 72 ms, real time 62 ms), and where a tick takes more than half a period
# it waits as long as the tick took (pybullet holds the GIL while it steps: a
# planner thread got 27% of the interpreter beside a stepping one; mapping and
# judging 400 items, 0.8 s alone, took 2.4 s beside ticks at real time and
# 1.4-1.7 s with this wait, measured). A paced run (--speed, real time) keeps
# its own period, so its tick period during planning is the normal one.
#
# While the cleanup is planned ahead (planning/forecast.py), an unpaced tick
# takes at least this long: spinning, the loop starved the plan made ahead for
# a phase until the phase was over, and an abort there planned from scratch
# (paper cut-onion, CLI, aborted at the carry's start, 5 runs: abort_to_plan
# 104-141 ms; floor 3 ms: 35-47, 4 ms: 35-43, 5 ms: 46-77, 10 ms: 64-103; the
# salad's whole run 5.5-6.1 s wall with or without it).
AHEAD_FLOOR_S = 0.004
# While the robot waits for its cleanup's first plan (it stands still), a slow tick
# waits this many times as long as it took, not twice: the planner then holds the
# interpreter more of the time for the abort's look, mapping and first batch.
AWAITING_PLAN_SHARE = 4
PLANNING_SHARE = 2  # otherwise, while the planner works (see above)
# The interpreter's switch interval during a run (Python's default is 5 ms): the
# planner thread waits for the tick thread to let go of the interpreter each
# time it comes back from the worker's pipe or a file, up to this long.
RUN_SWITCH_INTERVAL_S = 0.0005


class TickPeriods:
    """Wall time between tick starts, while the planner works and otherwise: the
    loop must never stall on the planner (the bench shows both)."""

    def __init__(self) -> None:
        self.last: float | None = None
        self.normal: list[float] = []
        self.planning: list[float] = []

    def tick(self, planning: bool) -> None:
        t = time.perf_counter()
        if self.last is not None:
            (self.planning if planning else self.normal).append((t - self.last) * 1000)
        self.last = t

    def summary(self) -> dict[str, float]:
        out: dict[str, float] = {}
        if self.normal:
            out["tick_period_median"] = statistics.median(self.normal)
        if self.planning:
            out["tick_period_median_planning"] = statistics.median(self.planning)
            out["tick_period_max_planning"] = max(self.planning)
        return out


def _tick_loop(ctx: RunContext, root: py_trees.behaviour.Behaviour, kitchen: Kitchen,
               inbox: AbortQueue, snapshots: TreeSnapshots, options: RunOptions,
               echo: Callable[[str], None], view: RunView) -> str | None:
    """Tick until the tree finishes. Returns why the loop stopped early, if it did:
    "stopped" (q, second Ctrl-C) or "tick limit"."""
    snapshots.take("start", 0)
    if options.snapshots is not None:
        _camera(kitchen, options.snapshots / "kitchen-start.png")

    def on_event(tick: int, event: str) -> None:
        snapshots.take(event, tick)
        if event == "abort landed" and options.snapshots is not None:
            _camera(kitchen, options.snapshots / "kitchen-abort.png")

    ctx.on_event = on_event
    period = kitchen.tick_seconds
    last = time.perf_counter()
    periods = TickPeriods()
    try:
        return _ticks(ctx, root, kitchen, inbox, options, echo, view, periods, period, last)
    finally:
        ctx.timings_ms.update(periods.summary())


def _ticks(ctx: RunContext, root: py_trees.behaviour.Behaviour, kitchen: Kitchen,
           inbox: AbortQueue, options: RunOptions, echo: Callable[[str], None], view: RunView,
           periods: TickPeriods, period: float, last: float) -> str | None:
    """The loop itself: tick the tree, step the physics, pace, print, stop."""
    printed = 0
    grace_tick_done = False
    while True:
        ctx.tick += 1
        if options.before_tick is not None:
            options.before_tick(ctx, root)
        periods.tick(ctx.background_busy)
        root.tick_once()
        kitchen.tick()
        # what the tick did, shown before the loop waits: a plan made within the wait
        # (the planner's thread ends it) was never on screen as being made
        for line in ctx.log[printed:]:
            echo(line)
        printed = len(ctx.log)
        view.tick(root, ctx)
        if not options.gui:  # the GUI kitchen paces itself to real time
            if options.speed:
                pace = period / options.speed
            elif ctx.background_busy:  # see above: no spinning against the planner
                share = AWAITING_PLAN_SHARE if ctx.awaiting_plan else PLANNING_SHARE
                pace = max(period, share * (time.perf_counter() - last))
            elif ctx.planner.forecast.busy:  # nor against the plan made ahead
                pace = AHEAD_FLOOR_S
            else:
                pace = 0.0
            if pace > 0:
                ctx.wake.wait(max(0.0, pace - (time.perf_counter() - last)))
                ctx.wake.clear()  # a finished worker cut the wait short: the tree sees it now
        last = time.perf_counter()
        if (root.status == Status.SUCCESS and ctx.requests.landed is None
                and ctx.cleanup.attempts == 0
                and not grace_tick_done):
            # One more tick, so that an abort landing as the recipe completes (or a
            # trigger `after_step: LAST`) still cleans up what the recipe left.
            grace_tick_done = True
            continue
        if root.status in (Status.SUCCESS, Status.FAILURE):
            return None
        if inbox.hard_stop.is_set():
            ctx.say("stopped at once (no cleanup)")
            echo(ctx.log[-1])
            root.stop(Status.INVALID)
            return "stopped"
        if ctx.tick >= options.max_ticks:
            ctx.say(f"tick limit {options.max_ticks} reached: stopping")
            echo(ctx.log[-1])
            root.stop(Status.INVALID)
            return "tick limit"


def _outcome(ctx: RunContext, root: py_trees.behaviour.Behaviour,
             stopped: str | None) -> Outcome:
    if stopped == "tick limit":
        return Outcome.FAILED
    landed = ctx.requests.landed
    if landed is not None:
        dropped = landed.kind is RequestKind.DROP or ctx.requests.dropped
        return Outcome.DROPPED if dropped else Outcome.ABORTED
    if stopped == "stopped":
        return Outcome.DROPPED
    failed = any(s.status is StepStatus.FAILED for s in ctx.steps.values())
    return Outcome.FAILED if failed or root.status != Status.SUCCESS else Outcome.COMPLETED


def _status_provider(ctx: RunContext, root: py_trees.behaviour.Behaviour
                     ) -> Callable[[], dict[str, Any]]:
    reader = py_trees.blackboard.Client(name="status reply", namespace=keys.NAMESPACE)
    reader.register_key(keys.PHASE, access=py_trees.common.Access.READ)

    def status() -> dict[str, Any]:
        phase = reader.get(keys.PHASE) if reader.exists(keys.PHASE) else None
        landed = ctx.requests.landed
        abort = None if landed is None else {"kind": landed.kind.value,
                                             "source": landed.source.value}
        hands = {h: ctx.kitchen.hands[h].item for h in ("left", "right")}
        last = reasons(ctx, None, None, ctx.cleanup.violations)
        return {"tick": ctx.tick, "step": ctx.current_step(), "phase": phase,
                "state": ctx.lifecycle.state.value,
                "request": None if ctx.lifecycle.request is None else ctx.lifecycle.request.value,
                "held": hands, "abort": abort, "paused": ctx.requests.paused,
                "reason": last[-1].as_dict() if last else None}

    return status


def _camera(kitchen: Kitchen, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    width, height, rgb = kitchen.camera_image(480, 360)
    write_png(path, width, height, rgb)
