"""The CLI as a user runs it, in subprocesses: abort over the socket, from the
keyboard under a pseudo-terminal, by Ctrl-C; bad input exits 2."""

from __future__ import annotations

import json
import os
import pty
import re
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import assert_valid_report

from executive.client import send_command

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable


def _spawn(args: list[str], **kwargs) -> subprocess.Popen:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([PY, "-m", "executive", *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            **kwargs)


def _read_until(stream, pattern: str, timeout: float = 60.0) -> tuple[re.Match, list[str]]:
    deadline = time.monotonic() + timeout
    seen: list[str] = []
    while time.monotonic() < deadline:
        ready, _, _ = select.select([stream], [], [], 0.2)
        if not ready:
            continue
        line = stream.readline()
        if not line:
            break
        seen.append(line)
        match = re.search(pattern, line)
        if match:
            return match, seen
    raise AssertionError(f"never saw {pattern!r}; output:\n{''.join(seen)}")


def test_socket_abort_and_malformed_line(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    proc = _spawn(["run", "recipes/onion_salad.yaml", "--listen", "127.0.0.1:0", "--quiet",
                   "--report", str(report_path)])
    try:
        match, _ = _read_until(proc.stdout, r"listening for abort commands on ([\d.]+):(\d+)")
        host, port = match.group(1), int(match.group(2))
        _read_until(proc.stdout, r"step 1 begins")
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
        out, _ = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, out
    report = json.loads(report_path.read_text())
    assert_valid_report(report)
    assert report["outcome"] == "aborted" and report["abort"]["source"] == "socket"
    assert report["safe"] is True


def test_keyboard_a_aborts_under_a_pseudo_terminal(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    master, slave = pty.openpty()
    proc = _spawn(["run", "recipes/onion_salad.yaml", "--quiet", "--report", str(report_path)],
                  stdin=slave)
    os.close(slave)
    try:
        _read_until(proc.stdout, r"step 1 begins")
        time.sleep(0.3)
        os.write(master, b"a")
        out, _ = proc.communicate(timeout=120)
    finally:
        proc.kill()
        os.close(master)
    assert proc.returncode == 0, out
    report = json.loads(report_path.read_text())
    assert report["abort"]["source"] == "keyboard" and report["abort"]["kind"] == "abort"
    assert report["safe"] is True


def test_first_ctrl_c_aborts_with_cleanup(tmp_path: Path) -> None:
    report_path = tmp_path / "report.json"
    proc = _spawn(["run", "recipes/onion_salad.yaml", "--quiet", "--report", str(report_path)])
    try:
        _read_until(proc.stdout, r"step 1 begins")
        time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, out
    report = json.loads(report_path.read_text())
    assert report["abort"]["source"] == "signal" and report["outcome"] == "aborted"
    assert report["safe"] is True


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
    assert all(set(r) == {"kind", "type", "source", "evidence"} for r in rows)


def test_plan_command_prints_a_plan_and_writes_pddl(tmp_path: Path) -> None:
    proc = subprocess.run([PY, "-m", "executive", "plan", "default", "--pddl-out",
                           str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "(move onion kitchen_counter fridge)" in proc.stdout
    assert (tmp_path / "problem.pddl").read_text().startswith("(define")


def test_readme_main_command_runs(tmp_path: Path) -> None:
    readme = (ROOT / "README.md").read_text()
    match = re.search(r"python -m executive run (\S+)", readme)
    assert match, "the README names the main command"
    proc = subprocess.run([PY, "-m", "executive", "run", match.group(1), "--report",
                           str(tmp_path / "report.json")], cwd=ROOT, capture_output=True,
                          text=True, timeout=180)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "── tree at start" in proc.stdout and "── tree at end" in proc.stdout
    report = json.loads((tmp_path / "report.json").read_text())
    assert_valid_report(report)
    assert report["safe"] is True
