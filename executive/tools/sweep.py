"""The abort-everywhere sweep: abort (and drop) a recipe at every k-th tick and
at every phase entry, and count how each ends. A phase case runs in a fresh
simulation; a tick case is forked from one run of the recipe at its tick
(executive/tools/sweep_fork.py), or run fresh too (`fork=False`).

An executive is judged by its worst moment. A run passes when it ends
verified safe (exit 0), or, only where no cleanup can exist, with exact
violations (exit 1); it fails on an exception, a hang (tick limit), an item
left on the floor, bodies sunk into one another (penetration, from contact points), a
hot item shut in a cupboard, or, after an abort, a robot still holding something.
A drop is expected to leave things as they are: it passes when it ends
with a report and the exit code that report implies. A pause (with `pauses`)
is resumed a second later and passes when the recipe then ends as the
undisturbed run did: completed, every item where it was, the same hands.
"""

from __future__ import annotations

import dataclasses
import os
import time
import traceback
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from executive.inputs.recipe import AbortTrigger, Recipe
from executive.runner import RunOptions, RunResult, run_recipe
from executive.tools.sweep_fork import run_forked
from world.state import HOT_C


@dataclass
class SweepCase:
    recipe: str
    trigger: AbortTrigger
    verdict: str = ""  # "safe", "violations", or a failure: "exception", "hang", ...
    detail: str = ""
    seconds: float = 0.0

    @property
    def passed(self) -> bool:
        return self.verdict in ("safe", "violations", "drop-reported", "resumed-same")


@dataclass
class SweepResult:
    cases: list[SweepCase] = field(default_factory=list)

    def counts(self) -> Counter[str]:
        return Counter(c.verdict for c in self.cases)

    @property
    def failures(self) -> list[SweepCase]:
        return [c for c in self.cases if not c.passed]


def _options(max_ticks: int) -> RunOptions:
    # First plans only: the sweep judges where every abort ends, not what it costs,
    # and the cost-aware improvement would double the time of each of its runs.
    return RunOptions(echo=None, keyboard=False, signals=False, max_ticks=max_ticks,
                      improve_s=0.0)


FORK_DEFAULT = hasattr(os, "fork")  # the every-tick cases forked from one run (Linux, macOS)
PAUSE_FOR_S = 1.0  # how long each sweep pause holds before its scripted resume


def end_state(report: dict) -> tuple[dict, dict]:
    """Where every item ended and what each hand holds: what a resumed run must match."""
    final = report["final_state"]
    return ({n: s["at"] for n, s in final["items"].items()},
            {h: final["robot"][h] for h in ("left", "right")})


def plan_cases(recipe: Recipe, every: int, max_ticks: int = 8000,
               phases: bool = True, drops: bool = True,
               distinct_phases: bool = False, pauses: bool = False, alternate: bool = False
               ) -> tuple[list[AbortTrigger], tuple[dict, dict]]:
    """Triggers to try: every k-th tick of an undisturbed run, and each phase entry
    (of every step; with `distinct_phases`, the first entry of each phase name only,
    the sampled sweep CI runs); with `pauses`, a pause at each phase entry. Also the
    undisturbed run's end state."""
    reference = run_recipe(dataclasses.replace(recipe, abort=None, more_aborts=(),
                                               pauses=()), _options(max_ticks))
    total = reference.report["ticks"]
    triggers = [AbortTrigger(at_tick=t) for t in range(1, total + 1, max(1, every))]
    triggers += phase_cases(reference.report, phases, drops, distinct_phases, pauses,
                            alternate)
    return triggers, end_state(reference.report)


def phase_cases(reference: dict, phases: bool = True, drops: bool = True,
                distinct_phases: bool = False, pauses: bool = False,
                alternate: bool = False) -> list[AbortTrigger]:
    """The triggers at the phase entries of an undisturbed run's report (see plan_cases).
    `alternate`: each entry is aborted or dropped, in turn, not both (half the runs:
    the sampled sweep of the test suite)."""
    triggers: list[AbortTrigger] = []
    if not phases:
        return triggers
    seen: set[tuple[int, str] | str] = set()
    for _tick, step, phase in reference["phases"]:
        key = phase if distinct_phases else (step, phase)
        if step is None or key in seen:
            continue
        seen.add(key)
        drop_only = alternate and drops and len(seen) % 2 == 0
        if not drop_only:
            triggers.append(AbortTrigger(in_step=step, phase=phase))
        if drops and (drop_only or not alternate):
            triggers.append(AbortTrigger(kind="drop", in_step=step, phase=phase))
        if pauses:
            triggers.append(AbortTrigger(kind="pause", in_step=step, phase=phase,
                                         for_s=PAUSE_FOR_S))
    return triggers


