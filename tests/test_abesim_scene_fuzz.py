"""Property test: any AbeSim scene file (a JSON list of entries) either loads, or
is refused with `path: entry N: message` (or `path:line:` for broken JSON,
`path: message` for the file as a whole); nothing else escapes the loader."""

from __future__ import annotations

import json
import re
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from executive.errors import InputError
from executive.inputs.scenes import load_scene_file

TYPES = st.sampled_from(["KitchenCounter", "Fridge", "Oven", "KitchenCabinet", "Onion",
                         "MediumBowl", "CookingKnife", "Abe", "Bea", "Chair", "Table",
                         "Floor", "Fridgeee", "", "TrashCan"])
NAMES = st.sampled_from(["counter", "fridge", "onion", "bowl", "knife", "abe", "bea", "x", ""])
NUMBER = st.floats(-6, 6, allow_nan=False) | st.integers(-6, 6)
JUNK = st.none() | st.booleans() | st.text(max_size=6) | st.floats(allow_nan=True) \
    | st.lists(st.integers(), max_size=5) | st.dictionaries(st.text(max_size=4),
                                                            st.integers(), max_size=2)
POSITION = st.lists(NUMBER, min_size=3, max_size=3) | JUNK
ORIENTATION = st.sampled_from([[0, 0, 0, 1], [0, 0, 1, 0], [0, 0, -0.707, 0.707]]) | JUNK
ENTRY = st.builds(lambda *parts: list(parts), TYPES | JUNK, NAMES | JUNK, POSITION,
                  ORIENTATION) | st.builds(
    lambda *parts: list(parts), TYPES, NAMES, POSITION, ORIENTATION,
    st.fixed_dictionaries({}, optional={"jointPositions": st.dictionaries(
        st.text(max_size=5), NUMBER | JUNK, max_size=2)}) | JUNK) | JUNK
# Always somewhere to stand things, so some examples get as far as the physics.
COUNTER = ["KitchenCounter", "counter", [0, -4.5, 0.1], [0, 0, 0, 1]]
SCENE = st.lists(ENTRY, max_size=5).map(lambda entries: [COUNTER, *entries]) \
    | st.lists(ENTRY, max_size=4) | JUNK
PROBLEM = re.compile(r"^(?P<path>.+?)(:(?P<line>\d+)|: entry (?P<entry>\d+))?: \S")


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SCENE)
def test_fuzzed_scene_files_load_or_say_which_entry(data: object) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scene.json"
        text = json.dumps(data)
        if not text.startswith("["):
            text = "[" + text  # keep it a scene file, broken: a JSON error with its line
        path.write_text(text)
        try:
            scene = load_scene_file(path)
        except InputError as err:
            assert err.problems
            for problem in err.problems:
                match = PROBLEM.match(problem)
                assert match and match["path"] == str(path), problem
                if match["entry"] is not None and isinstance(data, list):
                    assert 1 <= int(match["entry"]) <= len(data), problem
            return
        assert scene.fixtures and scene.robot.at in {f.name for f in scene.fixtures}
