"""The live terminal view: the behaviour tree drawn in place while `run` runs.

A person at a terminal wants to see what the robot is doing *now* (which
node runs, which step and phase, what the replanner is busy with) and which
keys stop it, not a scroll of tree dumps. LiveView draws that with
`rich.live.Live`; PlainView (executive.views.run_view) stays the choice for pipes, CI
and `TERM=dumb`, and `run_view.choose_view` picks between them.

The tick loop must never wait for the terminal. So the work is split:

- on the tick thread, `tick()` only checks a clock; at most `refresh_hz`
  times a second it copies what it needs (node names, statuses, feedback,
  step/phase, the last log lines) into an immutable `Frame` and swaps one
  reference. It never takes a lock and never writes to the terminal.
- rich's refresh thread renders the latest frame and does the terminal I/O.
  A slow terminal (a stalled ssh, a full pty buffer) then stalls only that
  thread, not the robot.

Tree snapshot texts that the runner passes to `line()` are not dumped into
the live screen (the live tree already shows the same thing); the label of
the latest one is shown, and at `stop()` the final tree is printed once,
statically, followed by the log. After `stop()`, `line()` prints plainly.
"""

from __future__ import annotations

import collections
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status
from rich.console import Console, ConsoleOptions, Group, RenderResult
from rich.live import Live
from rich.panel import Panel
from rich.rule import Rule
from rich.segment import Segment
from rich.text import Text
from rich.tree import Tree

from behaviours.replan import Replan
from executive.views.run_view import RunView, isatty

SNAPSHOT_PREFIX = "── tree at "

# Same meaning as the Graphviz pictures (executive.views.tree_picture): blue runs,
# green succeeded, red failed, grey not ticked.
STATUS_STYLE = {
    Status.RUNNING: "bold bright_cyan",
    Status.SUCCESS: "green",
    Status.FAILURE: "bold red",
    Status.INVALID: "bright_black",
}
STATUS_WORD = {
    Status.RUNNING: "running",
    Status.SUCCESS: "success",
    Status.FAILURE: "failure",
    Status.INVALID: "-",
}
KEY_HINTS = (("a", "abort + clean up"), ("d", "drop (no cleanup)"), ("p", "pause"),
             ("r", "resume"), ("q", "quit now"), ("Ctrl-C", "abort, 2x stop"))


@dataclass(frozen=True)
class NodeRow:
    """One tree node as copied on the tick thread (no references to live objects)."""

    name: str
    symbol: str  # py_trees' own marks: {-} sequence, [o] selector, -^- decorator, --> leaf
    status: Status
    feedback: str
    children: tuple[NodeRow, ...] = ()

    def size(self) -> int:
        return 1 + sum(child.size() for child in self.children)

    def running_inside(self) -> bool:
        return self.status == Status.RUNNING or any(c.running_inside() for c in self.children)


@dataclass(frozen=True)
class Frame:
    """Everything one screen shows; immutable so the render thread can read it freely."""

    tick: int = 0
    sim_time: float = 0.0
    ticks_per_s: float = 0.0
    step: str = "-"
    phase: str = "-"
    action: str = ""
    state: str = "running"  # the interruption lifecycle (behaviours.lifecycle)
    abort: str = ""
    replan: str = ""
    snapshot: str = ""
    tree: NodeRow | None = None
    log: tuple[str, ...] = ()
    finished: bool = False
    keys: bool = True  # the keyboard source is on (stdin is a terminal)


def _symbol(node: py_trees.behaviour.Behaviour) -> str:
    """py_trees' own marks (py_trees.display), so the live tree reads like the dumps."""
    if isinstance(node, py_trees.composites.Parallel):
        return "/_/"
    if isinstance(node, py_trees.decorators.Decorator):
        return "-^-"
    if isinstance(node, py_trees.composites.Sequence):
        return "{-}" if node.memory else "[-]"
    if isinstance(node, py_trees.composites.Selector):
        return "{o}" if node.memory else "[o]"
    return "-->"


def capture_tree(node: py_trees.behaviour.Behaviour) -> NodeRow:
    """Copy the tree's names and statuses; cheap (tens of microseconds for ~40 nodes)."""
    return NodeRow(node.name, _symbol(node), node.status, node.feedback_message or "",
                   tuple(capture_tree(child) for child in node.children))


