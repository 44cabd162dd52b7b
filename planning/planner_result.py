"""How a Fast Downward call ended, whichever way it ran (driver subprocess or
warm worker): one status enum callers branch on, and the driver's exit codes
grouped by meaning."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from planning.plan import PlanAction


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
    """What a planner call produced; `actions` is empty unless SOLVED.

    An anytime search writes one plan file per improvement; the result is the
    last (cheapest) one, also when the call was cut short by its deadline or
    by `improve_s` (then `stopped` says so).
    """

    status: PlanStatus
    actions: list[PlanAction] = field(default_factory=list)
    cost: int | None = None
    planner_ms: float = 0.0  # wall time of the subprocess, start to exit (or kill)
    exit_code: int | None = None  # None when we killed it
    stdout_tail: str = ""  # the end of the driver's output (stdout and stderr), for diagnosis
    plans_found: int = 0  # plan files written (an anytime search writes several)
    first_plan_ms: float | None = None  # when the first plan file was seen
    stopped: str | None = None  # "deadline", "improve_s" or "bound" when killed with a plan in hand
    peak_rss_kb: int | None = None  # the translator's or search's max RSS (warm worker only)
    via: str = "driver"  # "driver" (the fast-downward.py subprocess) or "worker" (planning.worker)
    # what wrote the SAS task: "translator" (Fast Downward's), "sas_writer"
    # (planning/sas_writer.py, warm worker only) or "" (not known: the driver)
    sas_by: str = ""

    @property
    def solved(self) -> bool:
        return self.status.solved
