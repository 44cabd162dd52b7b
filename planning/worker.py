"""A warm planning worker: Fast Downward without the driver's start-up, in its own process.

    from planning import worker
    worker.launch(DOMAIN_PATH)            # optional: start it now, do not wait (run start)
    worker.start()                        # optional: wait until it is ready
    result = worker.plan(DOMAIN_PATH, problem_text, timeout_s=5.0)   # a fast_downward.PlanResult
    worker.close()                        # also registered with atexit

The worker (`planning/_worker_server.py`, its own process and process group)
imports the translator once. Each request is translated in a fork of it (so
the translator's module globals start fresh every time, as in the driver's
own translator process) and searched by the `downward` binary, exactly as the
driver runs them; the result is what `fast_downward.plan` would return for the
same call (statuses from the same exit codes, plan files read the same way).

Deadline: the worker kills its translator fork or search at `timeout_s` (or
`improve_s` after the first plan of an anytime search). Should the worker
itself overrun that by `GRACE_S`, or die, the client kills its whole process
group, reports TIMEOUT or CRASHED, and starts a new worker on the next call.
One request at a time: a call that finds the worker busy (another thread)
gets `None` from `try_plan` and the caller runs the subprocess driver.
`cancel` (a callable, asked every few milliseconds while the request runs)
stops it: the worker kills its translator or search and stays warm; the
result is then whatever an ended search leaves (`stopped` is "cancelled").
"""

from __future__ import annotations

import atexit
import contextlib
import json
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from planning.fd_domain import planner_domain
from planning.fd_paths import driver_path
from planning.plan import parse_plan
from planning.planner_result import PlanResult, PlanStatus, status_for_exit_code

__all__ = ["GRACE_S", "PlanningWorker", "close", "default_worker", "launch", "plan", "start",
           "try_plan", "use_worker"]

GRACE_S = 0.5  # how long past its deadline the worker may take before it is killed
_START_TIMEOUT_S = 30.0
_CANCEL_POLL_S = 0.005
_CANCEL_LINE = b'{"cancel": true}\n'  # planning/_worker_server.py's CANCEL
_TAIL_CHARS = 4000
_SERVER = Path(__file__).with_name("_worker_server.py")


class WorkerError(RuntimeError):
    """The worker could not be started."""