def _find(node: py_trees.behaviour.Behaviour, wanted: Callable[[Any], bool]
          ) -> py_trees.behaviour.Behaviour | None:
    if wanted(node):
        return node
    for child in node.children:
        found = _find(child, wanted)
        if found is not None:
            return found
    return None


def _deepest_running_composite(row: NodeRow) -> NodeRow | None:
    """The innermost running composite: in a cleanup, the plan action being done."""
    best: NodeRow | None = None
    if row.status == Status.RUNNING and row.children and row.symbol in ("{-}", "[-]"):
        best = row
    for child in row.children:
        deeper = _deepest_running_composite(child)
        if deeper is not None:
            best = deeper
    return best


class LiveView:
    """A RunView that redraws the tree in place on a terminal (see the module docstring).

    `echo` prints after `stop()` (the runner's final outcome line, anything
    later), so what follows the live screen reads exactly like PlainView.
    `console` is where the live screen goes (default: stdout); tests pass one
    writing to a pty or to a StringIO with `force_terminal=True`.
    """

    def __init__(self, echo: Callable[[str], None] | None = print,
                 console: Console | None = None, refresh_hz: float = 10.0,
                 log_lines: int = 6, final_tree: bool = True, keys: bool = True) -> None:
        self.echo = echo
        self.console = console if console is not None else Console()
        self.refresh_hz = refresh_hz
        self.period = 1.0 / refresh_hz
        self.final_tree = final_tree
        self.keys = keys  # False when stdin is no terminal: only Ctrl-C reaches the run
        self.log_lines = log_lines
        self.lines: list[str] = []  # every non-snapshot line, printed at stop()
        self._tail: collections.deque[str] = collections.deque(maxlen=log_lines)
        self._frame = Frame()
        self._live: Live | None = None
        self._root: Any = None
        self._ctx: Any = None
        self._replan: Any = None
        self._next = 0.0
        self._rate_mark: tuple[float, int] = (0.0, 0)
        self._rate = 0.0
        self._busy_since: float | None = None
        self._snapshot = ""
        self._stopped = False
        self.frames = 0  # frames captured (tests and benchmarks read it)

    # ---------------------------------------------------------------- RunView

    def start(self, root: Any, ctx: Any) -> None:
        """Begin drawing. Called once, after the tree is set up and before the first tick."""
        self._root, self._ctx = root, ctx
        self._replan = _find(root, lambda n: isinstance(n, Replan))
        self._rate_mark = (time.perf_counter(), ctx.tick)
        self._capture()
        on_stdout = self.console.file is sys.stdout
        self._live = Live(
            _Screen(self), console=self.console, refresh_per_second=self.refresh_hz,
            transient=True, auto_refresh=True,
            # only catch stray prints when they would land on this very terminal
            redirect_stdout=on_stdout, redirect_stderr=on_stdout and isatty(sys.stderr))
        self._live.start()

    def tick(self, root: Any, ctx: Any) -> None:
        """After every tick. Usually one clock read; a frame copy at most `refresh_hz`/s."""
        now = time.perf_counter()
        if now < self._next:
            return
        self._next = now + self.period
        self._capture()

    def line(self, text: str) -> None:
        """A log line or a tree snapshot text. Shown in the live screen, plainly after stop."""
        if self._stopped or self._live is None:
            if self.echo is not None:
                self.echo(text)
            return
        self._next = 0.0  # show news on the next tick, not up to a period later
        if text.startswith(SNAPSHOT_PREFIX):
            # the live tree is that snapshot, drawn from the tree itself: keep its label
            self._snapshot = text.splitlines()[0].strip("─ ").removeprefix("tree at ")
            return
        self.lines.append(text)
        self._tail.append(text)

    def stop(self) -> None:
        """Stop drawing, then print the log and the final tree once (idempotent)."""
        if self._stopped:
            return
        self._stopped = True
        if self._live is None:
            return
        try:
            self._capture(finished=True)
            self._live.stop()
        finally:
            self._live = None
        # What stays on the terminal reads like PlainView's output, in order:
        # the log, then the tree as it ended (the runner's outcome line follows).
        for text in self.lines:
            self.console.print(text, markup=False, highlight=False, soft_wrap=True)
        if self.final_tree and self._frame.tree is not None:
            title = (f"tree at {self._snapshot}" if self._snapshot
                     else f"tree at tick {self._frame.tick}")
            self.console.print(Rule(Text(title, style="bold"), align="left"))
            self.console.print(render_tree(self._frame.tree))

    # ---------------------------------------------------------------- frames

    def _capture(self, finished: bool = False) -> None:
        ctx, root = self._ctx, self._root
        if ctx is None or root is None:
            return
        now = time.perf_counter()
        mark_time, mark_tick = self._rate_mark
        if now - mark_time >= 0.5:
            self._rate = (ctx.tick - mark_tick) / (now - mark_time)
            self._rate_mark = (now, ctx.tick)
        tree = capture_tree(root)
        step_text, phase_text = self._step_and_phase(ctx)
        action = ""
        if ctx.requests.landed is not None:
            inner = _deepest_running_composite(tree)
            if inner is not None and inner.name.startswith("("):
                action = inner.name
        self._frame = Frame(
            tick=ctx.tick, sim_time=ctx.tick * ctx.kitchen.tick_seconds, ticks_per_s=self._rate,
            step=step_text, phase=phase_text, action=action, state=self._state_text(ctx),
            abort=self._abort_text(ctx),
            replan=self._replan_text(ctx, now), snapshot=self._snapshot, tree=tree,
            log=tuple(self._tail), finished=finished, keys=self.keys)
        self.frames += 1

    @staticmethod
    def _step_and_phase(ctx: Any) -> tuple[str, str]:
        current = ctx.current_step()
        step_text = ctx.steps[current].describe if current in ctx.steps else "-"
        phase_text = "-"
        if ctx.phase_log:
            _, step, phase = ctx.phase_log[-1]
            phase_text = phase if step is not None else f"{phase} (cleanup)"
        landed = ctx.requests.landed
        if current is None and landed is not None:
            step_text = "cleanup" if landed.kind != "drop" else "dropped"
        return step_text, phase_text

    @staticmethod
    def _state_text(ctx: Any) -> str:
        life = ctx.lifecycle
        return f"{life.request}: {life.state}" if life.request is not None else str(life.state)

    @staticmethod
    def _abort_text(ctx: Any) -> str:
        requests = ctx.requests
        a = requests.landed
        if a is None:
            return ""
        text = f"{a.kind} from {a.source} at tick {a.requested_tick}"
        if a.during_step is not None:
            text += f" (during step {a.during_step})"
        if requests.nested:
            text += f", then {len(requests.nested)} more"
        if requests.escalated:
            text += " - escalated to the safe stop"
        return text

    def _replan_text(self, ctx: Any, now: float) -> str:
        """What the replanner is doing: look (snapshot), map + plan in the worker, or done."""
        node = self._replan
        if ctx.background_busy:
            if self._busy_since is None:
                self._busy_since = now
        else:
            self._busy_since = None
        record = ctx.cleanup
        if node is None or (node.status == Status.INVALID and record.plan is None):
            return ""
        t = ctx.timings_ms
        looked = f"snapshot {t['snapshot']:.1f} ms" if "snapshot" in t else "snapshot"
        if node.status == Status.RUNNING:
            if self._busy_since is not None:
                # the planner call's own start when known: exact per attempt
                since = record.planning_since or self._busy_since
                return (f"attempt {record.attempts}: {looked} done → mapping + planning "
                        f"(Fast Downward) {max(now - since, 0.0):.2f} s of "
                        f"{ctx.planner.settings.timeout_s:g} s bound")
            return f"attempt {record.attempts}: {node.feedback_message or 'looking'}"
        if record.plan_source == "none":
            return "drop: no cleanup planned"
        if record.plan is not None:
            parts = [looked]
            parts += [f"{key} {t[key]:.0f} ms" for key in ("mapping", "planning") if key in t]
            source = record.plan_source or "planner"
            return (f"plan: {len(record.plan)} actions from {source} "
                    f"(attempt {record.attempts}; {', '.join(parts)})")
        return ""


