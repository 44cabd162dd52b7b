"""Where a scene comes from: a bundled name, a file in any accepted format
(YAML scene, AbeSim scene file, AbeSim world dump), or a mapping inlined in
a recipe. The one place that picks the format, so every command accepts the
same scenes: `.json` holding a list is an AbeSim scene file, holding an
object a world dump; anything else is read as YAML."""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from executive.bundled import SCENES_DIR
from executive.errors import InputError
from executive.inputs.abesim_dump import load_dump_text
from executive.inputs.abesim_scene import load_scene_text
from executive.inputs.scene_cache import cached_scene
from executive.inputs.validation import describe, quote
from executive.inputs.yaml_lines import LineDict, YamlSyntaxError, load_yaml
from executive.inputs.yaml_scene import parse_scene
from world.scene import Scene

SCENE_SUFFIXES = (".yaml", ".json")


def bundled_scene_names() -> list[str]:
    return sorted(p.stem for p in SCENES_DIR.iterdir() if p.suffix in SCENE_SUFFIXES)


def bundled_scene_path(name: str) -> Path | None:
    for suffix in SCENE_SUFFIXES:
        candidate = SCENES_DIR / f"{name}{suffix}"
        if candidate.is_file():
            return candidate
    return None


def load_scene_file(path: Path) -> Scene:
    """Read and validate a scene file (YAML, an AbeSim scene file or world dump in
    JSON); raise InputError listing every problem. A file read before and unchanged
    since gives the same (immutable) Scene again: an AbeSim scene file is laid out
    in the simulation once to read what holds what, which costs 0.1-0.2 s."""
    try:
        stat = path.stat()
    except OSError:
        return _load_scene_file(path)
    return _cached_scene(str(path.resolve()), stat.st_mtime_ns, stat.st_size, str(path))


@functools.lru_cache(maxsize=32)
def _cached_scene(resolved: str, mtime_ns: int, size: int, shown: str) -> Scene:
    return _load_scene_file(Path(shown))


def _load_scene_file(path: Path) -> Scene:
    shown = str(path)
    if path.suffix.lower() == ".json":
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise InputError([f"{shown}:1: cannot read scene file: {err.strerror or err}"]
                             ) from err
        except UnicodeDecodeError as err:
            raise InputError([f"{shown}:1: scene file is not UTF-8 text"]) from err
        if text.lstrip().startswith("["):  # laid out to be read: kept between runs
            return cached_scene(text, shown, path.stem, load_scene_text)
        return load_dump_text(text, shown, path.stem)
    try:
        data = load_yaml(path)
    except OSError as err:
        raise InputError([f"{shown}:1: cannot read scene file: {err.strerror or err}"]) from err
    except YamlSyntaxError as err:
        raise InputError([f"{shown}:{err.line}: {err.message}"]) from err
    return parse_scene(data, shown, default_line=1)


def resolve_scene(ref: Any, base_dir: Path, path: str, line: int) -> Scene:
    """A recipe's `scene:` value: bundled name, relative/absolute path, or inline mapping."""
    if isinstance(ref, LineDict | dict):
        return parse_scene(ref, path, default_line=line)
    if not isinstance(ref, str) or not ref:
        raise InputError([f"{path}:{line}: scene must be a bundled scene name, a path or a "
                          f"mapping, found {describe(ref)}"])
    bundled = bundled_scene_path(ref) if "/" not in ref and not ref.endswith(
        (".yaml", ".yml", ".json")) else None
    if bundled is not None:
        return load_scene_file(bundled)
    candidate = Path(ref)
    if not candidate.is_absolute():
        candidate = base_dir / candidate
    if not candidate.is_file():
        names = ", ".join(bundled_scene_names())
        raise InputError([f"{path}:{line}: scene {quote(ref)} is neither a bundled scene "
                          f"({names}) nor a file"])
    return load_scene_file(candidate)
