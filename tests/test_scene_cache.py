"""AbeSim scene files kept between runs (executive.inputs.scene_cache): the same
Scene as a fresh read, read afresh when anything it depends on changes, never
kept when invalid."""

from __future__ import annotations

import pytest

from executive.bundled import SCENES_DIR
from executive.errors import InputError
from executive.inputs.abesim_scene import load_scene_text
from executive.inputs.scene_cache import CACHE_ENV, cached_scene


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    return tmp_path


def _never(*_args):
    raise AssertionError("read again")


def test_a_kept_scene_is_the_scene_a_fresh_read_gives(cache):
    text = (SCENES_DIR / "default.json").read_text()
    fresh = load_scene_text(text, "default.json", "default")
    first = cached_scene(text, "default.json", "default", load_scene_text)
    assert first == fresh and len(list(cache.glob("*.pickle"))) == 1
    again = cached_scene(text, "default.json", "default", _never)  # from the file, not read
    assert again == fresh


def test_another_text_or_name_is_read_afresh(cache):
    text = (SCENES_DIR / "default.json").read_text()
    cached_scene(text, "default.json", "default", load_scene_text)
    reads = []

    def read(*args):
        reads.append(args)
        return load_scene_text(*args)

    moved = text.replace("[0,0,0]", "[0.0,0,0]", 1)
    assert moved != text
    cached_scene(moved, "default.json", "default", read)
    cached_scene(text, "other.json", "other", read)
    assert len(reads) == 2 and len(list(cache.glob("*.pickle"))) == 3


def test_an_invalid_scene_file_is_never_kept(cache):
    for _ in range(2):
        with pytest.raises(InputError):
            cached_scene('[["Fridge"]]', "bad.json", "bad", load_scene_text)
    assert list(cache.glob("*.pickle")) == []


def test_an_unreadable_cache_entry_is_read_afresh(cache):
    text = (SCENES_DIR / "default.json").read_text()
    cached_scene(text, "default.json", "default", load_scene_text)
    (entry,) = cache.glob("*.pickle")
    entry.write_bytes(b"not a pickle")
    assert cached_scene(text, "default.json", "default", load_scene_text) == load_scene_text(
        text, "default.json", "default")
