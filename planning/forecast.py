"""Cleanups planned ahead: while the recipe runs, the planner's idle core plans
the cleanup an abort would need now, so that an abort landing in that state
finds its plan made.

The run hands over world states as each recipe phase begins: the one the
kitchen is in and the one the phase's skill will leave (behaviours/context.py
calls CleanupPlanner.anticipate). One background thread maps them, another
plans them exactly as an abort would (same settings, same ladder, same
check), the newest hand-over first; a hand-over that shares no state with an
older one cancels that (the run has moved on). The abort maps its own fresh
look as always and asks `take` for that exact problem text: a plan made for
it is used as it is (it was checked against that very problem); one being
planned at that moment is waited for (it started earlier than a fresh call
would); anything else is cancelled, so the worker is free, and the abort
plans as it always did. Nothing is guessed: a different state is a
different problem text, and a miss costs only the cancel.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import os
import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from planning.ladder import CleanupPlan
from planning.problem import MappedProblem

KEPT = 8  # plans kept for states seen lately (an abort's state is one of the last)

# Maps a world state to its problem (None: it cannot be mapped), and plans a problem
# (with a cancel to ask) as the abort would.
MapJob = Callable[[], MappedProblem | None]
PlanJob = Callable[[MappedProblem, Callable[[], bool]], CleanupPlan]


@dataclass
class _Job:
    """Problems to plan ahead, in order; each text's event is set once it is planned
    (or given up)."""

    planned: dict[str, threading.Event]
    problems: list[MappedProblem]
    plan: PlanJob
    cancel: threading.Event = field(default_factory=threading.Event)
    done: threading.Event = field(default_factory=threading.Event)
    started: bool = False
    planning: str | None = None  # the text being planned now


class Forecast:
    """Plans ahead for one planner; thread-safe. One thread maps the states handed
    over, another plans them, the newest hand-over first (the state a skill will
    leave is the likeliest an abort finds next): a state the planner already
    has, or is about to plan, is not planned again, and a hand-over shares no
    state with an older one cancels that (the run has moved on)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._known: OrderedDict[str, CleanupPlan] = OrderedDict()
        self._jobs: list[_Job] = []  # queued or being planned, oldest first
        self._mapping: concurrent.futures.Future[None] | None = None  # the latest
        self.made = 0  # plans made ahead
        self.used = 0  # of them taken by an abort
        _LIVE.add(self)

    def ahead(self, problems_of: Sequence[MapJob], plan: PlanJob) -> None:
        """Plan with `plan`, in the background and in this order, the problems that
        `problems_of` map (the state now, then the one the running skill will leave)."""
        with self._lock:
            self._mapping = _threads().mapper.submit(self._queue, list(problems_of), plan)

    def _queue(self, problems_of: list[MapJob], plan: PlanJob) -> None:
        problems: dict[str, MappedProblem] = {}
        for problem_of in problems_of:
            problem = problem_of()
            if problem is not None:
                problems.setdefault(problem.text, problem)
        with self._lock:
            live = [j for j in self._jobs if not j.cancel.is_set()]
            for job in live:
                if not job.planned.keys() & problems.keys():  # its states are past
                    job.cancel.set()
            coming = {t for j in live if not j.cancel.is_set() for t in j.planned}
            todo = [p for t, p in problems.items() if t not in self._known and t not in coming]
            if not todo:
                return
            self._jobs.append(_Job({p.text: threading.Event() for p in todo}, todo, plan))
        _threads().planner.submit(self._plan_newest)

    def _plan_newest(self) -> None:
        """One job: the newest not yet begun (each hand-over queues one of these)."""
        with self._lock:
            job = next((j for j in reversed(self._jobs) if not j.started), None)
            if job is None:
                return
            job.started = True
        try:
            for problem in job.problems:
                if job.cancel.is_set():
                    break
                job.planning = problem.text
                result = job.plan(problem, job.cancel.is_set)
                if result.solved and not job.cancel.is_set():
                    with self._lock:
                        self._known[problem.text] = result
                        while len(self._known) > KEPT:
                            self._known.popitem(last=False)
                        self.made += 1
                job.planned[problem.text].set()
        finally:
            for event in job.planned.values():
                event.set()
            with self._lock:
                if job in self._jobs:
                    self._jobs.remove(job)
            job.done.set()

    def take(self, text: str) -> CleanupPlan | None:
        """The plan made ahead for the problem `text`, waiting for it if it is being
        made; else None. Either way nothing is being planned ahead when it returns,
        so the worker is free for the abort's own call."""
        mapping = self._mapping
        if mapping is not None:
            with contextlib.suppress(Exception):  # (a state handed over just now)
                mapping.result()
        with self._lock:
            found = self._known.get(text)
            # Waited for only while it is being planned: one queued behind another
            # state is planned sooner by the abort's own call.
            waiting = [j.planned[text] for j in self._jobs
                       if j.planning == text and not j.cancel.is_set()]
        if found is None and waiting:
            waiting[0].wait()
        self.stop()
        with self._lock:
            found = self._known.get(text)
            if found is not None:
                self.used += 1
        return found

    @property
    def busy(self) -> bool:
        """Whether a state handed over is still being mapped or planned."""
        mapping = self._mapping
        return bool(self._jobs) or (mapping is not None and not mapping.done())

    def planned(self) -> set[str]:
        """The problem texts with a plan made ahead, now."""
        with self._lock:
            return set(self._known)

    def wait_idle(self) -> None:
        """Until every state handed over is mapped and planned (tests, the bench)."""
        while True:
            mapping = self._mapping
            if mapping is not None:
                with contextlib.suppress(Exception):
                    mapping.result()
            with self._lock:
                jobs = list(self._jobs)
            if not jobs and mapping is self._mapping:
                return
            for job in jobs:
                job.done.wait()

    def stop(self) -> None:
        """Cancel what is being planned ahead, and wait until it has stopped."""
        with self._lock:
            jobs = list(self._jobs)
        for job in jobs:
            job.cancel.set()
        for job in jobs:  # (a job not begun yet ends at once: it is cancelled)
            job.done.wait()

    def _forget_threads(self) -> None:
        # In a forked child (the sweep's cases): the threads and their jobs are the parent's.
        self._lock = threading.Lock()
        self._jobs = []
        self._mapping = None


@dataclass
class _Threads:
    """The process's two forecast threads, shared by every planner (a run each):
    one maps, one plans."""

    mapper: concurrent.futures.ThreadPoolExecutor
    planner: concurrent.futures.ThreadPoolExecutor


_THREADS: _Threads | None = None
_THREADS_LOCK = threading.Lock()


def _threads() -> _Threads:
    global _THREADS
    with _THREADS_LOCK:
        if _THREADS is None:
            _THREADS = _Threads(
                concurrent.futures.ThreadPoolExecutor(max_workers=1,
                                                      thread_name_prefix="forecast-map"),
                concurrent.futures.ThreadPoolExecutor(max_workers=1,
                                                      thread_name_prefix="forecast-plan"))
        return _THREADS


_LIVE: weakref.WeakSet[Forecast] = weakref.WeakSet()


def _after_fork() -> None:
    global _THREADS, _THREADS_LOCK
    _THREADS, _THREADS_LOCK = None, threading.Lock()
    for forecast in list(_LIVE):
        forecast._forget_threads()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)
