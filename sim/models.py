"""AbeSim's knowledge of its object types and where their vendored models are.

`vendor/abesim/objectknowledge.json` is AbeSim's own table of 375 types: the
URDF of each, whether it is immobile, and `fn` flags and parameters (which
links hold things and how high, which links open and to what angle, which
turn). The simulation builds a kind from its URDF when the model is vendored
and keeps its primitive shape otherwise; scene files take a type's flags from
here. Plain Python (no pybullet), read once per process.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

VENDOR = Path(__file__).resolve().parent.parent / "vendor" / "abesim"
KNOWLEDGE_PATH = VENDOR / "objectknowledge.json"
ROBOT_KINDS = frozenset({"Abe", "Bea"})


@dataclass(frozen=True)
class TypeKnowledge:
    """One AbeSim type: its model file (None when not vendored), mobility, `fn` data."""

    kind: str
    urdf: Path | None
    immobile: bool
    fn: dict[str, Any] = field(default_factory=dict)

    @property
    def flags(self) -> dict[str, bool]:
        """The boolean `fn` entries (`canContain`, `graspable`, `clopenable`, ...)."""
        return {k: v for k, v in self.fn.items() if isinstance(v, bool)}

    def section(self, name: str) -> dict[str, Any]:
        """A parameter block of `fn` (`containment`, `clopening`, `turning`), or {}."""
        value = self.fn.get(name)
        return value if isinstance(value, dict) else {}


@lru_cache(maxsize=1)
def knowledge() -> dict[str, TypeKnowledge]:
    """Every type AbeSim knows, by type name."""
    entries = json.loads(KNOWLEDGE_PATH.read_text(encoding="utf-8"))
    table: dict[str, TypeKnowledge] = {}
    for entry in entries:
        kind = entry.get("type")
        if not isinstance(kind, str):
            continue
        filename = entry.get("filename")
        urdf = VENDOR / filename if isinstance(filename, str) else None
        fn = entry.get("fn") if isinstance(entry.get("fn"), dict) else {}
        table[kind] = TypeKnowledge(kind, urdf if urdf is not None and urdf.is_file() else None,
                                    bool(entry.get("immobile", False)), fn)
    return table


def type_knowledge(kind: str) -> TypeKnowledge | None:
    return knowledge().get(kind)


def model_path(kind: str) -> Path | None:
    """The vendored URDF of `kind`, or None (the kind keeps a primitive shape)."""
    known = knowledge().get(kind)
    return known.urdf if known is not None else None
