"""Tree snapshots at the moments that tell the abort story: start, the tick the
abort lands, after preemption, with the cleanup inserted, and at the end.

Each is printed (unicode, with statuses) and, with a directory, written as
text, as Graphviz dot and, where Graphviz is installed, as PNG and SVG.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import py_trees

from executive.views.tree_picture import tree_to_dot


@dataclass
class TreeSnapshots:
    root: py_trees.behaviour.Behaviour
    directory: Path | None = None
    echo: Callable[[str], None] | None = print
    taken: list[tuple[str, str]] = field(default_factory=list)
    files: list[str] = field(default_factory=list)

    def take(self, label: str, tick: int) -> str:
        text = py_trees.display.unicode_tree(self.root, show_status=True)
        self.taken.append((label, text))
        if self.echo is not None:
            self.echo(f"── tree at {label} (tick {tick}) ──\n{text}")
        if self.directory is not None:
            self._write(label, text, tick)
        return text

    def _write(self, label: str, text: str, tick: int) -> None:
        assert self.directory is not None
        self.directory.mkdir(parents=True, exist_ok=True)
        stem = f"{len(self.taken):02d}-{re.sub(r'[^a-z0-9]+', '-', label.lower()).strip('-')}"
        txt = self.directory / f"{stem}.txt"
        txt.write_text(text, encoding="utf-8")
        dot_source = tree_to_dot(self.root, f"{label} (tick {tick})")
        dot_file = self.directory / f"{stem}.dot"
        dot_file.write_text(dot_source, encoding="utf-8")
        self.files += [str(txt), str(dot_file)]
        dot = shutil.which("dot")
        if dot is None:
            return
        for fmt in ("png", "svg"):
            out = self.directory / f"{stem}.{fmt}"
            try:
                subprocess.run([dot, f"-T{fmt}", str(dot_file), "-o", str(out)],
                               check=True, capture_output=True, timeout=20)
                self.files.append(str(out))
            except (subprocess.SubprocessError, OSError):
                pass
