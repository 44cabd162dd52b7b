"""The models' collision copies are kept in the model cache, the robot's too: a
process that ends without its exit handlers (a forked sweep case) leaves
nothing in the temporary folder, and the kept copy loads as the robot."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

from executive.bundled import REPO_ROOT

_LOAD_AND_VANISH = textwrap.dedent("""
    import os, sys
    import pybullet as p
    from sim.robot import load_robot, robot_model_path, robot_urdf
    client = p.connect(p.DIRECT)
    class Client:
        def __getattr__(self, name):
            fn = getattr(p, name)
            return lambda *a, **k: fn(*a, physicsClientId=client, **k)
    robot = load_robot(Client(), "Abe")
    print(robot_urdf(robot_model_path("Abe")))
    print(p.getNumJoints(robot.body, physicsClientId=client))
    sys.stdout.flush()
    os._exit(0)  # no exit handlers, as a forked sweep case ends
""")


def _run(tmp: Path, cache: Path) -> list[str]:
    env = {**os.environ, "TMPDIR": str(tmp), "KITCHEN_MODEL_CACHE": str(cache),
           "PYTHONPATH": str(REPO_ROOT)}
    done = subprocess.run([sys.executable, "-c", _LOAD_AND_VANISH], env=env, cwd=REPO_ROOT,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.split()


def test_the_robot_copy_is_kept_in_the_cache_and_nothing_is_left_in_tmp(tmp_path):
    tmp, cache = tmp_path / "tmp", tmp_path / "cache"
    tmp.mkdir()
    path, joints = _run(tmp, cache)
    assert Path(path).parent == cache and Path(path).is_file()
    assert int(joints) > 6  # the base's joints and both arms
    assert list(tmp.iterdir()) == []
    again, _ = _run(tmp, cache)  # kept: the same file, not another
    assert again == path and len(list(cache.glob("*robot*.urdf"))) == 1
    assert list(tmp.iterdir()) == []


def test_an_unwritable_cache_still_gives_a_robot(tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")  # the cache cannot be made under a file
    path, joints = _run(tmp, blocked / "cache")
    assert Path(path).is_file() and Path(path).is_relative_to(tmp) and int(joints) > 6
