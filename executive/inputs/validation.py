"""A collector of input problems, each tied to a file and a line."""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from executive.errors import InputError
from executive.inputs.yaml_lines import LineDict, LineList


@dataclass
class Problems:
    path: str
    messages: list[str] = field(default_factory=list)

    def add(self, line: int, message: str) -> None:
        self.messages.append(f"{self.path}:{line}: {clip(message)}")

    def raise_if_any(self) -> None:
        if self.messages:
            raise InputError(self.messages)


def line_of(container: Any, key: Any, default: int = 1) -> int:
    """The line of `key` inside a LineDict/LineList, or of the container itself."""
    if isinstance(container, LineDict | LineList):
        return container.line_of(key)
    return default


def own_line(value: Any, default: int) -> int:
    return getattr(value, "line", default) or default


QUOTE_LIMIT = 200  # characters of rejected input an error message repeats


def quote(value: Any, limit: int = QUOTE_LIMIT) -> str:
    """`repr` of rejected input, cut to about `limit` characters: an error must
    say what it found without echoing a whole file (a `scene:` naming
    /etc/passwd) back to the terminal or over the socket."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text) - limit} more characters)"


def clip(message: str, limit: int = 2 * QUOTE_LIMIT) -> str:
    """The last guard for messages that repeat input through a plain `!r`
    (a 10,000-character field name): cut, and say so."""
    return message if len(message) <= limit else f"{message[:limit]}... (cut)"


def describe(value: Any) -> str:
    """Name a YAML value's shape for 'expected X, found Y' messages."""
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, int | float):
        return f"a number ({value})"
    if isinstance(value, str):
        return f"the text {quote(value)}"
    return type(value).__name__


def did_you_mean(name: str, candidates: Iterable[str], n: int = 3) -> str:
    """' (did you mean 'a' or 'b'?)' with the closest candidates, or ''.

    Case is ignored when comparing, so `cookingknife` finds `cookingKnife`.
    """
    pool = sorted(set(candidates))
    by_lower: dict[str, str] = {}
    for c in pool:
        by_lower.setdefault(c.lower(), c)
    close = difflib.get_close_matches(name.lower(), list(by_lower), n=n, cutoff=0.6)
    if not close:
        return ""
    shown = [repr(by_lower[c]) for c in close]
    return " (did you mean " + (shown[0] if len(shown) == 1 else
                                ", ".join(shown[:-1]) + " or " + shown[-1]) + "?)"
