"""The planner fails: it crashes, hangs past its deadline, or finds no plan;
signals arrive while it plans. Each ends in a defined, reported state, and
the robot is never left holding the knife."""

from __future__ import annotations

import json
import signal
from pathlib import Path

from conftest import assert_plan_valid, assert_valid_report
from proc_helpers import Proc
from scenario_helpers import recipe, run_quietly
from test_planning_cleanup import _fake_driver

from executive.inputs.recipe import parse_recipe
from planning.cleanup import UNIT_FF, PlannerConfig


def test_crashing_planner_hands_over_to_the_second_configuration(tmp_path: Path) -> None:
    crash = PlannerConfig("crash", driver=_fake_driver(tmp_path, "crash", "sys.exit(35)"))
    result = run_quietly(recipe("paper_cut_onion"), planner_configs=(crash, UNIT_FF))
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert report["planner_config"] == "unit-ff"
    assert [a.split(":")[0] for a in report["planner_attempts"]][:1] == ["crash"]
    assert any("CRASHED" in a for a in report["planner_attempts"])
    assert report["safe"] is True and result.exit_code == 0


def test_hanging_and_crashing_planners_end_in_the_safe_stop(tmp_path: Path) -> None:
    hang = PlannerConfig("hang", driver=_fake_driver(tmp_path, "hang", "time.sleep(60)"))
    crash = PlannerConfig("crash", driver=_fake_driver(tmp_path, "crash", "sys.exit(35)"))
    result = run_quietly(recipe("paper_cut_onion"), planner_configs=(hang, crash),
                         planner_timeout=1.0)
    report = result.report
    assert_valid_report(report)
    assert report["plan_source"] == "safe-stop"
    assert any("TIMEOUT" in a for a in report["planner_attempts"])
    final = report["final_state"]
    assert final["robot"]["left"] is None and final["robot"]["right"] is None  # knife down
    assert all(f["open"] in (False, None) for f in final["fixtures"].values())
    assert report["safe"] is False and result.exit_code == 1  # the onion is still out
    assert "onion: perishable not in fridge" in report["violations"]
    assert report["timings_ms"]["abort_to_plan"] < 5000  # bounded by --planner-timeout


def test_no_plan_exists_the_safe_stop_reports_what_is_left(tmp_path: Path) -> None:
    # no fridge and no counter: nowhere a perishable may go, so no cleanup exists
    scene = {"name": "no-fridge",
             "fixtures": [{"name": "kitchen_cabinet", "kind": "KitchenCabinet", "opens": True},
                          {"name": "oven", "kind": "Oven", "opens": True, "switchable": True}],
             "items": [{"name": "onion", "kind": "Onion", "at": "kitchen_cabinet"}],
             "robot": {"at": "kitchen_cabinet"}}
    r = parse_recipe({"name": "no-fridge", "scene": scene,
                      "steps": [{"pick": {"object": "onion"}}],
                      "abort": {"after_step": 1}}, "inline", tmp_path)
    result = run_quietly(r)
    report = result.report
    assert_valid_report(report)
    assert report["plan_source"] == "safe-stop"
    assert [a.split(":")[1].split()[0] for a in report["planner_attempts"]] == [
        "UNSOLVABLE", "UNSOLVABLE"], report["planner_attempts"]
    final = report["final_state"]
    assert all(f["open"] in (False, None) for f in final["fixtures"].values())
    assert result.exit_code == 1
    assert "onion: perishable not in fridge" in report["violations"]


def test_sigterm_while_planning_stops_with_a_report(tmp_path: Path) -> None:
    # a planner that takes its time, so that the signal surely lands while it works
    # (the real one plans this scene in ~50 ms, faster than the test can react)
    slow = _fake_driver(tmp_path, "slow", "time.sleep(8)")
    report_path = tmp_path / "report.json"
    proc = Proc(["run", "recipes/paper_cut_onion.yaml", "--quiet", "--improve", "4",
                 "--report", str(report_path)], env={"KITCHEN_FD_DRIVER": str(slow)})
    try:
        proc.wait_for(r"planning cleanup \(attempt 1\)")
        proc.send_signal(signal.SIGTERM)
        out = proc.finish(timeout=60)
    finally:
        proc.kill()
    assert "stopped at once" in out
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    assert report["plan"] is None  # stopped before the plan came
    assert proc.returncode == 1 and report["safe"] is False


def test_ctrl_c_while_planning_escalates_to_the_safe_stop(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    proc = Proc(["run", "recipes/paper_cut_onion.yaml", "--quiet", "--improve", "4",
                 "--report", str(report_path)])
    try:
        proc.wait_for(r"planning cleanup \(attempt 1\)")
        proc.send_signal(signal.SIGINT)  # a second abort, right after the scripted one
        out = proc.finish(timeout=60)
    finally:
        proc.kill()
    assert "escalating to the safe stop" in out
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    assert report["escalated_to_safe_stop"] is True and report["plan_source"] == "safe-stop"
    assert report["final_state"]["robot"]["right"] is None


def test_the_driver_named_by_the_environment_is_used(tmp_path: Path, monkeypatch) -> None:
    from planning.domain import DOMAIN_PATH, PROBLEMS_DIR
    from planning.fast_downward import DRIVER_ENV, PlanStatus, plan

    monkeypatch.setenv(DRIVER_ENV, str(_fake_driver(tmp_path, "crash", "sys.exit(35)")))
    text = (PROBLEMS_DIR / "paper_cut_onion.pddl").read_text()
    result = plan(DOMAIN_PATH, text, 10)
    assert result.status is PlanStatus.CRASHED and result.via == "driver"