class _Screen:
    """The renderable handed to rich's Live: renders the view's latest frame.

    A refresh with no new frame replays the lines it rendered last, and the
    tree's lines are reused while the tree itself is unchanged (most frames
    differ only in the tick count): rendering is the view's main CPU cost,
    and that CPU is taken from the tick loop (one GIL)."""

    def __init__(self, view: LiveView) -> None:
        self.view = view
        self.tree_lines = _TreeLines()
        self._key: tuple[Any, ...] = ()
        self._lines: list[list[Segment]] = []

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        frame = self.view._frame
        height = options.max_height or console.height
        key = (frame, options.max_width, height)
        if len(self._key) != 3 or self._key[0] is not frame or self._key[1:] != key[1:]:
            screen = render_frame(frame, height, self.view.log_lines, self.tree_lines)
            self._lines = console.render_lines(screen, options.update(height=None), pad=False)
            self._key = key
        for line in self._lines:
            yield from line
            yield Segment.line()


class _TreeLines:
    """A tree's rendered lines, kept while its rows, fold mode and width stay the same."""

    def __init__(self) -> None:
        self.key: tuple[Any, ...] = ()
        self.lines: list[list[Segment]] = []
        self.pending: tuple[NodeRow, int, Tree] | None = None

    def use(self, row: NodeRow, mode: int, tree: Tree) -> _TreeLines:
        self.pending = (row, mode, tree)
        return self

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        assert self.pending is not None
        row, mode, tree = self.pending
        key = (row, mode, options.max_width)
        if key != self.key:
            self.lines = console.render_lines(tree, options.update(height=None), pad=False)
            self.key = key
        for line in self.lines:
            yield from line
            yield Segment.line()


