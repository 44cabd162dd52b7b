"""The sweep's every-tick cases forked from one run of the recipe.

An abort at tick N in a fresh simulation first replays ticks 1..N-1, and on
a long recipe that replay is most of the case's time: the sweep over every
tick of the bundled recipes was hours of replays. Here the recipe runs once;
at each tick to try, the process forks, and the child, which holds that
tick's simulation, tree and context exactly as a fresh run would have them
(the run is deterministic up to the abort), fires the abort on that tick and
runs the cleanup to its report. The parent runs on to the next tick.

What a fork cannot share is the planner worker's pipes: two processes
writing requests to one worker would read each other's answers. So the
parent keeps one warm worker per concurrent child, each used by one child
at a time; a worker a child leaves busy or dead is replaced. Nor can it
share threads: the planner's thread pool (behaviours/replan.py) and the
threads that plan ahead (planning/forecast.py, whose plans made so far the
child keeps) are made anew in a forked child, and the worker module's lock
too (planning/worker.py).
"""

from __future__ import annotations

import contextlib
import dataclasses
import gc
import json
import os
import signal
import tempfile
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

import py_trees

from behaviours.abort import ScriptedAbort
from behaviours.context import RunContext
from executive.inputs.recipe import AbortTrigger, Recipe
from executive.runner import RunOptions, RunResult, run_recipe
from planning import worker as planning_worker
from planning.domain import DOMAIN_PATH

NEVER = 10**9  # the reference run's trigger tick: its ScriptedAbort node exists, never fires
CASE_TIMEOUT_S = 600.0  # a child past this is killed and counted as a hang
_POLL_S = 0.005

# A child's verdict: the case's run (None when it raised) and the error text.
CaseJudge = Callable[[RunResult | None, str], dict[str, Any]]


@dataclasses.dataclass
class _Child:
    slot: int
    tick: int
    started: float
    out: Path


class _Pool:
    """One warm planner worker per concurrent child."""

    def __init__(self, size: int) -> None:
        self.workers = [self._fresh() for _ in range(size)]
        self.free = list(range(size))

    @staticmethod
    def _fresh() -> planning_worker.PlanningWorker:
        worker = planning_worker.PlanningWorker()
        worker.launch(DOMAIN_PATH)
        return worker

    def ready(self) -> None:
        for worker in self.workers:
            worker.start()  # (read its ready line here, so that every child sees it read)

    def release(self, slot: int, healthy: bool) -> None:
        if not healthy or self.workers[slot].pid is None:
            with contextlib.suppress(Exception):
                self.workers[slot].close()
            self.workers[slot] = self._fresh()
            self.workers[slot].start()
        self.free.append(slot)

    def close(self) -> None:
        for worker in self.workers:
            with contextlib.suppress(Exception):
                worker.close()


def run_forked(reference: Recipe, at: Callable[[int], bool], options: RunOptions, jobs: int,
               judge_case: CaseJudge, on_case: Callable[[int, dict[str, Any]], None],
               case_timeout_s: float = CASE_TIMEOUT_S) -> RunResult:
    """Run `reference` once (its own abort and pauses removed) and fork an abort
    case at each tick it reaches for which `at(tick)`, at most `jobs` at a time. Each child's
    `judge_case(run, error)` result reaches `on_case(tick, result)` in the parent
    (with "seconds" added). Returns the undisturbed run's result."""
    recipe = dataclasses.replace(reference, abort=AbortTrigger(at_tick=NEVER), more_aborts=(),
                                 pauses=())
    pool = _Pool(max(1, jobs))
    pool.ready()
    running: dict[int, _Child] = {}
    in_child: list[_Child] = []
    tmp = Path(tempfile.mkdtemp(prefix="sweep-fork-"))

    pool_size = len(pool.workers)

    def collect(keep: int) -> None:
        """Report the children that ended; wait until at most `keep` still run."""
        while True:
            for pid, child in list(running.items()):
                done, _status = os.waitpid(pid, os.WNOHANG)
                overdue = not done and time.perf_counter() - child.started > case_timeout_s
                if overdue:
                    with contextlib.suppress(ProcessLookupError):
                        os.kill(pid, signal.SIGKILL)
                    os.waitpid(pid, 0)
                if done or overdue:
                    del running[pid]
                    case, idle = _result_of(child, overdue, case_timeout_s)
                    on_case(child.tick, case)
                    pool.release(child.slot, idle)
            if len(running) <= keep:
                return
            time.sleep(_POLL_S)

    def before_tick(ctx: RunContext, root: py_trees.behaviour.Behaviour) -> None:
        if in_child or not at(ctx.tick):
            return
        collect(keep=pool_size - 1)
        slot = pool.free.pop()
        child = _Child(slot, ctx.tick, time.perf_counter(), tmp / f"tick-{ctx.tick}.json")
        gc.freeze()  # the child's collections must not touch (and so copy) every page
        pid = os.fork()
        if pid == 0:
            in_child.append(child)
            planning_worker.use_worker(pool.workers[slot])
            for node in root.iterate():
                if isinstance(node, ScriptedAbort) and node.trigger.at_tick == NEVER:
                    node.trigger = AbortTrigger(at_tick=ctx.tick)
            return
        gc.unfreeze()
        running[pid] = child

    try:
        try:
            result = run_recipe(recipe, dataclasses.replace(options, before_tick=before_tick))
        except BaseException as err:
            if in_child:
                text = _error_text(err)
                _finish_child(in_child[0], lambda: judge_case(None, text))
            raise
        if in_child:
            _finish_child(in_child[0], lambda: judge_case(result, ""))
        collect(keep=0)
        return result
    finally:  # (a child never gets here: _finish_child leaves the process)
        for pid in running:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
            with contextlib.suppress(ChildProcessError):
                os.waitpid(pid, 0)
        pool.close()
        for path in tmp.glob("*.json"):
            path.unlink()
        with contextlib.suppress(OSError):
            tmp.rmdir()


def _finish_child(child: _Child, verdict: Callable[[], dict[str, Any]]) -> NoReturn:
    """In the child: write the case and leave at once, whatever happens (no atexit:
    the worker it used belongs to the parent's pool; and a child that returned
    would run on as a second sweep)."""
    code = 0
    try:
        try:
            case = verdict()
        except BaseException as err:
            case = {"verdict": "exception", "detail": _error_text(err)}
        case = {**case, "worker_idle": planning_worker.default_worker().idle()}
        child.out.write_text(json.dumps(case))
    except BaseException:
        code = 1
    finally:
        os._exit(code)


def _result_of(child: _Child, overdue: bool, timeout_s: float) -> tuple[dict[str, Any], bool]:
    """The child's case (with its seconds), and whether it left its worker idle."""
    seconds = time.perf_counter() - child.started
    if overdue:
        return {"verdict": "hang", "detail": f"killed after {timeout_s:.0f} s",
                "seconds": seconds}, False
    try:
        case = json.loads(child.out.read_text())
    except (OSError, ValueError):
        return {"verdict": "exception", "detail": "the forked case died without a verdict",
                "seconds": seconds}, False
    idle = bool(case.pop("worker_idle", False))
    return {**case, "seconds": seconds}, idle


def _error_text(err: BaseException) -> str:
    return "".join(traceback.format_exception_only(err)).strip()
