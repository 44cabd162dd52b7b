"""Property tests: any recipe or scene text either loads, or is refused with
`path:line: message` problems; nothing else ever escapes the loader."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from executive.errors import InputError
from executive.inputs.abesim_dump import load_dump
from executive.inputs.recipe import load_recipe
from executive.inputs.scenes import load_scene_file

NAMES = st.sampled_from(["onion", "medium_bowl3", "kitchen_counter", "fridge", "drawer",
                         "cooking_knife", "oven", "ghost", "Onion", "", "a b"])
SCALARS = st.none() | st.booleans() | st.integers(-5, 5000) | st.floats(allow_nan=True) \
    | NAMES | st.text(max_size=12)
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=3)
                      | st.dictionaries(st.text(max_size=8) | NAMES, inner, max_size=3),
                      max_leaves=12)
VERBS = st.sampled_from(["fetch", "pick", "put", "move", "open", "close", "turn_on", "cut",
                         "bake", "wait", "fry"])
FIELDS = st.dictionaries(st.sampled_from(["object", "to", "with", "from", "seconds", "hand",
                                          "strokes", "colour"]), VALUES | NAMES, max_size=4)
STEP = st.builds(lambda verb, fields: {verb: fields}, VERBS, FIELDS) | VALUES
TRIGGER = st.dictionaries(st.sampled_from(["after_step", "in_step", "phase", "at_tick",
                                           "at_seconds", "kind"]),
                          VALUES | st.sampled_from(["carry", "drop", 1, 2]), max_size=3)
RECIPE = st.fixed_dictionaries({"steps": st.lists(STEP, max_size=4)},
                               optional={"name": VALUES, "scene": NAMES | VALUES,
                                         "abort": TRIGGER | st.lists(TRIGGER, max_size=2)})
PROBLEM = re.compile(r"^(?P<path>.+?):(?P<line>\d+): \S")


def _check(load, path: Path) -> None:
    try:
        load(path)
    except InputError as err:
        assert err.problems
        for problem in err.problems:
            match = PROBLEM.match(problem)
            assert match and match["path"] == str(path), problem
            assert int(match["line"]) >= 1


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(RECIPE)
def test_structured_recipes_load_or_say_where(data: dict) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "recipe.yaml"
        path.write_text(yaml.safe_dump(data, allow_unicode=True))
        _check(load_recipe, path)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=400) | st.text(max_size=400).map(str.encode))
def test_any_bytes_as_recipe_or_scene(blob: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for name, load in (("r.yaml", load_recipe), ("s.yaml", load_scene_file),
                           ("d.json", load_dump)):
            path = Path(tmp) / name
            path.write_bytes(blob)
            _check(load, path)


SCENE = st.fixed_dictionaries(
    {"fixtures": st.lists(st.dictionaries(
        st.sampled_from(["name", "kind", "opens", "switchable", "pose", "capacity", "open"]),
        VALUES | NAMES, max_size=5), max_size=3),
     "items": st.lists(st.dictionaries(st.sampled_from(["name", "kind", "at", "properties",
                                                        "store_in"]),
                                       VALUES | NAMES, max_size=5), max_size=3)},
    optional={"robot": VALUES, "name": VALUES})


@settings(max_examples=300, deadline=None)
@given(SCENE)
def test_structured_scenes_load_or_say_where(data: dict) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scene.yaml"
        path.write_text(yaml.safe_dump(data, allow_unicode=True))
        _check(load_scene_file, path)