class PlanningWorker:
    """One warm worker process; thread-safe (one request at a time)."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen[bytes] | None = None
        self._owner = os.getpid()  # the process that started it (and can wait for it)
        self._ready = False  # its "ready" line has been read
        self._domains: tuple[str, ...] = ()  # parsed by the server before it is ready
        self._buf = b""
        self._lock = threading.Lock()
        self.restarts = 0  # workers started after the first (kills, crashes, close)
        self._starts = 0
        self.requests = 0
        # Ask the server to write kitchen tasks with planning/sas_writer.py (it
        # runs the translator on whatever that declines). False: the translator
        # always, as the driver does (benchmarks compare the two).
        self.sas_writer = True

    # -- life cycle ---------------------------------------------------------------
    @property
    def pid(self) -> int | None:
        return self._proc.pid if self._alive() else None

    def launch(self, *domains: Path | str) -> None:
        """Start the worker without waiting for it (idempotent): it imports the
        translator and parses `domains` on its own core while the caller goes on
        loading the run; the first request (or `start`) waits for the rest."""
        with self._lock:
            if domains:  # (as fast_downward.plan will name them: planning.fd_domain)
                self._domains = tuple(str(planner_domain(d)) for d in domains)
            self._spawn()

    def start(self) -> None:
        """Start the worker now (idempotent) and wait until it has imported the translator."""
        with self._lock:
            self._ensure_started()

    def _ensure_started(self) -> None:
        self._spawn()
        if self._ready:
            return
        line = self._read_line(time.perf_counter() + _START_TIMEOUT_S)
        if line is None or not json.loads(line).get("ready"):
            self._reap()
            raise WorkerError("the planning worker did not start")
        self._ready = True

    def _spawn(self) -> None:
        if self._alive():
            return
        if self._proc is not None:
            self._reap()
        if self._starts:
            self.restarts += 1
        self._starts += 1
        downward = driver_path().parent
        proc = subprocess.Popen(
            [sys.executable, "-P", str(_SERVER), str(downward), *self._domains],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            start_new_session=True,  # one killpg reaches the translator fork and the search
            close_fds=True,
        )
        self._proc, self._buf, self._ready = proc, b"", False
        self._owner = os.getpid()

    def _reap(self) -> None:
        proc, self._proc, self._ready = self._proc, None, False
        if proc is None:
            return
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)  # the leader is not reaped yet: pgid is ours
        for stream in (proc.stdin, proc.stdout):
            with contextlib.suppress(OSError):
                if stream is not None:
                    stream.close()
        proc.wait()

    def close(self) -> None:
        """Stop the worker (and anything it runs). A later call starts a new one."""
        with self._lock:
            proc = self._proc
            if proc is None:
                return
            if self._alive() and proc.stdin is not None:
                with contextlib.suppress(OSError):
                    proc.stdin.close()  # EOF: the server returns
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(timeout=1.0)
            self._reap()

    def _alive(self) -> bool:
        proc = self._proc
        if proc is None:
            return False
        if os.getpid() == self._owner:
            return proc.poll() is None
        # A forked process (the sweep's cases) uses its parent's worker but cannot wait
        # for it: Popen.poll() would call it dead (ECHILD) and start another.
        try:
            os.kill(proc.pid, 0)
        except OSError:
            return False
        return True

    def idle(self) -> bool:
        """No request in hand (none is being served or waited for)."""
        if not self._lock.acquire(blocking=False):
            return False
        self._lock.release()
        return True

    # -- protocol -----------------------------------------------------------------
    def _read_line(self, deadline: float,
                   cancel: Callable[[], bool] | None = None) -> bytes | None:
        """One line from the worker, or None on EOF or when the deadline passes;
        once `cancel()` is true, the worker is told to stop (it answers at once)."""
        assert self._proc is not None and self._proc.stdout is not None
        fd = self._proc.stdout.fileno()
        told = False
        while b"\n" not in self._buf:
            left = deadline - time.perf_counter()
            if left <= 0:
                return None
            if cancel is not None and not told and cancel():
                told = True
                with contextlib.suppress(OSError):
                    assert self._proc.stdin is not None
                    self._proc.stdin.write(_CANCEL_LINE)
                    self._proc.stdin.flush()
            wait = left if cancel is None or told else min(left, _CANCEL_POLL_S)
            ready, _, _ = select.select([fd], [], [], wait)
            if not ready:
                continue
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                return None
            self._buf += chunk
        line, _, self._buf = self._buf.partition(b"\n")
        return line

    def _request(self, req: dict, deadline: float,
                 cancel: Callable[[], bool] | None = None) -> dict | None:
        self._ensure_started()
        assert self._proc is not None and self._proc.stdin is not None
        try:
            self._proc.stdin.write(json.dumps(req).encode() + b"\n")
            self._proc.stdin.flush()
        except OSError:
            return None
        line = self._read_line(deadline, cancel)
        return None if line is None else json.loads(line)

    # -- planning -----------------------------------------------------------------
    def try_plan(
        self,
        domain_path: Path | str | None,
        problem_text: str,
        timeout_s: float,
        alias: str | None = "lama-first",
        *,
        domain_text: str | None = None,
        search: Sequence[str] | None = None,
        translate_options: Sequence[str] = (),
        improve_s: float | None = None,
        tmp_parent: Path | str | None = None,
        blocking: bool = False,
        bound: int | None = None,
        cancel: Callable[[], bool] | None = None,
        first_plan_s: float | None = None,
    ) -> PlanResult | None:
        """Plan like `fast_downward.plan`; None when the worker cannot take the call
        (busy with another thread and not `blocking`, a portfolio alias, no worker)."""
        if timeout_s <= 0:
            raise ValueError(f"timeout_s must be positive, got {timeout_s}")
        if (domain_path is None) == (domain_text is None):
            raise ValueError("give exactly one of domain_path and domain_text")
        if not self._lock.acquire(blocking=blocking):
            return None
        try:
            return self._plan_locked(domain_path, domain_text, problem_text, timeout_s, alias,
                                     search, translate_options, improve_s, tmp_parent, bound,
                                     cancel, first_plan_s)
        finally:
            self._lock.release()

    def plan(self, domain_path: Path | str | None, problem_text: str, timeout_s: float,
             alias: str | None = "lama-first", **kwargs: object) -> PlanResult:
        """`try_plan`, waiting for the worker if it is busy; a portfolio alias is an
        INPUT_ERROR here (run those with `fast_downward.plan(use_worker=False)`)."""
        result = self.try_plan(domain_path, problem_text, timeout_s, alias, blocking=True,
                               **kwargs)  # type: ignore[arg-type]
        if result is None:
            return PlanResult(PlanStatus.INPUT_ERROR, stdout_tail=f"not a search alias: {alias}")
        return result

    def _plan_locked(self, domain_path, domain_text, problem_text, timeout_s, alias, search,
                     translate_options, improve_s, tmp_parent, bound=None,
                     cancel=None, first_plan_s=None) -> PlanResult | None:
        try:
            self._ensure_started()
        except (OSError, WorkerError):
            return None
        start = time.perf_counter()
        with tempfile.TemporaryDirectory(prefix="fdw-", dir=tmp_parent) as tmp:
            workdir = Path(tmp)
            problem = workdir / "problem.pddl"
            problem.write_text(problem_text)
            if domain_text is not None:
                domain = workdir / "domain.pddl"
                domain.write_text(domain_text)
            else:
                domain = Path(domain_path).resolve()
            req = {
                "workdir": str(workdir), "domain": str(domain), "problem": str(problem),
                "timeout_s": timeout_s, "alias": alias,
                "search": list(search) if search is not None else None,
                "translate_options": list(translate_options), "improve_s": improve_s,
                "bound": bound, "sas_writer": self.sas_writer, "first_plan_s": first_plan_s,
            }
            self.requests += 1
            deadline = start + timeout_s + GRACE_S
            resp = self._request(req, deadline, cancel)
            elapsed = (time.perf_counter() - start) * 1000
            log = workdir / "planner.log"
            tail = (log.read_bytes().decode("utf-8", "replace")[-_TAIL_CHARS:]
                    if log.exists() else "")
            if resp is None:
                # the end of the pipe before the deadline: it died (it may not be reaped
                # yet, so it can still look alive)
                alive = time.perf_counter() >= deadline and self._alive()
                self._reap()  # killed (overran) or dead: a new worker next time
                if alive:
                    return PlanResult(PlanStatus.TIMEOUT, planner_ms=elapsed,
                                      stdout_tail=tail + "\n[worker: killed at its deadline]")
                return PlanResult(PlanStatus.CRASHED, planner_ms=elapsed,
                                  stdout_tail=tail + "\n[worker: died]")
            if resp.get("fallback"):
                return None
            if "error" in resp:
                self._reap()
                return PlanResult(PlanStatus.CRASHED, planner_ms=elapsed,
                                  stdout_tail=tail + "\n" + resp["error"][-_TAIL_CHARS:])
        return _result(resp, elapsed, tail)


def _result(resp: dict, elapsed: float, tail: str) -> PlanResult:
    """The PlanResult `fast_downward.plan` gives for the same outcome."""
    stopped = resp.get("stopped")
    code = resp.get("exit_code")
    rss = max(resp.get("translate_rss_kb") or 0, resp.get("search_rss_kb") or 0) or None
    first_ms = resp.get("first_plan_ms")
    found = None
    texts = resp.get("plans") or []
    for text in reversed(texts):
        actions, cost = parse_plan(text)
        if cost is not None or stopped is None:
            found = actions, cost, len(texts)
            break
    common = {"planner_ms": elapsed, "stdout_tail": tail, "peak_rss_kb": rss, "via": "worker",
              "sas_by": resp.get("translator") or ""}
    if stopped is not None:
        if found is None:
            return PlanResult(PlanStatus.TIMEOUT, stopped=stopped, **common)
        actions, cost, count = found
        return PlanResult(PlanStatus.SOLVED, actions=actions,
                          cost=cost if cost is not None else len(actions), plans_found=count,
                          first_plan_ms=first_ms, stopped=stopped, **common)
    status = status_for_exit_code(code)
    if status is not PlanStatus.SOLVED:
        return PlanResult(status, exit_code=code, **common)
    if found is None:
        common["stdout_tail"] = tail + "\n[worker: exit code 0 but no plan file]"
        return PlanResult(PlanStatus.CRASHED, exit_code=code, **common)
    actions, cost, count = found
    return PlanResult(PlanStatus.SOLVED, actions=actions,
                      cost=cost if cost is not None else len(actions), exit_code=code,
                      plans_found=count,
                      first_plan_ms=first_ms if first_ms is not None else elapsed, **common)


_DEFAULT: PlanningWorker | None = None
_DEFAULT_LOCK = threading.Lock()


def _fresh_lock() -> None:
    # A forked child (the sweep's cases) must not inherit the lock held by a thread
    # of its parent's (the plans made ahead, planning/forecast.py).
    global _DEFAULT_LOCK
    _DEFAULT_LOCK = threading.Lock()


os.register_at_fork(after_in_child=_fresh_lock)


def default_worker() -> PlanningWorker:
    """The process-wide worker (created on first use; closed at exit)."""
    global _DEFAULT
    with _DEFAULT_LOCK:
        if _DEFAULT is None:
            _DEFAULT = PlanningWorker()
            atexit.register(_DEFAULT.close)
        return _DEFAULT


def use_worker(worker: PlanningWorker) -> None:
    """Make `worker` the process-wide one: a sweep case forked from a running
    recipe (executive/tools/sweep_fork.py) plans on a worker of its own, never
    on its parent's."""
    global _DEFAULT
    with _DEFAULT_LOCK:
        _DEFAULT = worker


def launch(*domains: Path | str) -> None:
    """Start the process-wide worker without waiting (see PlanningWorker.launch)."""
    default_worker().launch(*domains)


def start() -> None:
    """Start the process-wide worker now, so that the first abort does not pay for it."""
    default_worker().start()


def plan(domain_path: Path | str | None, problem_text: str, timeout_s: float,
         alias: str | None = "lama-first", **kwargs: object) -> PlanResult:
    return default_worker().plan(domain_path, problem_text, timeout_s, alias, **kwargs)


def try_plan(domain_path: Path | str | None, problem_text: str, timeout_s: float,
             alias: str | None = "lama-first", **kwargs: object) -> PlanResult | None:
    return default_worker().try_plan(domain_path, problem_text, timeout_s, alias, **kwargs)


def close() -> None:
    """Stop the process-wide worker, if one runs."""
    if _DEFAULT is not None:
        _DEFAULT.close()
