"""The CLI as a user runs it, in subprocesses: abort over the socket, from the
keyboard under a pseudo-terminal, by Ctrl-C; bad input exits 2."""

from __future__ import annotations

import json
import os
import pty
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
from conftest import assert_plan_valid, assert_valid_report
from proc_helpers import PY, ROOT, Proc

from executive.tools.client import send_command


def test_socket_abort_and_malformed_line(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    proc = Proc(["run", "recipes/onion_salad.yaml", "--listen", "127.0.0.1:0", "--quiet",
                   "--speed", "10", "--report", str(report_path)])
    try:
        host, port = proc.listening()
        proc.wait_for(r"step 1 begins")
        import socket

        with socket.create_connection((host, port), timeout=5) as conn:
            conn.sendall(b"this is not json\n")
            reply = json.loads(conn.makefile().readline())
        assert reply["ok"] is False and "error" in reply
        status = send_command(host, port, "status")
        assert status["ok"] is True and status["state"] == "running"
        client = subprocess.run([PY, "-m", "executive", "abort", "--to", f"{host}:{port}"],
                                cwd=ROOT, capture_output=True, text=True, timeout=30)
        assert client.returncode == 0, client.stdout + client.stderr
        assert json.loads(client.stdout)["ok"] is True
        out = proc.finish(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, out
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    assert report["outcome"] == "aborted" and report["abort"]["source"] == "socket"
    assert_plan_valid(report)
    assert report["safe"] is True


def _run_with_key(tmp_path: Path, recipe: str, key: bytes, after: str) -> tuple[int, str, dict]:
    report_path = tmp_path / "report.json"
    master, slave = pty.openpty()
    proc = Proc(["run", recipe, "--quiet", "--speed", "10", "--report", str(report_path)],
                  stdin=slave)
    os.close(slave)
    try:
        proc.wait_for(after)
        time.sleep(0.3)
        os.write(master, key)
        out = proc.finish(timeout=120)
    finally:
        proc.kill()
        os.close(master)
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    assert_plan_valid(report)
    return proc.returncode, out, report


def test_keyboard_a_aborts_under_a_pseudo_terminal(tmp_path: Path) -> None:
    code, out, report = _run_with_key(tmp_path, "recipes/onion_salad.yaml", b"a", "step 1 begins")
    assert code == 0, out
    assert report["abort"]["source"] == "keyboard" and report["abort"]["kind"] == "abort"
    assert report["safe"] is True


def test_keyboard_d_drops_and_reports_what_is_left(tmp_path: Path) -> None:
    code, _, report = _run_with_key(tmp_path, "recipes/onion_salad.yaml", b"d", "step 2 begins")
    assert report["outcome"] == "dropped" and report["abort"]["kind"] == "drop"
    assert report["abort"]["during_step"] == 2 and report["plan"] == []
    assert report["safe"] is False and code == 1
    assert "onion: perishable not in fridge" in report["violations"]


def test_keyboard_q_stops_at_once(tmp_path: Path) -> None:
    _, out, report = _run_with_key(tmp_path, "recipes/onion_salad.yaml", b"q", "step 1 begins")
    assert "stopped at once" in out
    assert report["steps"][0]["status"] == "preempted"
    assert report["plan"] is None  # nothing was planned


def test_second_ctrl_c_stops_at_once(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    proc = Proc(["run", "recipes/onion_salad.yaml", "--quiet", "--speed", "10",
                   "--planner-timeout", "30", "--report", str(report_path)])
    try:
        proc.wait_for(r"step 1 begins")
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        proc.wait_for(r"abort requested by signal")
        proc.send_signal(signal.SIGINT)
        out = proc.finish(timeout=60)
    finally:
        proc.kill()
    assert "stopped at once" in out
    report = json.loads(report_path.read_text())
    assert report["abort"]["source"] == "signal" and report["outcome"] == "aborted"
    assert_valid_report(report)


def test_first_ctrl_c_aborts_with_cleanup(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    proc = Proc(["run", "recipes/onion_salad.yaml", "--quiet", "--speed", "10",
                   "--report", str(report_path)])
    try:
        proc.wait_for(r"step 1 begins")
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        out = proc.finish(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, out
    report = json.loads(report_path.read_text())
    assert report["abort"]["source"] == "signal" and report["outcome"] == "aborted"
    assert report["safe"] is True
    assert_valid_report(report)
    assert_plan_valid(report)


@pytest.mark.parametrize(("text", "expected"), [
    ("steps:\n  - fry: {object: onion}\n", r":2: step 1: unknown verb 'fry'"),
    ("scene:\n  fixtures: []\n  robot: {at: x}\nsteps:\n  - wait: {seconds: 1}\n",
     r":\d+: robot is at 'x'"),
])
def test_bad_recipe_exits_2_with_path_and_line(tmp_path: Path, text: str, expected: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    proc = subprocess.run([PY, "-m", "executive", "run", str(path), "--report",
                           str(tmp_path / "r.json")], cwd=ROOT, capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2
    assert re.search(re.escape(str(path)) + expected, proc.stderr), proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "r.json").exists()  # nothing run


def test_bad_scene_flag_exits_2(tmp_path: Path) -> None:
    scene = tmp_path / "scene.yaml"
    scene.write_text("fixtures:\n  - {name: c, kind: Counter}\nitems:\n"
                     "  - {name: a, kind: Bowl, at: a}\nrobot: {at: c}\n")
    proc = subprocess.run([PY, "-m", "executive", "run", "recipes/paper_fetch_bowl.yaml",
                           "--scene", str(scene)], cwd=ROOT, capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2
    assert f"{scene}:4: item 'a' cannot be at itself" in proc.stderr


def test_classify_json_follows_the_contract() -> None:
    proc = subprocess.run([PY, "-m", "executive", "classify", "Onion", "MediumBowl",
                           "CookingKnife", "--json"], cwd=ROOT, capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)
    assert [r["kind"] for r in rows] == ["Onion", "MediumBowl", "CookingKnife"]
    assert [r["type"] for r in rows] == ["perishable", "vessel", "utensil"]
    assert all(list(r)[:4] == ["kind", "type", "source", "evidence"] for r in rows)
    assert rows[0]["resource"] == "wn:onion.n.03"  # the synset WordNet read the kind as


def test_plan_command_prints_a_plan_and_writes_pddl(tmp_path: Path) -> None:
    proc = subprocess.run([PY, "-m", "executive", "plan", "default", "--pddl-out",
                           str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "onion is perishable (onion.n.03 > vegetable.n.01 " in proc.stdout
    assert re.search(r"\d+\. put-(left|right) onion fridge: ", proc.stdout), proc.stdout
    assert (tmp_path / "problem.pddl").read_text().startswith("(define")


def test_readme_main_command_runs(tmp_path: Path) -> None:
    readme = (ROOT / "README.md").read_text()
    match = re.search(r"python -m executive run (\S+)", readme)
    assert match, "the README names the main command"
    began = time.perf_counter()
    proc = subprocess.run([PY, "-m", "executive", "run", match.group(1), "--report",
                           str(tmp_path / "report.json")], cwd=ROOT, capture_output=True,
                          text=True, timeout=180)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "── tree at start" in proc.stdout and "── tree at end" in proc.stdout
    wall_ms = (time.perf_counter() - began) * 1000
    report = json.loads((tmp_path / "report.json").read_text())
    assert_valid_report(report)
    assert report["safe"] is True
    # from this process's start, not the machine's boot nor the run call
    assert report["timings_ms"]["ontology"] < report["timings_ms"]["run_start"] < wall_ms
