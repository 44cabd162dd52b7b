"""The sampled abort-everywhere sweep (CI): every bundled recipe, aborted at
every k-th tick (cases forked from one run of the recipe) and at the first
entry of each of its phases, and dropped there too (each in a fresh
simulation). `python -m executive sweep` runs the
full one (every tick, every phase of every step)."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import pytest

from executive.inputs.recipe import AbortTrigger, load_recipe
from executive.runner import RunOptions, run_recipe
from executive.tools.sweep import PAUSE_FOR_S, end_state, judge, plan_cases, run_case, sweep
from executive.tools.sweep_fork import run_forked
from planning import worker as planning_worker

ROOT = Path(__file__).resolve().parent.parent
EVERY = 300


def test_sampled_sweep_over_every_bundled_recipe(capsys: pytest.CaptureFixture[str]) -> None:
    recipes = [load_recipe(p) for p in sorted((ROOT / "recipes").glob("*.yaml"))]
    result = sweep(recipes, every=EVERY, distinct_phases=True, jobs=2, alternate=True)
    with capsys.disabled():
        print(f"\nsampled sweep (every {EVERY} ticks, each phase once per recipe, aborted "
              f"or dropped in turn; 2 processes): {dict(result.counts())}")
    assert len({c.recipe for c in result.cases}) == len(recipes)
    kinds = {c.trigger.kind for c in result.cases if c.trigger.phase is not None}
    assert kinds == {"abort", "drop"}
    assert len(result.cases) > 40
    assert not result.failures, [(c.recipe, c.trigger.describe(), c.verdict, c.detail)
                                 for c in result.failures]


def _report(**overrides) -> dict:
    report = {"outcome": "aborted", "safe": True, "violations": [], "plan": [], "log": [],
              "ticks": 10,
              "final_state": {"robot": {"left": None, "right": None},
                              "items": {"onion": {"at": "fridge"}}, "fixtures": {}}}
    report.update(overrides)
    return report


@pytest.mark.parametrize(("report", "code", "kind", "verdict"), [
    (_report(), 0, "abort", "safe"),
    (_report(safe=False, violations=["onion: perishable not in fridge"]), 1, "abort",
     "violations"),
    (_report(final_state={"robot": {"left": "cooking_knife", "right": None},
                          "items": {}, "fixtures": {}}), 0, "abort", "still-holding"),
    (_report(final_state={"robot": {"left": None, "right": None},
                          "items": {"onion": {"at": None, "held_by": None}}, "fixtures": {}}),
     0, "abort", "item-on-floor"),
    (_report(outcome="completed"), 0, "abort", "not-aborted"),
    (_report(safe=False, violations=[]), 0, "abort", "bad-exit"),
    (_report(outcome="dropped", safe=False, violations=["x"]), 1, "drop", "drop-reported"),
    (_report(outcome="dropped", plan=[["close", ["fridge"]]]), 0, "drop", "bad-drop"),
    (_report(outcome="failed", log=["tick limit 8000 reached: stopping"]), 1, "abort", "hang"),
])
def test_sweep_verdicts(report: dict, code: int, kind: str, verdict: str) -> None:
    assert judge(report, code, kind)[0] == verdict


def test_the_pause_sweep_pauses_at_every_phase_and_judges_a_resumed_run() -> None:
    # every phase's pause-and-resume run itself is in tests/test_pause_resume.py
    fetch = load_recipe(ROOT / "recipes" / "paper_fetch_bowl.yaml")
    triggers, expected = plan_cases(fetch, every=10**6, drops=False, distinct_phases=True,
                                    pauses=True)
    pauses = [t for t in triggers if t.kind == "pause"]
    assert {t.phase for t in pauses} == {"approach", "open", "grasp", "close", "carry", "place"}
    assert all(t.for_s == PAUSE_FOR_S for t in pauses)
    case = run_case(fetch, next(t for t in pauses if t.phase == "carry"), expected=expected)
    assert case.passed and case.verdict == "resumed-same", case.detail


@pytest.mark.parametrize(("report", "verdict"), [
    (_report(outcome="completed"), "resumed-same"),
    (_report(outcome="aborted"), "pause-not-completed"),
    (_report(outcome="completed", final_state={"robot": {"left": None, "right": None},
                                               "items": {"onion": {"at": "kitchen_counter"}},
                                               "fixtures": {}}), "pause-differs"),
])
def test_pause_verdicts(report: dict, verdict: str) -> None:
    expected = ({"onion": "fridge"}, {"left": None, "right": None})
    assert judge(report, 0, "pause", expected)[0] == verdict


def test_a_forked_tick_case_ends_as_the_same_abort_in_a_fresh_run_does() -> None:
    # The full sweep forks its every-tick cases from one run (sweep_fork); a fork must
    # hold the kitchen a fresh run holds at that tick: same plan, same end.
    fetch = load_recipe(ROOT / "recipes" / "paper_fetch_bowl.yaml")
    ticks = (150, 195)  # holding the bowl at the cabinet; carrying it
    forked: dict[int, dict] = {}

    def judge_case(run, error):
        assert run is not None, error
        return {"plan": run.report["plan"], "end": list(end_state(run.report)),
                "own_worker": planning_worker.default_worker().restarts > 0,
                "outcome": run.report["outcome"], "abort_tick":
                (run.report["abort"] or {}).get("requested_tick")}

    reference = run_forked(fetch, lambda t: t in ticks, RunOptions(
        echo=None, keyboard=False, signals=False, improve_s=0.0), 2, judge_case,
        lambda tick, out: forked.setdefault(tick, out))
    assert reference.report["outcome"] == "completed"  # the parent ran on undisturbed
    assert sorted(forked) == list(ticks)
    for tick in ticks:
        fresh = run_recipe(dataclasses.replace(fetch, abort=AbortTrigger(at_tick=tick)),
                           RunOptions(echo=None, keyboard=False, signals=False, improve_s=0.0))
        assert forked[tick]["outcome"] == "aborted"
        assert not forked[tick]["own_worker"]  # it planned on the pool's warm worker
        assert forked[tick]["abort_tick"] == fresh.report["abort"]["requested_tick"] == tick
        assert forked[tick]["plan"] == fresh.report["plan"] == [
            ["put-right", ["mediumBowl3", "kitchenCabinet"]]]
        assert forked[tick]["end"] == [*end_state(fresh.report)]


def test_a_forked_case_that_raises_or_hangs_is_counted_not_lost() -> None:
    fetch = load_recipe(ROOT / "recipes" / "paper_fetch_bowl.yaml")
    got: dict[int, dict] = {}

    def judge_case(run, error):
        if run.report["abort"]["requested_tick"] == 30:
            raise RuntimeError("judge broke")
        time.sleep(30)  # the other one hangs
        return {"verdict": "safe"}

    run_forked(fetch, lambda t: t in (30, 31), RunOptions(
        echo=None, keyboard=False, signals=False, improve_s=0.0, max_ticks=400), 2,
        judge_case, lambda tick, out: got.setdefault(tick, out), case_timeout_s=3.0)
    assert got[30]["verdict"] == "exception" and "judge broke" in got[30]["detail"]
    assert got[31]["verdict"] == "hang"


def test_the_salad_case_the_every_tick_sweep_found_now_passes() -> None:
    # Aborted as the fridge door began to open (tick 1266), the ajar door is opened
    # fully before the bowl goes in; it used to end with the bowl in hand. (The
    # mid-cut case, tick 749, is in tests/test_capacity_geometry.py.)
    salad = load_recipe(ROOT / "recipes" / "onion_salad.yaml")
    got: dict[int, tuple[str, str]] = {}

    def judge_case(run, error):
        assert run is not None, error
        verdict, detail = judge(run.report, run.exit_code, "abort")
        return {"verdict": verdict, "detail": detail}

    run_forked(salad, lambda t: t == 1266, RunOptions(
        echo=None, keyboard=False, signals=False, improve_s=0.0), 2, judge_case,
        lambda tick, out: got.setdefault(tick, (out["verdict"], out["detail"])))
    assert got[1266] == ("safe", "")