def render_frame(frame: Frame, height: int = 50, log_lines: int = 6,
                 tree_lines: _TreeLines | None = None) -> Group:
    """One screen that fits `height` lines: status header, the tree, log, keys.

    The tree gets what the header and keys leave; when it does not fit, idle
    subtrees fold first, then idle nodes hide, then the log shrinks (down to
    none), so the running node is always on screen."""
    rows: list[tuple[str, str, str]] = [
        ("tick", f"{frame.tick}  (sim {frame.sim_time:.1f} s, {frame.ticks_per_s:.0f} ticks/s)",
         ""),
        ("step", frame.step, ""),
        ("phase", frame.phase + (f"  in {frame.action}" if frame.action else ""), ""),
        ("state", frame.state, "yellow" if frame.state != "running" else "")]
    if frame.abort:
        rows.append(("abort", frame.abort, "red"))
    if frame.replan:
        rows.append(("replan", frame.replan, ""))
    if frame.snapshot:
        rows.append(("snapshot", frame.snapshot, "dim"))
    # plain Text lines, not a Table: a table's layout costs more than the rest of the header
    header = Text(no_wrap=True, overflow="ellipsis")
    for i, (key, value, style) in enumerate(rows):
        if i:
            header.append("\n")
        header.append(f"{key:<9}", style="bold " + style if style else "bold")
        header.append(value, style=style)
    fixed = len(rows) + 2 + 1  # header panel with borders, the keys line
    all_logs = list(frame.log)[-log_lines:] if log_lines > 0 else []
    logs = all_logs
    tree: Tree | Text | _TreeLines = Text("(no tree)")
    if frame.tree is not None:
        built: dict[int, tuple[Tree, int]] = {}
        # Prefer the whole tree (or idle subtrees folded) over a long log; hide idle
        # nodes only when even two log lines would not leave room for that.
        tries = [(mode, n) for mode in (0, 1) for n in range(len(all_logs), 1, -1)]
        tries += [(2, n) for n in range(len(all_logs), -1, -1)]
        for mode, n in tries or [(2, 0)]:
            logs = all_logs[len(all_logs) - n:] if n else []
            room = height - fixed - (len(logs) + 2 if logs else 0)
            if mode not in built:
                built[mode] = _tree_in_mode(frame.tree, mode)
            tree, used = built[mode]
            if used <= room:
                break
        if tree_lines is not None and isinstance(tree, Tree):
            tree = tree_lines.use(frame.tree, mode, tree)
    parts: list[Any] = [Panel(header, title="kitchen executive", title_align="left",
                              border_style="cyan"), tree]
    if logs:
        parts.append(Panel(Text("\n".join(logs), style="dim", no_wrap=True,
                                overflow="ellipsis"),
                           title="log", title_align="left", border_style="bright_black"))
    parts.append(Text.assemble(*_key_parts(frame.keys)))
    return Group(*parts)


