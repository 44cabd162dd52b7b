"""AbeSim's own knowledge of its object types: the `fn` flags the mapper reads first.

The paper types an object from the simulator's properties before asking any
ontology, because they describe this very kind (`canCut` makes a utensil
whatever it is called). AbeSim states them per type in `objectknowledge.json`
(vendored under `vendor/abesim/`, BSD 2-Clause); a scene's own flags for an
item override them.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Final

#: The vendored file, from the repository root (see vendor/abesim/ORIGIN.md).
KNOWLEDGE_PATH: Final = (
    Path(__file__).resolve().parents[1] / "vendor" / "abesim" / "objectknowledge.json"
)


@cache
def knowledge(path: Path = KNOWLEDGE_PATH) -> Mapping[str, Mapping[str, bool]]:
    """`{type: {flag: True, ..., "immobile": bool}}`: each type's true `fn` flags.

    Only flags that are literally true count: `fn` also holds dictionaries of
    tuning values, which are not capabilities. A missing file means no
    simulator knowledge (an installed copy without the vendor folder).
    """
    try:
        entries = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return {}
    out: dict[str, dict[str, bool]] = {}
    for entry in entries:
        flags = {k: True for k, v in (entry.get("fn") or {}).items() if v is True}
        if entry.get("immobile") is True:
            flags["immobile"] = True
        out[entry["type"]] = flags
    return out


def flags_for(kind: str) -> Mapping[str, bool]:
    """AbeSim's flags for a kind named exactly as an AbeSim type, else none."""
    return knowledge().get(kind, {})
