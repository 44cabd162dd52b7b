"""Every behaviour of the tree takes its run context in setup(), and says so
clearly when it is not given one (as py_trees' own behaviours do)."""

from __future__ import annotations

from pathlib import Path

import pytest

from executive.inputs.recipe import load_recipe
from executive.requests.abort_sources import AbortQueue
from executive.tree import build_tree

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("recipe", sorted((ROOT / "recipes").glob("*.yaml")),
                         ids=lambda p: p.stem)
def test_every_behaviour_refuses_a_setup_without_context(recipe: Path) -> None:
    root = build_tree(load_recipe(recipe), AbortQueue())
    ours = [n for n in root.iterate() if type(n).__module__.startswith("behaviours.")]
    assert len(ours) > 5
    for node in ours:
        with pytest.raises(TypeError, match=r"setup\(\) needs context=RunContext, got nothing"):
            node.setup()
        with pytest.raises(TypeError, match=r"got dict"):
            node.setup(context={})
