"""Where the product keeps what it can rebuild (parsed domains, laid-out scenes)
between runs: one rule for every cache, so a user moves them all one way."""

from __future__ import annotations

import os
from pathlib import Path


def cache_home(kind: str, env: str) -> Path:
    """`$<env>` when set, else the XDG cache home's `kitchen-executive/<kind>`."""
    chosen = os.environ.get(env, "").strip()
    if chosen:
        return Path(chosen).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME", "").strip()
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "kitchen-executive" / kind