def judge(report: dict, code: int, kind: str,
          expected: tuple[dict, dict] | None = None) -> tuple[str, str]:
    final = report["final_state"]
    on_floor = [n for n, s in final["items"].items() if s["at"] is None and not s.get("held_by")]
    held = [h for h in (final["robot"]["left"], final["robot"]["right"]) if h]
    if report["outcome"] == "failed" and "tick limit" in " ".join(report["log"][-3:]):
        return "hang", f"tick limit after {report['ticks']} ticks"
    if kind == "pause":
        if report["outcome"] != "completed":
            return "pause-not-completed", f"outcome {report['outcome']}"
        got = end_state(report)
        if expected is not None and got != expected:
            moved = sorted(n for n, at in got[0].items() if expected[0].get(n) != at)
            return "pause-differs", f"items {moved}, hands {got[1]} vs {expected[1]}"
        return "resumed-same", ""
    if on_floor:
        return "item-on-floor", ", ".join(on_floor)
    if final.get("penetrations"):
        return "penetration", "; ".join(final["penetrations"])
    fixtures = final["fixtures"]
    hot = [n for n, s in final["items"].items() if s.get("temperature", 0.0) > HOT_C
           and s["at"] in fixtures and fixtures[s["at"]]["open"] is False
           and fixtures[s["at"]]["on"] is None]  # shut in a cupboard, a fridge, a drawer
    if hot:
        return "hot-in-cupboard", ", ".join(hot)
    if kind == "drop":
        expected = 0 if report["safe"] else 1
        ok = report["outcome"] == "dropped" and code == expected and report["plan"] in ([], None)
        return ("drop-reported", "") if ok else ("bad-drop", f"exit {code}, {report['outcome']}")
    if report["outcome"] != "aborted":
        return "not-aborted", f"outcome {report['outcome']}"
    if held:
        return "still-holding", ", ".join(held)
    if report["safe"] and code == 0:
        return "safe", ""
    if not report["safe"] and code == 1 and report["violations"]:
        return "violations", "; ".join(report["violations"])
    return "bad-exit", f"exit {code}, safe {report['safe']}"


def run_case(recipe: Recipe, trigger: AbortTrigger, max_ticks: int = 8000,
             expected: tuple[dict, dict] | None = None) -> SweepCase:
    """One run of the sweep, in a fresh simulation; never raises."""
    case = SweepCase(recipe.name, trigger)
    t0 = time.perf_counter()
    try:
        if trigger.kind == "pause":
            scripted = dataclasses.replace(recipe, abort=None, more_aborts=(), pauses=(trigger,))
        else:
            scripted = dataclasses.replace(recipe, abort=trigger, more_aborts=(), pauses=())
        run = run_recipe(scripted, _options(max_ticks))
        case.verdict, case.detail = judge(run.report, run.exit_code, trigger.kind, expected)
    except Exception as err:  # counting exceptions is the point
        case.verdict = "exception"
        case.detail = "".join(traceback.format_exception_only(err)).strip()
    case.seconds = time.perf_counter() - t0
    return case


Job = tuple[Recipe, AbortTrigger, int, tuple[dict, dict]]


def _run_case_job(job: Job) -> SweepCase:
    return run_case(*job)


def sweep(recipes: Iterable[Recipe], every: int, phases: bool = True, drops: bool = True,
          max_ticks: int = 8000, progress: Callable[[str], None] | None = None,
          distinct_phases: bool = False, jobs: int = 1, pauses: bool = False,
          fork: bool = FORK_DEFAULT, alternate: bool = False) -> SweepResult:
    """Run the cases; with `jobs` > 1 in that many worker processes (each run owns
    its own simulation and planner, so they are independent). With `fork` (where
    the OS has it), the every-tick cases are forked from one run of each recipe
    (executive/tools/sweep_fork.py) instead of each replaying its ticks; the
    phase-entry cases always run fresh."""
    result = SweepResult()
    work: list[Job] = []
    total: list[int] = []  # the number of cases, once known (forked ones come first)

    def report(case: SweepCase) -> None:
        result.cases.append(case)
        if progress is not None:
            of = f"/{total[0]}" if total else ""
            progress(f"{case.recipe} {len(result.cases)}{of} "
                     f"{case.trigger.describe()}: {case.verdict} {case.detail}".rstrip())

    for recipe in recipes:
        if fork:
            reference = _forked_ticks(recipe, every, max_ticks, max(1, jobs), report)
            triggers = phase_cases(reference.report, phases, drops, distinct_phases, pauses,
                                   alternate)
            expected = end_state(reference.report)
        else:
            triggers, expected = plan_cases(recipe, every, max_ticks, phases, drops,
                                            distinct_phases, pauses, alternate)
        work += [(recipe, trigger, max_ticks, expected) for trigger in triggers]
    total.append(len(result.cases) + len(work))

    if jobs <= 1:
        for job in work:
            report(_run_case_job(job))
        return result
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(jobs) as pool:
        for case in pool.imap(_run_case_job, work, chunksize=4):
            report(case)
    return result


def _forked_ticks(recipe: Recipe, every: int, max_ticks: int, jobs: int,
                  report: Callable[[SweepCase], None]) -> RunResult:
    """The every-k-th-tick abort cases of `recipe`, forked from its one undisturbed run
    (which is returned)."""
    step = max(1, every)

    def judge_case(run: RunResult | None, error: str) -> dict[str, str]:
        if run is None:
            return {"verdict": "exception", "detail": error}
        verdict, detail = judge(run.report, run.exit_code, "abort")
        return {"verdict": verdict, "detail": detail}

    def on_case(tick: int, out: dict) -> None:
        report(SweepCase(recipe.name, AbortTrigger(at_tick=tick), out["verdict"],
                         out.get("detail", ""), out.get("seconds", 0.0)))

    return run_forked(recipe, lambda tick: (tick - 1) % step == 0, _options(max_ticks), jobs,
                      judge_case, on_case)
