"""Aborts during the cleanup, drops, and an abort after the recipe completed
(README, "Abort rules"), in the real simulation with the real planner."""

from __future__ import annotations

from pathlib import Path

from conftest import assert_plan_valid, assert_valid_report
from scenario_helpers import recipe, run_quietly

from behaviours.interruptions import RequestKind, RequestSource, StopRequest
from executive.inputs.recipe import AbortTrigger, load_recipe
from executive.requests.abort_sources import AbortQueue


class FollowUp(AbortQueue):
    """An abort source for tests: `delay` drains (ticks) after the first request
    was delivered, it delivers one more request of `kind`."""

    def __init__(self, delay: int, kind: str = "abort") -> None:
        super().__init__()
        self.delay, self.kind = delay, kind
        self.countdown: int | None = None

    def drain(self) -> list[StopRequest]:
        requests = super().drain()
        if self.countdown is not None:
            self.countdown -= 1
            if self.countdown == 0:
                requests.append(StopRequest(RequestKind(self.kind), RequestSource.KEYBOARD))
        elif requests:
            self.countdown = self.delay
        return requests


def test_second_abort_within_the_window_escalates_to_the_safe_stop() -> None:
    result = run_quietly(recipe("paper_cut_onion"), inbox=FollowUp(delay=2))
    report = result.report
    assert_valid_report(report)
    assert report["escalated_to_safe_stop"] is True
    assert report["plan_source"] == "safe-stop"
    # the safe stop: walk somewhere the knife may go, put it down; nothing else to do
    assert [name for name, _ in report["plan"] if name != "navigate"] == ["put-right"]
    final = report["final_state"]
    assert final["robot"]["left"] is None and final["robot"]["right"] is None
    assert all(f["open"] in (False, None) and f["on"] in (False, None)
               for f in final["fixtures"].values())
    # the safe stop does not finish the job: the onion is still out, and the report says so
    assert report["safe"] is False and result.exit_code == 1
    assert "onion: perishable not in fridge" in report["violations"]


def test_later_abort_during_the_cleanup_replans_from_the_current_state() -> None:
    result = run_quietly(recipe("paper_cut_onion"), inbox=FollowUp(delay=120))
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert len(report["nested_requests"]) == 1 and not report["escalated_to_safe_stop"]
    assert report["cleanup_attempts"] >= 2
    assert {"onion", "cookingKnife"} <= set(report["scope"])  # the union of the scopes
    assert report["safe"] is True and result.exit_code == 0
    assert report["final_state"]["items"]["onion"]["at"] == "fridge"


def test_drop_during_the_cleanup_stops_it() -> None:
    result = run_quietly(recipe("paper_cut_onion"), inbox=FollowUp(delay=60, kind="drop"))
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "dropped"
    assert "cleanup stopped by the drop" in "\n".join(report["log"])
    assert report["final_state"]["items"]["onion"]["at"] == "kitchenCounter"  # not finished
    assert report["safe"] is False and result.exit_code == 1


def test_abort_after_the_recipe_completed_cleans_up_what_it_left() -> None:
    # a cut ends with the knife still held: an abort right after it puts it away
    result = run_quietly(recipe("paper_cut_onion", AbortTrigger(after_step=1)))
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert report["steps"][0]["status"] == "completed"
    assert report["outcome"] == "aborted" and report["abort"]["during_step"] is None
    assert report["final_state"]["robot"]["right"] is None
    assert report["safe"] is True and result.exit_code == 0


def test_recipe_abort_may_list_several_triggers(tmp_path: Path) -> None:
    path = tmp_path / "r.yaml"
    path.write_text("steps:\n  - cut: {object: onion, with: cookingKnife}\n"
                    "abort:\n  - {in_step: 1, phase: carry}\n  - {at_tick: 400, kind: drop}\n")
    loaded = load_recipe(path)
    assert loaded.triggers == (AbortTrigger(in_step=1, phase="carry"),
                               AbortTrigger(kind="drop", at_tick=400))
