"""Pause and resume in the real simulation: a pause holds the robot still with its
progress kept, a resume goes on from there, and the recipe ends as it would have
without the pause; an abort during a pause cleans up from where it stands; a pause
that lasts too long becomes an abort; every stop is confirmed by the world."""

from __future__ import annotations

import dataclasses
import json
import os
import pty
import subprocess
import time
from pathlib import Path

import pytest
from conftest import assert_plan_valid, assert_valid_report
from proc_helpers import PY, Proc
from scenario_helpers import recipe, run_quietly

from behaviours.interruptions import RequestKind, RequestSource, StopRequest
from behaviours.lifecycle import REST_TICKS
from behaviours.phases import PHASES_BY_VERB
from executive.inputs.recipe import AbortTrigger, Recipe, parse_recipe
from executive.requests.abort_sources import AbortQueue
from executive.runner import RunResult
from executive.tools.client import send_command

ROOT = Path(__file__).resolve().parent.parent
PAUSE_STATES = ["requested", "stopping", "stopped", "paused", "resuming", "running"]


def _paused(name: str, *pauses: AbortTrigger) -> Recipe:
    return dataclasses.replace(recipe(name, abort=None), more_aborts=(), pauses=pauses)


def _end_state(result: RunResult) -> tuple[dict[str, str | None], dict[str, str | None]]:
    final = result.report["final_state"]
    return ({n: s["at"] for n, s in final["items"].items()},
            {h: final["robot"][h] for h in ("left", "right")})


def _states(result: RunResult, request: str) -> list[str]:
    return [t["state"] for t in result.report["lifecycle"] if t["request"] == request]


@pytest.fixture(scope="module")
def uninterrupted() -> dict[str, RunResult]:
    return {name: run_quietly(recipe(name, abort=None))
            for name in ("paper_fetch_bowl", "paper_cut_onion")}


PHASE_CASES = [(name, phase) for name, verb in (("paper_fetch_bowl", "fetch"),
                                               ("paper_cut_onion", "cut"))
               for phase in dict.fromkeys(PHASES_BY_VERB[verb])]


@pytest.mark.parametrize(("name", "phase"), PHASE_CASES)
def test_a_pause_in_any_phase_then_a_resume_ends_as_if_never_paused(
        name: str, phase: str, uninterrupted: dict[str, RunResult]) -> None:
    result = run_quietly(_paused(name, AbortTrigger(kind="pause", in_step=1, phase=phase,
                                                    for_s=1.0)))
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "completed", report["log"]
    assert report["reason"]["code"] == "completed"
    assert _end_state(result) == _end_state(uninterrupted[name])
    assert _states(result, "pause") == PAUSE_STATES
    [pause] = report["pauses"]
    assert pause["resumed_by"] == "script" and pause["resumed_tick"] > pause["requested_tick"]
    # the robot really held still: no phase began while it was paused
    held = [p for p in report["phases"]
            if pause["requested_tick"] < p[0] < pause["resumed_tick"]]
    assert held == []


def test_pause_resume_pause_resume() -> None:
    result = run_quietly(_paused(
        "paper_fetch_bowl",
        AbortTrigger(kind="pause", in_step=1, phase="approach", for_s=0.5),
        AbortTrigger(kind="pause", in_step=1, phase="carry", for_s=0.5)))
    report = result.report
    assert report["outcome"] == "completed", report["log"]
    assert [p["resumed_by"] for p in report["pauses"]] == ["script", "script"]
    assert _states(result, "pause") == PAUSE_STATES * 2
    assert report["final_state"]["items"]["mediumBowl3"]["at"] == "kitchenCounter"


class AbortWhilePaused(AbortQueue):
    """Delivers an abort `delay` drains after a pause request went through."""

    def __init__(self, delay: int) -> None:
        super().__init__()
        self.delay = delay
        self.countdown: int | None = None

    def drain(self) -> list[StopRequest]:
        requests = super().drain()
        if self.countdown is not None:
            self.countdown -= 1
            if self.countdown == 0:
                requests.append(StopRequest(RequestKind.ABORT, RequestSource.SOCKET))
        elif any(r.kind is RequestKind.PAUSE for r in requests):
            self.countdown = self.delay
        return requests


def test_an_abort_during_a_pause_cleans_up_from_where_the_robot_stands() -> None:
    r = _paused("paper_cut_onion", AbortTrigger(kind="pause", in_step=1, phase="carry"))
    result = run_quietly(r, inbox=AbortWhilePaused(delay=20))
    report = result.report
    assert_valid_report(report)
    assert_plan_valid(report)
    assert report["outcome"] == "aborted" and report["safe"], report["log"]
    assert report["reason"]["code"] == "abort_requested"
    [pause] = report["pauses"]
    assert report["abort"]["requested_tick"] == pause["resumed_tick"] > pause["requested_tick"]
    assert pause["resumed_by"] == "socket"
    assert _states(result, "abort") == ["requested", "stopping", "stopped", "planning",
                                        "cleaning", "verified"]
    # the knife was in hand when it paused: the cleanup started from there
    assert report["plan"][0][0].startswith(("put", "navigate", "open"))


