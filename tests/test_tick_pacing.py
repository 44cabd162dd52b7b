"""The tick loop's pacing while a cleanup is planned (executive/runner.py): it
leaves the planner more of the interpreter while the robot stands waiting for
its first plan, and goes back to its usual share once the plan is in hand
(real pybullet, real Fast Downward)."""

from __future__ import annotations

from pathlib import Path

from executive.inputs.recipe import load_recipe
from executive.runner import RunOptions, run_recipe

ROOT = Path(__file__).resolve().parent.parent


def test_the_robot_awaits_its_plan_from_the_abort_until_the_plan_is_in_hand() -> None:
    seen: list[tuple[bool, bool, bool]] = []  # (aborted, plan in hand, awaiting), per tick

    def before_tick(ctx, root) -> None:
        seen.append((ctx.requests.landed is not None, "abort_to_plan" in ctx.timings_ms,
                     ctx.awaiting_plan))

    result = run_recipe(load_recipe(ROOT / "recipes" / "paper_cut_onion.yaml"),
                        RunOptions(echo=None, keyboard=False, signals=False,
                                   plan_ahead=False, before_tick=before_tick))
    assert result.report["safe"] is True
    assert not any(awaiting for aborted, _, awaiting in seen if not aborted)
    waited = [awaiting for aborted, in_hand, awaiting in seen if aborted and not in_hand]
    assert waited and any(waited), "the abort's planning spans a tick"
    assert not any(awaiting for _, in_hand, awaiting in seen if in_hand)


def test_a_run_switches_threads_sooner_and_gives_the_interval_back() -> None:
    """The planner thread comes back from the worker's pipe many times a batch; a
    run lets it take the interpreter back within RUN_SWITCH_INTERVAL_S, not
    Python's 5 ms, and restores the caller's interval when it ends."""
    import sys

    from executive.runner import RUN_SWITCH_INTERVAL_S

    during: list[float] = []
    before = sys.getswitchinterval()
    result = run_recipe(load_recipe(ROOT / "recipes" / "paper_fetch_bowl.yaml"),
                        RunOptions(echo=None, keyboard=False, signals=False, plan_ahead=False,
                                   before_tick=lambda ctx, root: during.append(
                                       sys.getswitchinterval())))
    assert result.report["safe"] is True
    assert during and set(during) == {RUN_SWITCH_INTERVAL_S} != {before}
    assert sys.getswitchinterval() == before
