"""The live terminal view: it draws the tree, the step/phase, the replanner's
work and the key hints on a terminal, falls back to plain lines without one,
prints plainly after it stops, and does not slow the tick loop.

Real components throughout: the bundled recipes run in the pybullet kitchen
with the real planner; the terminal is a pseudo-terminal (pty.openpty).
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import io
import os
import pty
import re
import statistics
import struct
import subprocess
import sys
import termios
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from rich.console import Console

from executive.inputs.recipe import load_recipe
from executive.runner import RunOptions, run_recipe
from executive.views.live_view import LiveView, TickMeter
from executive.views.run_view import PlainView
from executive.views.view_choice import choose_view

ROOT = Path(__file__).resolve().parent.parent
ESC = "\x1b"
NODE_NAMES = ("kitchen executive", "abort requests", "task, or clean up", "abort handler",
              "replan", "execute cleanup", "verify safe")
KEY_HINTS = ("a abort + clean up", "d drop (no cleanup)", "q quit now")


class Pty:
    """A pseudo-terminal of a known size whose output is collected by a thread."""

    def __init__(self, rows: int = 50, cols: int = 120) -> None:
        self.master, self.slave = pty.openpty()
        fcntl.ioctl(self.slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        self.data = bytearray()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        while True:
            try:
                chunk = os.read(self.master, 65536)
            except OSError:  # EIO once the last slave end is closed
                return
            if not chunk:
                return
            self.data.extend(chunk)

    def text(self, timeout: float = 10.0) -> str:
        """Everything written, once every writer has closed its end of the slave."""
        self._reader.join(timeout)
        return self.data.decode("utf-8", "replace")

    def close(self) -> None:
        with contextlib.suppress(OSError):
            os.close(self.master)


@contextlib.contextmanager
def pty_file(rows: int = 50, cols: int = 120) -> Iterator[tuple[Any, Pty]]:
    terminal = Pty(rows, cols)
    stream = os.fdopen(terminal.slave, "w", encoding="utf-8", buffering=1)
    try:
        yield stream, terminal
    finally:
        with contextlib.suppress(OSError):
            stream.close()
        terminal.text()
        terminal.close()


def _recipe(name: str) -> Any:
    return load_recipe(ROOT / "recipes" / f"{name}.yaml")


def _options(view: Any, **extra: Any) -> RunOptions:
    return RunOptions(view=view, keyboard=False, signals=False, **extra)


class RecordingLiveView(LiveView):
    """LiveView that keeps every frame it captured, to check what was on screen."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.captured: list[Any] = []

    def _capture(self, finished: bool = False) -> None:
        super()._capture(finished)
        self.captured.append(self._frame)


def _strip_ansi(text: str) -> str:
    return re.sub(r"\x1b\[[0-9;?]*[A-Za-z]|\x1b\][^\x07]*\x07|\r", "", text)


# ---------------------------------------------------------------- choose_view