def test_a_pause_longer_than_the_timeout_becomes_an_abort_with_that_reason() -> None:
    r = _paused("paper_cut_onion", AbortTrigger(kind="pause", in_step=1, phase="carry"))
    result = run_quietly(r, pause_timeout=1.0)
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "aborted" and report["safe"], report["log"]
    assert report["reason"]["code"] == "pause_timeout"
    assert "1 s" in report["reason"]["message"]
    assert report["abort"]["source"] == "pause-timeout"
    assert result.exit_code == 0


def test_the_stop_is_confirmed_by_the_robot_at_rest_not_by_the_request() -> None:
    # the paper's abort lands while the base drives the knife to the onion
    result = run_quietly(recipe("paper_cut_onion"))
    report = result.report
    moves = {t["state"]: t["tick"] for t in report["lifecycle"] if t["request"] == "abort"}
    assert moves["requested"] == moves["stopping"] == report["abort"]["requested_tick"]
    assert moves["stopped"] - moves["stopping"] >= REST_TICKS > 1
    assert moves["planning"] >= moves["stopped"]
    assert report["timings_ms"]["request_to_stopped"] > 0


def test_a_failed_step_says_which_and_why() -> None:
    data = {"name": "two-picks", "scene": "default", "steps": [
        {"pick": {"object": "cookingKnife", "hand": "right"}},
        {"pick": {"object": "onion", "hand": "right"}}]}
    result = run_quietly(parse_recipe(data, "two-picks.yaml", ROOT / "recipes"))
    report = result.report
    assert_valid_report(report)
    assert report["outcome"] == "failed" and result.exit_code == 1
    assert report["reason"]["code"] == "grasp_failed"
    assert "step 2" in report["reason"]["message"]
    assert "right hand is holding cookingKnife" in report["reason"]["message"]


# --- through the CLI, a real socket and the keyboard in a pseudo-terminal ---------------


def _client(cmd: str, to: str) -> dict:
    done = subprocess.run([PY, "-m", "executive", cmd, "--to", to], cwd=ROOT,
                          capture_output=True, text=True, timeout=30)
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def _status_until(host: str, port: int, state: str, timeout: float = 30.0) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        status = send_command(host, port, "status")
        if status.get("state") == state:
            return status
        time.sleep(0.05)
    raise AssertionError(f"status never reached {state!r}: last {status}")


def test_pause_and_resume_over_the_socket_with_the_cli_clients(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    proc = Proc(["run", "recipes/paper_fetch_bowl.yaml", "--listen", "127.0.0.1:0", "--quiet",
                 "--speed", "5", "--report", str(report_path)])
    try:
        host, port = proc.listening()
        # the recipe's own abort trigger is in the carry phase: pause before it
        proc.wait_for(r"step 1 begins")
        assert _client("pause", f"{host}:{port}")["accepted"] is True
        paused = _status_until(host, port, "paused")
        assert paused["paused"] is True and paused["request"] == "pause"
        assert set(paused["held"]) == {"left", "right"}
        tick = paused["tick"]
        time.sleep(0.5)
        still = send_command(host, port, "status")
        assert still["state"] == "paused" and still["tick"] > tick  # ticking, not moving
        assert _client("resume", f"{host}:{port}")["accepted"] is True
        out = proc.finish(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, out
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    [pause] = report["pauses"]
    assert pause["source"] == "socket" and pause["resumed_by"] == "socket"
    assert report["outcome"] == "aborted" and report["safe"]  # the recipe's own abort, later
    assert report["abort"]["requested_tick"] > pause["resumed_tick"]


def test_keyboard_p_pauses_and_r_resumes_under_a_pseudo_terminal(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    master, slave = pty.openpty()
    proc = Proc(["run", "recipes/onion_salad.yaml", "--quiet", "--speed", "10",
                 "--report", str(report_path)], stdin=slave)
    os.close(slave)
    try:
        proc.wait_for("step 1 begins")
        time.sleep(0.3)
        os.write(master, b"p")
        proc.wait_for("pause requested by keyboard")
        time.sleep(0.5)
        os.write(master, b"r")
        proc.wait_for("resume requested by keyboard")
        out = proc.finish(timeout=180)
    finally:
        proc.kill()
        os.close(master)
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    assert report["outcome"] == "completed", out
    [pause] = report["pauses"]
    assert pause["source"] == pause["resumed_by"] == "keyboard"
    assert [m["state"] for m in report["lifecycle"] if m["request"] == "pause"] == PAUSE_STATES


def test_a_pause_timeout_from_the_cli_aborts_with_its_reason(tmp_path: Path) -> None:
    recipe_path = tmp_path / "paused.yaml"
    recipe_path.write_text(
        f"name: paused\nscene: {ROOT / 'scenes' / 'yaml_kitchen.yaml'}\n"
        "steps: [{cut: {object: onion, with: cooking_knife}}]\n"
        "pause: {in_step: 1, phase: carry}\n")
    report_path = tmp_path / "report.json"
    done = subprocess.run([PY, "-m", "executive", "run", str(recipe_path), "--quiet",
                           "--pause-timeout", "0.5", "--report", str(report_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stdout + done.stderr
    report = json.loads(report_path.read_text())
    assert report["reason"]["code"] == "pause_timeout" and report["safe"]
    bad = subprocess.run([PY, "-m", "executive", "run", str(recipe_path), "--pause-timeout",
                          "-1"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--pause-timeout must be positive" in bad.stderr
