"""Where the bundled Fast Downward driver is installed."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from planning.errors import ToolNotInstalled


def driver_path() -> Path:
    """Fast Downward's `fast-downward.py` as shipped by up-fast-downward.

    Located without importing `up_fast_downward` (which needs unified_planning).
    """
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise ToolNotInstalled("Fast Downward not found: pip install up-fast-downward")
    path = Path(next(iter(spec.submodule_search_locations))) / "downward" / "fast-downward.py"
    if not path.is_file():
        raise ToolNotInstalled(f"Fast Downward driver missing at {path}")
    return path