def test_choose_view_is_live_on_a_terminal_and_plain_elsewhere(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TERM", "xterm-256color")
    with pty_file() as (stream, _):
        assert isinstance(choose_view(print, stream), LiveView)
        monkeypatch.setenv("TERM", "dumb")
        assert isinstance(choose_view(print, stream), PlainView)
    monkeypatch.setenv("TERM", "xterm-256color")
    assert isinstance(choose_view(print, io.StringIO()), PlainView)
    read_end, write_end = os.pipe()
    os.close(read_end)
    with os.fdopen(write_end, "w") as pipe:
        assert isinstance(choose_view(print, pipe), PlainView)
    closed = io.StringIO()
    closed.close()
    assert isinstance(choose_view(print, closed), PlainView)  # isatty raises: not a terminal


def test_key_hints_follow_whether_the_keys_work() -> None:
    from executive.views.live_view import Frame, render_frame

    def screen(keys: bool) -> str:
        console = Console(file=io.StringIO(), width=120, height=30)
        with console.capture() as cap:
            console.print(render_frame(Frame(keys=keys), 30))
        return cap.get()

    assert all(hint in screen(True) for hint in KEY_HINTS)
    without = screen(False)
    assert "Ctrl-C" in without and not any(hint in without for hint in KEY_HINTS)


# ---------------------------------------------------------------- in process

def test_live_view_draws_tree_statuses_step_replan_and_keys_in_a_pty() -> None:
    echoed: list[str] = []
    with pty_file() as (stream, terminal):
        view = RecordingLiveView(echoed.append, console=Console(file=stream))
        # (not planned ahead: the planner must be seen at work after the abort)
        result = run_recipe(_recipe("paper_fetch_bowl"), _options(view, plan_ahead=False))
        stream.flush()
        stream.close()
        raw = terminal.text()
    assert result.exit_code == 0 and result.report["safe"] is True
    assert ESC + "[" in raw, "a live view on a terminal redraws with escape codes"
    screen = _strip_ansi(raw)
    for name in NODE_NAMES:
        assert name in screen, f"node {name!r} not drawn"
    for hint in KEY_HINTS:
        assert hint in screen, f"key hint {hint!r} not drawn"
    for status in ("[running]", "[success]", "[failure]"):
        assert status in screen, f"status {status} not drawn"
    assert "fetch mediumBowl3" in screen  # the current step
    assert "carry" in screen  # the phase the abort landed in
    assert "abort from script at tick" in screen
    # snapshot texts are not dumped: no py_trees dump header, no py_trees status marks
    assert "── tree at" not in screen and "[✓]" not in screen
    # ... but the final tree is rendered once, statically, at stop()
    assert "tree at end (tick" in screen
    # the replanner's work was on screen while the planner ran, then the plan
    replans = [f.replan for f in view.captured if f.replan]
    assert any("mapping + planning (Fast Downward)" in r for r in replans), replans
    assert any(r.startswith("plan: ") and "from fast-downward" in r for r in replans), replans
    assert any(f.phase.endswith("(cleanup)") and f.action.startswith("(")
               for f in view.captured)
    # the runner's last line came after stop(): printed plainly through echo
    assert echoed and echoed[-1].startswith("outcome: aborted; kitchen safe")


def test_live_view_on_a_forced_terminal_string_buffer() -> None:
    """The form library callers and the lead's CLI test use: StringIO + force_terminal."""
    buffer = io.StringIO()
    console = Console(file=buffer, force_terminal=True, width=100, height=40,
                      color_system="truecolor")
    view = LiveView(echo=None, console=console)
    result = run_recipe(_recipe("paper_cut_onion"), _options(view))
    assert result.exit_code == 0
    out = buffer.getvalue()
    assert "\x1b[38;2;" in out or "\x1b[3" in out, "statuses are coloured"
    screen = _strip_ansi(out)
    assert "cut onion with cookingKnife" in screen
    assert "(put-right cookingKnife" in screen or "(put" in screen  # the plan's actions
    for hint in KEY_HINTS:
        assert hint in screen


def test_a_drop_is_shown_as_a_drop() -> None:
    recipe = _recipe("paper_fetch_bowl")
    assert recipe.abort is not None
    recipe = dataclasses.replace(recipe, abort=dataclasses.replace(recipe.abort, kind="drop"))
    echoed: list[str] = []
    view = RecordingLiveView(echoed.append, console=Console(file=io.StringIO(),
                                                             force_terminal=True, width=100))
    result = run_recipe(recipe, _options(view))
    assert result.exit_code == 1 and result.report["outcome"] == "dropped"
    last = view.captured[-1]
    assert last.step == "dropped" and last.replan == "drop: no cleanup planned"
    assert last.abort.startswith("drop from script")
    assert echoed[-1].startswith("outcome: dropped; kitchen NOT safe")


def test_after_stop_lines_print_plainly_and_stop_is_idempotent() -> None:
    echoed: list[str] = []
    buffer = io.StringIO()
    view = LiveView(echoed.append, console=Console(file=buffer, force_terminal=True, width=80))
    run_recipe(_recipe("paper_fetch_bowl"), _options(view))
    view.stop()
    view.line("after the end")
    view.line("── tree at later (tick 9) ──\n[-] x [-]")
    assert echoed[-2:] == ["after the end", "── tree at later (tick 9) ──\n[-] x [-]"]
    assert "after the end" not in buffer.getvalue()


def test_a_tall_tree_is_folded_to_fit_the_terminal() -> None:
    """On a short terminal the idle subtrees fold into one line each; the running
    path stays open, so what runs is always on screen."""
    from executive.views.live_view import render_frame

    buffer = io.StringIO()
    view = RecordingLiveView(echo=None, console=Console(file=buffer, force_terminal=True,
                                                        width=100, height=24))
    run_recipe(_recipe("paper_cut_onion"), _options(view))
    during_cleanup = next(f for f in view.captured if f.action)
    small = Console(file=io.StringIO(), width=100, height=24, force_terminal=False)
    with small.capture() as cap:
        small.print(render_frame(during_cleanup, 24))
    text = cap.get()
    assert re.search(r"\(\+\d+ (idle )?nodes?( hidden)?\)", text), "idle nodes are folded"
    assert "[running]" in text
    assert during_cleanup.action in text
    assert len(text.splitlines()) <= 24


def test_the_live_view_does_not_slow_the_tick_loop() -> None:
    """Ticks per second with LiveView vs PlainView, both into the same pty.

    The view's tick() is a clock read (a frame copy at most 10 times a second)
    and rendering happens on rich's refresh thread, so the loop loses at most a
    few per cent; the bound here is loose because CI machines are shared."""
    recipe = dataclasses.replace(_recipe("paper_fetch_bowl"), abort=None)
    rates: dict[str, list[float]] = {"plain": [], "live": []}
    per_call: list[float] = []
    with pty_file() as (stream, _):
        def echo(line: str) -> None:
            print(line, file=stream, flush=True)

        for _ in range(2):
            for kind in ("plain", "live"):
                inner = PlainView(echo) if kind == "plain" else LiveView(
                    echo, console=Console(file=stream))
                meter = TickMeter(inner)
                run_recipe(recipe, _options(meter))
                rates[kind].append(meter.rate)
                if kind == "live":
                    per_call.append(statistics.mean(meter.durations))
    plain, live = max(rates["plain"]), max(rates["live"])
    print(f"ticks/s plain {rates['plain']} live {rates['live']}; "
          f"LiveView.tick() mean {statistics.mean(per_call) * 1e6:.1f} us")
    assert statistics.mean(per_call) < 200e-6, "LiveView.tick() must stay a cheap check"
    assert live > 0.5 * plain, (plain, live)


# ---------------------------------------------------------------- the CLI

def _run_cli(args: list[str], stdout: int, env: dict[str, str],
             stdin: int = subprocess.DEVNULL) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "executive", *args], cwd=ROOT,
                            stdin=stdin, stdout=stdout, stderr=subprocess.PIPE, env=env)


