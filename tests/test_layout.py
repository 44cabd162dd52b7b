"""The repository's shape: `pddl/` is data, and `import pddl` is the library."""

from __future__ import annotations

from pathlib import Path

import pddl

ROOT = Path(__file__).resolve().parent.parent


def test_import_pddl_is_the_library_not_our_folder() -> None:
    location = Path(pddl.__file__).resolve()
    assert ROOT / "pddl" not in location.parents
    assert hasattr(pddl, "parse_domain") and hasattr(pddl, "parse_problem")


def test_pddl_folder_is_data_only() -> None:
    assert not (ROOT / "pddl" / "__init__.py").exists()
    assert (ROOT / "pddl" / "kitchen.pddl").is_file()
