"""Errors quote at most about 200 characters of the input they reject: a
recipe whose `scene:` names a big text file, a long flag value, a long
socket command. Through the CLI and a real socket, as a user meets them."""

from __future__ import annotations

import json
import socket
import subprocess
from pathlib import Path

from proc_helpers import PY, ROOT, Proc

from executive.inputs.validation import QUOTE_LIMIT, quote

SLACK = 200  # the message's own words around the quote


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([PY, "-m", "executive", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)


def test_quote_keeps_short_input_whole_and_cuts_long_input() -> None:
    assert quote("onion") == "'onion'"
    cut = quote("x" * 5000)
    assert len(cut) < QUOTE_LIMIT + 40 and cut.endswith("(4802 more characters)")


def test_scene_naming_a_big_text_file_is_quoted_short(tmp_path: Path) -> None:
    secret = tmp_path / "passwd"
    secret.write_text("".join(f"user{i}:x:{i}:{i}::/home/user{i}:/bin/sh\n" for i in range(300)))
    recipe = tmp_path / "recipe.yaml"
    recipe.write_text(f"name: x\nscene: {secret}\nsteps: [{{cut: {{object: onion, "
                      f"with: cooking_knife}}}}]\n")
    result = _cli("run", str(recipe))
    assert result.returncode == 2, result.stdout + result.stderr
    assert "a scene must be a mapping, found the text 'user0:x:0:0" in result.stderr
    assert "more characters" in result.stderr
    assert "user299" not in result.stderr
    assert len(result.stderr) < len(str(secret)) + QUOTE_LIMIT + SLACK


def test_long_flag_values_are_quoted_short() -> None:
    result = _cli("run", "recipes/onion_salad.yaml", "--abort-in-step", "1" * 5000)
    assert result.returncode == 2
    assert "--abort-in-step wants N:PHASE" in result.stderr
    assert len(result.stderr) < QUOTE_LIMIT + SLACK
    result = _cli("run", "recipes/onion_salad.yaml", "--listen", "127.0.0.1:" + "9" * 5000)
    assert result.returncode == 2 and "the port must be" in result.stderr
    assert len(result.stderr) < QUOTE_LIMIT + SLACK


def test_a_long_unknown_socket_command_is_quoted_short() -> None:
    proc = Proc(["run", "recipes/onion_salad.yaml", "--listen", "127.0.0.1:0", "--quiet",
                 "--speed", "1"])
    try:
        with socket.create_connection(proc.listening(), timeout=5) as conn:
            conn.sendall(json.dumps({"cmd": "z" * 3000}).encode() + b"\n")
            reply = json.loads(conn.makefile().readline())
        assert reply["ok"] is False and reply["error"].startswith("unknown cmd 'zzz")
        assert len(reply["error"]) < QUOTE_LIMIT + SLACK
    finally:
        proc.kill()