def _key_parts(keys: bool = True) -> Iterable[tuple[str, str] | str]:
    yield ("keys: ", "bold")
    hints = KEY_HINTS if keys else KEY_HINTS[-1:]
    for i, (key, meaning) in enumerate(hints):
        if i:
            yield "  "
        yield (key, "bold reverse")
        yield f" {meaning}"
    if not keys:
        yield ("  (a/d/p/r/q need stdin to be a terminal)", "dim")


def _label(row: NodeRow, folded: int = 0, hidden: int = 0) -> Text:
    text = Text(no_wrap=True, overflow="ellipsis")
    text.append(f"{row.symbol} ", style="bright_black")
    text.append(row.name, style="bold" if row.status == Status.RUNNING else "")
    text.append(f" [{STATUS_WORD[row.status]}]", style=STATUS_STYLE[row.status])
    if row.feedback:
        text.append(f" {row.feedback}", style="italic bright_black")
    if folded:
        text.append(f"  (+{folded} node{'s' if folded > 1 else ''})", style="dim")
    if hidden:
        text.append(f"  (+{hidden} idle node{'s' if hidden > 1 else ''} hidden)", style="dim")
    return text


FOLD_MODES = ("all", "fold idle subtrees", "running path only")


def fit_tree(row: NodeRow, room: int | None = None) -> tuple[Tree, int]:
    """The least folded rendering of the tree that fits `room` lines, and its
    line count (the most folded one when none fits)."""
    tree, used = _tree_in_mode(row, 0)
    for mode in range(1, len(FOLD_MODES)):
        if room is None or used <= room:
            break
        tree, used = _tree_in_mode(row, mode)
    return tree, used


def _tree_in_mode(row: NodeRow, mode: int) -> tuple[Tree, int]:
    tree = Tree(_label(row), guide_style="bright_black")
    return tree, 1 + _add_children(tree, row, mode)


def render_tree(row: NodeRow, room: int | None = None) -> Tree:
    """The tree with statuses; folded to fit `room` lines when given (see fit_tree)."""
    return fit_tree(row, room)[0]


def _add_children(branch: Tree, row: NodeRow, mode: int) -> int:
    """Add `row`'s children under `branch` in fold `mode`; returns the lines added."""
    lines = 0
    if mode == 2:
        shown = [c for c in row.children if c.running_inside()]
        hidden = sum(c.size() for c in row.children if not c.running_inside())
        if hidden:
            branch.label = _label(row, hidden=hidden)
    else:
        shown = list(row.children)
    for child in shown:
        if mode == 1 and child.children and not child.running_inside():
            branch.add(_label(child, folded=child.size() - 1))
            lines += 1
            continue
        sub = branch.add(_label(child))
        lines += 1 + _add_children(sub, child, mode)
    return lines


@dataclass
class TickMeter:
    """A RunView wrapper that measures the tick loop's rate (benchmarks and tests):
    time from `start` to `stop` and the ticks in between, excluding setup."""

    inner: RunView
    started: float = 0.0
    last_tick: float = 0.0
    ticks: int = 0
    durations: list[float] = field(default_factory=list)

    def start(self, root: Any, ctx: Any) -> None:
        self.inner.start(root, ctx)
        self.started = time.perf_counter()

    def tick(self, root: Any, ctx: Any) -> None:
        t0 = time.perf_counter()
        self.inner.tick(root, ctx)
        self.last_tick = time.perf_counter()
        self.durations.append(self.last_tick - t0)
        self.ticks = ctx.tick

    def line(self, text: str) -> None:
        self.inner.line(text)

    def stop(self) -> None:
        self.inner.stop()

    @property
    def rate(self) -> float:
        """Ticks per second of wall time from start() to the last tick."""
        elapsed = self.last_tick - self.started
        return self.ticks / elapsed if elapsed > 0 else 0.0
