"""Which view a run gets: the live terminal view on a terminal, PlainView
elsewhere. Its own module so that the live view (and rich) is imported only
for a terminal, and neither view module imports the other back."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any, TextIO

from executive.views.run_view import PlainView, RunView, isatty


def choose_view(echo: Callable[[str], None] | None, stream: TextIO | Any = None,
                keys: bool = True) -> RunView:
    """LiveView on a real terminal, PlainView for pipes, files, CI and TERM=dumb.

    `stream` defaults to sys.stdout, looked up at call time (pytest and
    redirections replace it). `keys`: whether the a/d/q keys work (the CLI
    passes `sys.stdin.isatty()`), so the screen does not promise dead keys.
    The live view (and rich) is imported only for a terminal: 50 ms of the run's
    start otherwise (measured)."""
    stream = sys.stdout if stream is None else stream
    if isatty(stream) and os.environ.get("TERM", "") != "dumb":
        from rich.console import Console

        from executive.views.live_view import LiveView

        return LiveView(echo, console=Console(file=stream), keys=keys)
    return PlainView(echo)
