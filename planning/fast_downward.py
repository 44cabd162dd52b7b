"""The Fast Downward adapter: problem text in, a PlanResult out, within a deadline.

Fast Downward runs as a subprocess (its driver, then the translator and the
search binary as grandchildren) in a fresh temporary directory: the driver
writes `output.sas` and `sas_plan` into its working directory and deletes an
existing plan file at start, so runs must never share a directory. The whole
process group is killed when the deadline passes, so no translator or search
process outlives a timed-out call. Nothing here touches global state (no
chdir, no sys.path edits, no import of the translator, whose package is also
called `pddl`), so `plan()` can run on a worker thread.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from planning import worker
from planning.fd_domain import planner_domain
from planning.fd_paths import driver_path
from planning.plan import PlanAction, parse_plan
from planning.planner_result import PlanResult, PlanStatus, status_for_exit_code

__all__ = [
    "USE_WORKER", "PlanAction", "PlanResult", "PlanStatus", "driver_path", "plan",
    "status_for_exit_code",
]

# Whether `plan()` uses the warm worker (planning.worker) by default. Set the
# environment variable KITCHEN_FD_WORKER=0 to always run the driver subprocess.
USE_WORKER = os.environ.get("KITCHEN_FD_WORKER", "1") != "0"
# Another fast-downward.py for every call that names none (a site's own build of
# Fast Downward; the tests' stand-in for a planner that hangs). The warm worker
# runs the bundled translator, so it is not used then.
DRIVER_ENV = "KITCHEN_FD_DRIVER"

_TAIL_CHARS = 4000


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    # Called before the leader is reaped, so its pid (the group id) cannot be reused yet.
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


def _tail(data: bytes) -> str:
    return data.decode("utf-8", errors="replace")[-_TAIL_CHARS:]


def _first_plan_complete(workdir: Path) -> bool:
    """A plan file written to its end (its cost line): one seen half-written and
    killed at once (`improve_s=0`) could not be read."""
    files = _plan_files(workdir)
    try:
        return bool(files) and b"; cost =" in files[0].read_bytes()
    except OSError:
        return False


def _plan_files(workdir: Path) -> list[Path]:
    single = workdir / "sas_plan"
    if single.exists():
        return [single]
    # Anytime searches write sas_plan.1, sas_plan.2, ...: the last one is the best.
    return sorted(
        (p for p in workdir.glob("sas_plan.*") if p.suffix[1:].isdigit()),
        key=lambda p: int(p.suffix[1:]),
    )


def _read_plan(
    workdir: Path, *, complete_only: bool, first_only: bool = False
) -> tuple[list[PlanAction], int | None, int] | None:
    """The best plan written, its cost and how many plan files there are.

    With `complete_only` (the planner was killed), a file without its closing
    `; cost = ...` line may have been cut off mid-write and is skipped. With
    `first_only`, only the first plan counts (see `plan`'s `improve_s`).
    """
    files = _plan_files(workdir)
    if first_only:
        files = files[:1]
    for path in reversed(files):
        actions, cost = parse_plan(path.read_text())
        if cost is not None or not complete_only:
            return actions, cost, len(files)
    return None


def _command(
    driver: Path,
    workdir: Path,
    domain: Path,
    problem: Path,
    timeout_s: float,
    alias: str | None,
    search: Sequence[str] | None,
    translate_options: Sequence[str],
) -> list[str]:
    launcher = [sys.executable, str(driver)] if driver.suffix == ".py" else [str(driver)]
    cmd = [
        *launcher,
        # A CPU-time backstop in case this process dies before it can kill the group.
        "--overall-time-limit",
        f"{math.ceil(timeout_s) + 1}s",
    ]
    if search is None:
        cmd += ["--alias", alias or "lama-first"]
    cmd += [
        "--plan-file",
        str(workdir / "sas_plan"),
        "--sas-file",
        str(workdir / "output.sas"),
        str(domain),
        str(problem),
    ]
    if translate_options:
        cmd += ["--translate-options", *translate_options]
    if search is not None:
        cmd += ["--search-options", *search]
    return cmd


def plan(
    domain_path: Path | str,
    problem_text: str,
    timeout_s: float,
    alias: str = "lama-first",
    *,
    tmp_parent: Path | str | None = None,
    search: Sequence[str] | None = None,
    translate_options: Sequence[str] = (),
    driver: Path | str | None = None,
    improve_s: float | None = None,
    use_worker: bool | None = None,
    bound: int | None = None,
    cancel: Callable[[], bool] | None = None,
    first_plan_s: float | None = None,
) -> PlanResult:
    """Plan with Fast Downward, killing it (and its children) after `timeout_s` seconds.

    `alias` names a driver configuration (`search` replaces it with the search
    component's own arguments); `driver` runs another `fast-downward.py`
    (default: $KITCHEN_FD_DRIVER, else the bundled one); `improve_s` stops an
    anytime search that long after its first plan, whose best plan is then the
    result (`improve_s=0` takes the first plan, never a better one the search
    wrote before it was stopped: the same problem gives the same plan); `bound`
    (a lower bound on any plan's cost) stops it as soon as a plan costs no more
    (`stopped` is then "bound"); `first_plan_s` stops a search that has no plan
    that long after it started (TIMEOUT, `stopped` "first_plan_s": the caller
    tries another search); `cancel`, asked every few
    milliseconds, stops it when true (`stopped` is then "cancelled": a plan found
    by then is the result, else TIMEOUT). The call goes to the warm worker
    (planning.worker: the same answer without the driver's start-up) when it can
    take it, unless `use_worker` is False; `result.via` says which ran. Either is
    given the domain without the axioms nothing needs (planning.fd_domain). The
    temporary directory goes under `tmp_parent` and is removed before returning.
    """
    if timeout_s <= 0:
        raise ValueError(f"timeout_s must be positive, got {timeout_s}")
    if driver is None:
        driver = os.environ.get(DRIVER_ENV) or None
    # The same translation without the axioms nothing needs (planning.fd_domain).
    domain_path = planner_domain(domain_path, problem_text)
    if (USE_WORKER if use_worker is None else use_worker) and driver is None:
        result = worker.try_plan(
            domain_path, problem_text, timeout_s, alias, search=search,
            translate_options=translate_options, improve_s=improve_s, tmp_parent=tmp_parent,
            bound=bound, cancel=cancel, first_plan_s=first_plan_s,
        )
        if result is not None:
            return result
    driver = Path(driver) if driver is not None else driver_path()
    domain = Path(domain_path).resolve()
    with tempfile.TemporaryDirectory(prefix="fd-", dir=tmp_parent) as tmp:
        workdir = Path(tmp)
        problem = workdir / "problem.pddl"
        problem.write_text(problem_text)
        log_path = workdir / "planner.log"
        cmd = _command(driver, workdir, domain, problem, timeout_s, alias, search,
                       translate_options)
        start = time.perf_counter()
        with log_path.open("wb") as log:
            proc = subprocess.Popen(
                cmd,
                cwd=workdir,
                stdin=subprocess.DEVNULL,
                stdout=log,  # a file, not a pipe: a chatty anytime search never blocks on it
                stderr=subprocess.STDOUT,
                start_new_session=True,  # its own process group: one kill reaches every child
            )
            try:
                stopped, first_seen = _wait(proc, workdir, start, timeout_s, improve_s, bound,
                                            cancel, first_plan_s)
            except BaseException:
                _kill_group(proc)
                proc.wait()
                raise
        elapsed = (time.perf_counter() - start) * 1000
        tail = _tail(log_path.read_bytes())
        first_ms = None if first_seen is None else (first_seen - start) * 1000
        found = _read_plan(workdir, complete_only=stopped is not None,
                           first_only=stopped == "improve_s" and improve_s == 0)
        if stopped is not None:
            if found is None:
                return PlanResult(PlanStatus.TIMEOUT, planner_ms=elapsed, stdout_tail=tail,
                                  stopped=stopped)
            actions, cost, count = found
            return PlanResult(
                PlanStatus.SOLVED,
                actions=actions,
                cost=cost if cost is not None else len(actions),
                planner_ms=elapsed,
                stdout_tail=tail,
                plans_found=count,
                first_plan_ms=first_ms,
                stopped=stopped,
            )
        code = proc.returncode
        status = status_for_exit_code(code)
        if status is not PlanStatus.SOLVED:
            return PlanResult(status, planner_ms=elapsed, exit_code=code, stdout_tail=tail)
        if found is None:
            return PlanResult(
                PlanStatus.CRASHED,
                planner_ms=elapsed,
                exit_code=code,
                stdout_tail=tail + "\n[plan(): exit code 0 but no plan file]",
            )
        actions, cost, count = found
        return PlanResult(
            PlanStatus.SOLVED,
            actions=actions,
            cost=cost if cost is not None else len(actions),
            planner_ms=elapsed,
            exit_code=code,
            stdout_tail=tail,
            plans_found=count,
            first_plan_ms=first_ms if first_ms is not None else elapsed,
        )


_POLL_S = 0.005


def _wait(
    proc: subprocess.Popen[bytes],
    workdir: Path,
    start: float,
    timeout_s: float,
    improve_s: float | None,
    bound: int | None = None,
    cancel: Callable[[], bool] | None = None,
    first_plan_s: float | None = None,
) -> tuple[str | None, float | None]:
    """Wait for the planner to end; kill it at the deadline, `improve_s` after its
    first plan, at a plan costing no more than `bound`, `first_plan_s` after the
    driver starts its search with no plan yet, or once `cancel()` is true.
    Returns why it was killed (None: it ended) and when a plan was first seen."""
    first_seen: float | None = None
    search_seen = _SearchStart(workdir / "planner.log") if first_plan_s is not None else None
    judged = 0  # plan files whose cost was read
    deadline = start + timeout_s
    while True:
        try:
            proc.wait(timeout=_POLL_S)
            if first_seen is None and _first_plan_complete(workdir):
                first_seen = time.perf_counter()
            return None, first_seen
        except subprocess.TimeoutExpired:
            pass
        now = time.perf_counter()
        if first_seen is None and _first_plan_complete(workdir):
            first_seen = now
        if bound is not None and first_seen is not None:
            files = _plan_files(workdir)
            if len(files) > judged:
                cost = parse_plan(files[-1].read_text())[1]
                if cost is not None:  # (complete: the cost line comes last)
                    judged = len(files)
                    if cost <= bound:
                        _kill_group(proc)
                        proc.wait()
                        return "bound", first_seen
        if cancel is not None and cancel():
            _kill_group(proc)
            proc.wait()
            return "cancelled", first_seen
        if now >= deadline:
            _kill_group(proc)
            proc.wait()
            return "deadline", first_seen
        if search_seen is not None and first_plan_s is not None and first_seen is None:
            began = search_seen.when(now)
            if began is not None and now >= began + first_plan_s:
                _kill_group(proc)
                proc.wait()
                return "first_plan_s", first_seen
        if improve_s is not None and first_seen is not None and now >= first_seen + improve_s:
            _kill_group(proc)
            proc.wait()
            return "improve_s", first_seen


class _SearchStart:
    """When the driver's log first says it runs the search (its translator runs
    first, and a first plan's time limit is the search's): read as the log grows."""

    MARK = b"INFO     Running search"

    def __init__(self, log: Path) -> None:
        self.log, self.read, self.seen = log, 0, None

    def when(self, now: float) -> float | None:
        if self.seen is None:
            try:
                with self.log.open("rb") as f:
                    f.seek(max(0, self.read - len(self.MARK)))  # (a mark cut at the end)
                    text = f.read()
                    self.read = f.tell()
            except OSError:
                return None
            if self.MARK in text:
                self.seen = now
        return self.seen
