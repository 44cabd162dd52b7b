"""AbeSim scene files, read once per file and code version, across runs.

An AbeSim scene file says where things stand, not what holds what: reading it
lays the scene out in the simulation (sim.survey) and reads containment from
the geometry, 0.35-0.8 s of every run's start (measured: the largest part of
`timings_ms.run_start` after the imports). The result, an immutable Scene,
depends only on the file's text, the name and path it is shown by, the code
that reads it (executive/inputs, sim, world), the AbeSim models (vendor/abesim)
and the Python and pybullet versions; it is kept as a pickle keyed by all of
those, so an edited file, model or reader is read afresh. A file that does
not validate is never kept (its errors are raised each time). A cache that
cannot be read or written is skipped silently: it only saves time.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import pickle
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

from planning.cache_home import cache_home
from world.scene import Scene

CACHE_ENV = "KITCHEN_SCENE_CACHE"  # where read AbeSim scene files are kept between runs
_ROOT = Path(__file__).resolve().parent.parent.parent
_CODE = (_ROOT / "executive" / "inputs", _ROOT / "sim", _ROOT / "world")
_MODELS = _ROOT / "vendor" / "abesim"


def cache_dir() -> Path:
    """`$KITCHEN_SCENE_CACHE`, else the XDG cache home's `kitchen-executive/scenes`."""
    return cache_home("scenes", CACHE_ENV)


@functools.lru_cache(maxsize=1)
def _code_version() -> str:
    """A digest of everything but the file that a read scene depends on: the code
    and the models by size and modification time (as Python's own bytecode cache
    judges a source: reading and hashing them all was 40-70 ms of a run's start)."""
    import pybullet  # (the layout's physics: its API version)

    digest = hashlib.sha256(f"{sys.version}|{pybullet.getAPIVersion()}".encode())
    for folder in _CODE:
        for path in sorted(folder.glob("*.py")):
            st = path.stat()
            digest.update(f"{path}|{st.st_size}|{st.st_mtime_ns}".encode())
    for path in sorted(p for p in _MODELS.rglob("*") if p.is_file()):
        st = path.stat()
        digest.update(f"{path.relative_to(_MODELS)}|{st.st_size}|{st.st_mtime_ns}".encode())
    return digest.hexdigest()


def cached_scene(text: str, shown: str, name: str,
                 read: Callable[[str, str, str], Scene]) -> Scene:
    """`read(text, shown, name)`, or what it gave before for the same text, names,
    code and models."""
    try:
        key = hashlib.sha256(
            f"{_code_version()}|{shown}|{name}|".encode() + text.encode()).hexdigest()[:40]
        path = cache_dir() / f"{key}.pickle"
    except OSError:
        return read(text, shown, name)
    with contextlib.suppress(OSError, pickle.UnpicklingError, EOFError, AttributeError,
                             ImportError, TypeError, ValueError):
        scene = pickle.loads(path.read_bytes())
        if isinstance(scene, Scene):
            return scene
    scene = read(text, shown, name)  # (InputError: not kept)
    with contextlib.suppress(OSError, pickle.PicklingError, TypeError, AttributeError):
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".scene-")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump(scene, f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, path)  # whole or not at all: a run reading it meanwhile is safe
        finally:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    return scene
