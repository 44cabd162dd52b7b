"""Aborts during the cleanup, drops, and an abort after the recipe completed
(README, "Abort rules"), in the real simulation with the real planner."""

from __future__ import annotations

from collections.abc import Callable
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


class FollowUpOnce(FollowUp):
    """FollowUp that also waits for `ready()` (a slowed planner call has begun), so
    a loaded machine's slow first batch cannot make it land too early."""

    def __init__(self, delay: int, ready: Callable[[], bool]) -> None:
        super().__init__(delay)
        self.ready = ready

    def drain(self) -> list[StopRequest]:
        if self.countdown == 1 and not self.ready():
            return AbortQueue.drain(self)  # hold the follow-up until it is ready
        return super().drain()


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


def _streamed_tidy_up(**options):
    # all ten out-of-place items in batches of two: the cleanup is streamed
    return run_quietly(recipe("tidy_up", AbortTrigger(at_tick=5)), cleanup="all",
                       batch_items=2, **options)


def test_a_batched_cleanup_starts_on_its_first_batch_and_reports_one_joined_plan() -> None:
    result = _streamed_tidy_up()
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)  # the joined plan, by VAL on the whole problem
    assert report["planner_config"] == "batches of 2" and report["cleanup_attempts"] == 1
    log = report["log"]
    first = next(i for i, line in enumerate(log) if "first batch of" in line)
    whole = next(i for i, line in enumerate(log) if line.split("] ", 1)[1].startswith("plan of"))
    assert first < whole
    timings = report["timings_ms"]
    keys = [k for k in timings if k.startswith("batch_") and k.endswith("_inserted")]
    inserted = [timings[k] for k in sorted(keys, key=lambda k: int(k.split("_")[1]))]
    assert len(inserted) >= 2 and inserted == sorted(inserted)
    assert timings["abort_to_plan"] <= inserted[0] <= timings["abort_to_first_motion"]
    assert timings["abort_to_first_motion"] < inserted[-1]  # moving before the last batch
    assert report["safe"] is True and result.exit_code == 0


def test_a_nested_abort_cancels_the_batches_still_being_planned(tmp_path: Path) -> None:
    # a fault only: the planner's second call takes 6 s once, so that the nested
    # abort (3 s after the first, past the escalation window) surely lands while
    # the later batches are being planned
    from planning.fd_paths import driver_path
    from planning.ladder import UNIT_FF, PlannerConfig

    flag = tmp_path / "slowed"
    slow = tmp_path / "slow_second_call.py"
    slow.write_text(
        "import os, pathlib, subprocess, sys, time\n"
        f"calls = pathlib.Path({str(tmp_path / 'calls')!r})\n"
        "calls.write_text(calls.read_text() + 'x' if calls.exists() else 'x')\n"
        f"flag = pathlib.Path({str(flag)!r})\n"
        "if len(calls.read_text()) == 2 and not flag.exists():\n"
        "    flag.write_text('')\n"
        "    time.sleep(6)\n"
        f"sys.exit(subprocess.call([sys.executable, {str(driver_path())!r}, *sys.argv[1:]]))\n")
    config = PlannerConfig("unit-ff", alias=None, search=UNIT_FF.search, driver=slow)
    result = _streamed_tidy_up(inbox=FollowUpOnce(delay=60, ready=flag.exists),
                               planner_configs=(config,))
    report = result.report
    assert flag.exists()
    assert len(report["nested_requests"]) == 1 and not report["escalated_to_safe_stop"]
    assert any("batches not yet planned are cancelled" in line for line in report["log"])
    assert report["cleanup_attempts"] >= 2
    assert_valid_report(report)
    assert_plan_valid(report)
    assert report["safe"] is True and result.exit_code == 0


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
