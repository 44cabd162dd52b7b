"""Plans made ahead (planning/forecast.py): while the recipe runs, the cleanup
of the state it is in, and of the state its running skill will leave, is
planned on the planner's core; an abort that lands in one of them takes that
plan, which is the plan it would have made (real pybullet, real Fast Downward)."""

from __future__ import annotations

from pathlib import Path

from executive.inputs.recipe import load_recipe
from executive.runner import RunOptions, run_recipe
from planning.forecast import Forecast
from planning.planner import PLANNED_AHEAD

ROOT = Path(__file__).resolve().parent.parent
FETCH = load_recipe(ROOT / "recipes" / "paper_fetch_bowl.yaml")


def _options(**kw) -> RunOptions:
    return RunOptions(echo=None, keyboard=False, signals=False, **kw)


def test_the_abort_takes_the_plan_made_for_the_state_the_grasp_was_going_to_leave() -> None:
    # The paper's abort lands as the bowl is lifted: that state arises one tick before
    # the abort, too late to plan it then; it was planned from the grasp's expected
    # outcome (world/outcomes.py) when the grasp began, 120 ticks earlier.
    known_in_grasp: set[str] = set()

    def before_tick(ctx, root) -> None:
        if ctx.phase_log and ctx.phase_log[-1][2] == "grasp" and ctx.requests.landed is None:
            ctx.planner.forecast.wait_idle()
            known_in_grasp.clear()
            known_in_grasp.update(ctx.planner.forecast.planned())

    ahead = run_recipe(FETCH, _options(before_tick=before_tick)).report
    assert PLANNED_AHEAD in ahead["planning_notes"]
    assert "holding-right mediumbowl3" in ahead["problem_pddl"]
    assert ahead["problem_pddl"] in known_in_grasp  # planned while the bowl was still down
    fresh = run_recipe(FETCH, _options(plan_ahead=False)).report
    assert PLANNED_AHEAD not in fresh["planning_notes"]
    assert fresh["problem_pddl"] == ahead["problem_pddl"]
    assert (fresh["plan"], fresh["plan_cost"]) == (ahead["plan"], ahead["plan_cost"])
    assert ahead["safe"] is True

    def ends(report: dict) -> dict:
        return {n: s["at"] for n, s in report["final_state"]["items"].items()}
    assert ends(ahead) == ends(fresh)


def test_a_state_already_planned_is_not_planned_again_and_take_leaves_nothing_running() -> None:
    from planning.cleanup import plan_cleanup
    from planning.problem import problem_from_pddl

    paper = problem_from_pddl((ROOT / "tests" / "fixtures" / "paper_fetch_bowl.pddl")
                              .read_text())
    calls: list[str] = []
    forecast = Forecast()

    def plan(problem, cancelled):
        calls.append(problem.text)
        return plan_cleanup(problem, deadline_s=10.0, improve_s=0.0, cancelled=cancelled)

    forecast.ahead([lambda: paper, lambda: paper], plan)  # (twice in one hand-over: once)
    forecast.wait_idle()
    assert forecast.planned() == {paper.text} and calls == [paper.text]
    forecast.ahead([lambda: paper], plan)  # the same state again: not planned again
    forecast.wait_idle()
    assert calls == [paper.text]
    assert forecast.take(paper.text.replace("mediumbowl3", "bowl")) is None  # a miss
    made = forecast.take(paper.text)
    assert made is not None and made.solved and forecast.used == 1
    assert [a.name for a in made.actions] == ["put-right"]


def test_an_unpaced_loop_does_not_spin_while_the_cleanup_is_planned_ahead() -> None:
    # Spinning, the tick loop kept the interpreter from the planner's threads: the plan
    # made ahead for a phase was not ready when the phase ended (executive/runner.py).
    import itertools
    import time

    from executive.runner import AHEAD_FLOOR_S

    ticks: list[tuple[float, bool]] = []

    def before_tick(ctx, root) -> None:
        ticks.append((time.perf_counter(), ctx.planner.forecast.busy
                      and not ctx.background_busy))

    report = run_recipe(load_recipe(ROOT / "recipes" / "paper_cut_onion.yaml"),
                        _options(before_tick=before_tick)).report
    assert report["safe"] is True
    # a tick lasts at least the floor when the forecast was busy as it ended: it was when
    # the next tick began busy too (only a tick hands a state over; it ends by itself)
    spans = [b[0] - a[0] for a, b in itertools.pairwise(ticks) if a[1] and b[1]]
    assert len(spans) > 10
    # A cleanup that finishes within a tick (its plan was made ahead) wakes the loop
    # at once, so that the tree sees it: at most that tick and the next are short.
    # A spinning loop gave every span short (~0.1 ms).
    assert sorted(spans)[2] >= AHEAD_FLOOR_S * 0.95, sorted(spans)[:5]
