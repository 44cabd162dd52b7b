"""200 runs back to back through the library API in one process: no growth in
threads, child processes, open files, temp files or pybullet clients."""

from __future__ import annotations

import os
import tempfile
import threading
from pathlib import Path

import pybullet
import pytest
from scenario_helpers import run_quietly

from executive.inputs.recipe import parse_recipe

RUNS = 200
WARM_UP = 5


def _children() -> int:
    me = str(os.getpid())
    count = 0
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    if stat.read().rsplit(")", 1)[1].split()[1] == me:
                        count += 1
            except (OSError, IndexError):
                continue
    return count


def _pybullet_clients() -> int:
    return sum(pybullet.getConnectionInfo(physicsClientId=i)["isConnected"] for i in range(64))


def _resources() -> dict[str, int]:
    return {
        "threads": threading.active_count(),
        "child processes": _children(),
        "open files": len(os.listdir("/proc/self/fd")),
        "temp files": len(os.listdir(tempfile.gettempdir())),
        "pybullet clients": _pybullet_clients(),
    }


def test_two_hundred_runs_leak_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                       monkeypatch: pytest.MonkeyPatch) -> None:
    private_tmp = tmp_path / "tmp"  # count only this run's temp files, not the machine's
    private_tmp.mkdir()
    monkeypatch.setenv("TMPDIR", str(private_tmp))
    monkeypatch.setattr(tempfile, "tempdir", str(private_tmp))
    recipe = parse_recipe({"name": "short", "scene": "yaml_kitchen",
                           "steps": [{"wait": {"seconds": 5}}],
                           "abort": {"at_tick": 2}}, "inline", tmp_path)
    for _ in range(WARM_UP):  # the planner's worker threads start once, then stay
        run_quietly(recipe)
    before = _resources()
    for _ in range(RUNS):
        result = run_quietly(recipe)
        assert result.report["safe"] is True
    after = _resources()
    with capsys.disabled():
        print(f"\nresources before/after {RUNS} runs: "
              + ", ".join(f"{k} {before[k]}->{after[k]}" for k in before))
    assert after == before