def _env(**extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env.pop("NO_COLOR", None)
    env.update(extra)
    return env


def test_cli_run_without_a_terminal_prints_plain_lines() -> None:
    proc = _run_cli(["run", "recipes/paper_fetch_bowl.yaml", "--quiet"], subprocess.PIPE,
                    _env(TERM="xterm-256color"))
    out, err = proc.communicate(timeout=120)
    text = out.decode("utf-8")
    assert proc.returncode == 0, err.decode()
    assert ESC not in text, "no escape codes into a pipe"
    lines = text.splitlines()
    assert lines and all(re.match(r"^\[tick \d+\] |^outcome: ", line) for line in lines), lines
    assert lines[-1].startswith("outcome: aborted; kitchen safe")


def test_cli_run_on_a_terminal_draws_the_live_view() -> None:
    """Needs `executive.cli` to pick its view with choose_view (the lead wires it)."""
    terminal = Pty(rows=50, cols=120)
    proc = _run_cli(["run", "recipes/paper_fetch_bowl.yaml"], terminal.slave,
                    _env(TERM="xterm-256color"), stdin=terminal.slave)  # a user's terminal
    os.close(terminal.slave)  # the child holds the only slave end now
    try:
        _, err = proc.communicate(timeout=120)
        raw = terminal.text(timeout=20)
    finally:
        terminal.close()
    assert proc.returncode == 0, err.decode()
    assert ESC + "[" in raw and "keys: " in raw, (
        "no live view on a terminal: executive.cli's run should pass "
        "RunOptions(view=choose_view(echo, keys=sys.stdin.isatty()))")
    screen = _strip_ansi(raw)
    for name in NODE_NAMES:
        assert name in screen, f"node {name!r} not drawn"
    for hint in KEY_HINTS:
        assert hint in screen, f"key hint {hint!r} not drawn"
    for status in ("[running]", "[success]"):
        assert status in screen
    assert "── tree at" not in screen, "tree snapshot texts are not dumped on a terminal"
    assert "outcome: aborted; kitchen safe" in screen
