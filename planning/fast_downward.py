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
import enum
import importlib.util
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from planning.errors import ToolNotInstalled
from planning.plan import PlanAction, parse_plan

__all__ = ["PlanAction", "PlanResult", "PlanStatus", "driver_path", "plan", "status_for_exit_code"]

_TAIL_CHARS = 4000


class PlanStatus(enum.Enum):
    """How a planner call ended. Callers branch on this, never on exit codes."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"  # proven: no plan exists
    UNSOLVED_INCOMPLETE = "unsolved_incomplete"  # search gave up without a proof
    TIMEOUT = "timeout"
    OUT_OF_MEMORY = "out_of_memory"
    INPUT_ERROR = "input_error"  # the PDDL or the options were rejected
    UNSUPPORTED = "unsupported"  # e.g. a heuristic that does not support axioms
    CRASHED = "crashed"  # anything else: critical errors, signals, unknown codes

    @property
    def solved(self) -> bool:
        return self is PlanStatus.SOLVED

    @property
    def resource_limit(self) -> bool:
        """Ran out of time or memory: a fallback may still be worth trying."""
        return self in (PlanStatus.TIMEOUT, PlanStatus.OUT_OF_MEMORY)

    @property
    def error(self) -> bool:
        """The call itself went wrong (as opposed to a proven or unproven no-plan)."""
        return self in (PlanStatus.INPUT_ERROR, PlanStatus.UNSUPPORTED, PlanStatus.CRASHED)


# Fast Downward's driver exit codes (driver/returncodes.py), grouped by meaning.
_EXIT_CODES: dict[int, PlanStatus] = {
    0: PlanStatus.SOLVED,  # SUCCESS
    1: PlanStatus.SOLVED,  # SEARCH_PLAN_FOUND_AND_OUT_OF_MEMORY
    2: PlanStatus.SOLVED,  # SEARCH_PLAN_FOUND_AND_OUT_OF_TIME
    3: PlanStatus.SOLVED,  # SEARCH_PLAN_FOUND_AND_OUT_OF_MEMORY_AND_TIME
    10: PlanStatus.UNSOLVABLE,  # TRANSLATE_UNSOLVABLE
    11: PlanStatus.UNSOLVABLE,  # SEARCH_UNSOLVABLE
    12: PlanStatus.UNSOLVED_INCOMPLETE,  # SEARCH_UNSOLVED_INCOMPLETE
    13: PlanStatus.UNSOLVABLE,  # SEARCH_UNSOLVABLE_WITHIN_BOUND (we set no bound)
    20: PlanStatus.OUT_OF_MEMORY,  # TRANSLATE_OUT_OF_MEMORY
    21: PlanStatus.TIMEOUT,  # TRANSLATE_OUT_OF_TIME
    22: PlanStatus.OUT_OF_MEMORY,  # SEARCH_OUT_OF_MEMORY
    23: PlanStatus.TIMEOUT,  # SEARCH_OUT_OF_TIME
    24: PlanStatus.OUT_OF_MEMORY,  # SEARCH_OUT_OF_MEMORY_AND_TIME
    30: PlanStatus.CRASHED,  # TRANSLATE_CRITICAL_ERROR
    31: PlanStatus.INPUT_ERROR,  # TRANSLATE_INPUT_ERROR
    32: PlanStatus.CRASHED,  # SEARCH_CRITICAL_ERROR
    33: PlanStatus.INPUT_ERROR,  # SEARCH_INPUT_ERROR
    34: PlanStatus.UNSUPPORTED,  # SEARCH_UNSUPPORTED
    35: PlanStatus.CRASHED,  # DRIVER_CRITICAL_ERROR
    36: PlanStatus.INPUT_ERROR,  # DRIVER_INPUT_ERROR
    37: PlanStatus.UNSUPPORTED,  # DRIVER_UNSUPPORTED
}


def status_for_exit_code(code: int) -> PlanStatus:
    """The status a Fast Downward driver exit code stands for."""
    return _EXIT_CODES.get(code, PlanStatus.CRASHED)


@dataclass(frozen=True)
class PlanResult:
    """What a planner call produced; `actions` is empty unless SOLVED."""

    status: PlanStatus
    actions: list[PlanAction] = field(default_factory=list)
    cost: int | None = None
    planner_ms: float = 0.0  # wall time of the subprocess, start to exit (or kill)
    exit_code: int | None = None  # None when we killed it
    stdout_tail: str = ""  # the end of the driver's output (stdout and stderr), for diagnosis

    @property
    def solved(self) -> bool:
        return self.status.solved


def driver_path() -> Path:
    """Fast Downward's `fast-downward.py` as shipped by up-fast-downward.

    Located without importing `up_fast_downward` (which needs unified_planning).
    """
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise ToolNotInstalled("Fast Downward not found: pip install up-fast-downward")
    path = Path(next(iter(spec.submodule_search_locations))) / "downward" / "fast-downward.py"
    if not path.is_file():
        raise ToolNotInstalled(f"Fast Downward driver missing at {path}")
    return path


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    # Called before the leader is reaped, so its pid (the group id) cannot be reused yet.
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


def _drain(proc: subprocess.Popen[bytes]) -> bytes:
    """What is left of the output of a killed run, without waiting on a stray holder of the pipe."""
    try:
        out, _ = proc.communicate(timeout=5)
        return out or b""
    except subprocess.TimeoutExpired:
        if proc.stdout is not None:
            proc.stdout.close()
        proc.wait()
        return b""


def _tail(data: bytes) -> str:
    return data.decode("utf-8", errors="replace")[-_TAIL_CHARS:]


def _read_plan(workdir: Path) -> tuple[list[PlanAction], int | None] | None:
    single = workdir / "sas_plan"
    if single.exists():
        return parse_plan(single.read_text())
    # Anytime aliases write sas_plan.1, sas_plan.2, ...: the last one is the best.
    numbered = sorted(workdir.glob("sas_plan.*"), key=lambda p: int(p.suffix[1:] or 0))
    if numbered:
        return parse_plan(numbered[-1].read_text())
    return None


def plan(
    domain_path: Path | str,
    problem_text: str,
    timeout_s: float,
    alias: str = "lama-first",
    *,
    tmp_parent: Path | str | None = None,
) -> PlanResult:
    """Plan with Fast Downward, killing it (and its children) after `timeout_s` seconds.

    `tmp_parent` is where the per-call temporary directory goes (default: the
    system's); it is removed before returning.
    """
    if timeout_s <= 0:
        raise ValueError(f"timeout_s must be positive, got {timeout_s}")
    driver = driver_path()
    domain = Path(domain_path).resolve()
    with tempfile.TemporaryDirectory(prefix="fd-", dir=tmp_parent) as tmp:
        workdir = Path(tmp)
        problem = workdir / "problem.pddl"
        problem.write_text(problem_text)
        cmd = [
            sys.executable,
            str(driver),
            # A CPU-time backstop in case this process dies before it can kill the group.
            "--overall-time-limit",
            f"{math.ceil(timeout_s) + 1}s",
            "--alias",
            alias,
            "--plan-file",
            str(workdir / "sas_plan"),
            "--sas-file",
            str(workdir / "output.sas"),
            str(domain),
            str(problem),
        ]
        start = time.perf_counter()
        proc = subprocess.Popen(
            cmd,
            cwd=workdir,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its own process group: one kill reaches every child
        )
        try:
            out, _ = proc.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            out = _drain(proc)
            elapsed = (time.perf_counter() - start) * 1000
            return PlanResult(PlanStatus.TIMEOUT, planner_ms=elapsed, stdout_tail=_tail(out))
        except BaseException:
            _kill_group(proc)
            proc.wait()
            raise
        elapsed = (time.perf_counter() - start) * 1000
        code = proc.returncode
        status = status_for_exit_code(code)
        tail = _tail(out)
        if status is not PlanStatus.SOLVED:
            return PlanResult(status, planner_ms=elapsed, exit_code=code, stdout_tail=tail)
        found = _read_plan(workdir)
        if found is None:
            return PlanResult(
                PlanStatus.CRASHED,
                planner_ms=elapsed,
                exit_code=code,
                stdout_tail=tail + "\n[plan(): exit code 0 but no plan file]",
            )
        actions, cost = found
        return PlanResult(
            PlanStatus.SOLVED,
            actions=actions,
            cost=cost if cost is not None else len(actions),
            planner_ms=elapsed,
            exit_code=code,
            stdout_tail=tail,
        )
