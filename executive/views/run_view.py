"""How a run shows itself while it runs.

The runner talks to one RunView: `start` once the tree and context exist,
`tick` after every tick (a view throttles itself), `line` for each log line
and tree snapshot text, `stop` at the end whatever happened. PlainView prints
lines; a live terminal view (executive.views.live_view) draws the tree in place.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, TextIO


class RunView(Protocol):
    def start(self, root: Any, ctx: Any) -> None: ...

    def tick(self, root: Any, ctx: Any) -> None: ...

    def line(self, text: str) -> None: ...

    def stop(self) -> None: ...


class PlainView:
    """One line per event: for logs, CI and pipes."""

    def __init__(self, echo: Callable[[str], None] | None = print) -> None:
        self.echo = echo

    def start(self, root: Any, ctx: Any) -> None:
        pass

    def tick(self, root: Any, ctx: Any) -> None:
        pass

    def line(self, text: str) -> None:
        if self.echo is not None:
            self.echo(text)

    def stop(self) -> None:
        pass


class FanOutView:
    """Several views as one: the terminal's, plus Groot2, the .btlog file and
    the Zenoh tree feed when asked. A view that fails to stop does not keep
    the others from stopping."""

    def __init__(self, views: list[RunView]) -> None:
        self.views = list(views)

    def add(self, view: RunView) -> None:
        self.views.append(view)

    def start(self, root: Any, ctx: Any) -> None:
        for view in self.views:
            view.start(root, ctx)

    def tick(self, root: Any, ctx: Any) -> None:
        for view in self.views:
            view.tick(root, ctx)

    def line(self, text: str) -> None:
        for view in self.views:
            view.line(text)

    def stop(self) -> None:
        errors: list[BaseException] = []
        for view in self.views:
            try:
                view.stop()
            except Exception as err:
                errors.append(err)
        if errors:
            raise errors[0]


def isatty(stream: TextIO | Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False

