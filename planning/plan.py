"""A plan: ground actions as Fast Downward writes them and VAL reads them."""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

_COST = re.compile(r";\s*cost\s*=\s*(\d+)")


@dataclass(frozen=True)
class PlanAction:
    """One ground action, e.g. `PlanAction("put-right", ("medium_bowl3", "kitchen_counter"))`."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"

    def to_json(self) -> list[object]:
        """The run report's form: `["move", ["onion", "kitchen_counter", "fridge"]]`."""
        return [self.name, list(self.args)]

    @classmethod
    def parse(cls, text: str) -> PlanAction:
        """`(move onion kitchen_counter fridge)` -> PlanAction; names are lowercased
        because PDDL is case-insensitive and the planner lowercases them."""
        inner = text.strip()
        if not (inner.startswith("(") and inner.endswith(")")):
            raise ValueError(f"not a ground action: {text!r}")
        words = inner[1:-1].lower().split()
        if not words:
            raise ValueError(f"empty action: {text!r}")
        return cls(words[0], tuple(words[1:]))


def parse_plan(text: str) -> tuple[list[PlanAction], int | None]:
    """Actions and cost (None when not stated) of a plan file's text."""
    actions: list[PlanAction] = []
    cost: int | None = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line:
            continue
        if line.startswith(";"):
            m = _COST.match(line)
            if m:
                cost = int(m.group(1))
            continue
        actions.append(PlanAction.parse(line))
    return actions, cost


def format_plan(actions: Iterable[PlanAction]) -> str:
    """Plan file text, one action a line (what VAL reads)."""
    return "".join(f"{a}\n" for a in actions)
