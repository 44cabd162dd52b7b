"""Scene names as written (`kitchenCounter`, `mediumBowl3`) and the PDDL names
the planner sees. Fast Downward lowercases every name, so a plan could not
name a camelCase object; each world gets a one-to-one table instead, made at
the planning face and undone on everything it returns (actions, scope, words).
A scene whose names are already lowercase PDDL names maps to itself.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import replace

from planning.domain import FLOOR, LEVEL_PREFIX
from planning.plan import PlanAction
from world.state import WorldState

_PDDL_NAME = re.compile(r"^[a-z][a-z0-9_-]*$")
_RESERVED = {FLOOR, "object", "either"}
_TOKEN = re.compile(r"[A-Za-z][A-Za-z0-9_-]*")


def _usable(name: str) -> bool:
    return bool(_PDDL_NAME.match(name)) and name not in _RESERVED and not name.startswith(
        LEVEL_PREFIX)


class PddlNames:
    """The one-to-one table between a world's scene names and PDDL names."""

    def __init__(self, names: Iterable[str]) -> None:
        ordered = sorted(set(names))
        self.to_pddl: dict[str, str] = {n: n for n in ordered if _usable(n)}
        taken = set(self.to_pddl)
        for name in ordered:
            if name in self.to_pddl:
                continue
            base = re.sub(r"[^a-z0-9_-]", "_", name.lower())
            if not base[:1].isalpha():
                base = "o_" + base
            if not _usable(base):
                base = f"{base}_x"
            candidate, k = base, 2
            while candidate in taken:
                candidate, k = f"{base}-{k}", k + 1
            self.to_pddl[name] = candidate
            taken.add(candidate)
        self.to_scene: dict[str, str] = {p: s for s, p in self.to_pddl.items()}
        self.identity = all(s == p for s, p in self.to_pddl.items())

    @classmethod
    def of_world(cls, world: WorldState) -> PddlNames:
        return cls([*world.items, *world.fixtures])

    def pddl(self, name: str) -> str:
        return self.to_pddl.get(name, name)

    def scene(self, name: str) -> str:
        return self.to_scene.get(name, name)

    def world(self, world: WorldState) -> WorldState:
        """The same world under PDDL names."""
        if self.identity:
            return world
        p = self.pddl
        items = {p(n): replace(s, name=p(n), at=None if s.at is None else p(s.at))
                 for n, s in world.items.items()}
        fixtures = {p(n): replace(s, name=p(n), unfit=tuple(p(x) for x in s.unfit))
                    for n, s in world.fixtures.items()}
        robot = replace(world.robot, at=_opt(p, world.robot.at), left=_opt(p, world.robot.left),
                        right=_opt(p, world.robot.right))
        return WorldState(world.sim_time, robot, items, fixtures)

    def keys(self, mapping: Mapping[str, str] | None, values: bool = False
             ) -> dict[str, str] | None:
        """A name-keyed mapping under PDDL names (and its values too, with `values`)."""
        if mapping is None:
            return None
        return {self.pddl(k): (self.pddl(v) if values else v) for k, v in mapping.items()}

    def actions(self, actions: Iterable[PlanAction]) -> list[PlanAction]:
        """A plan under scene names."""
        return [PlanAction(a.name, tuple(self.scene(x) for x in a.args)) for a in actions]

    def text(self, line: str) -> str:
        """Words for a person (notes, explanations), each token that is a PDDL name put
        back as the scene writes it. Verdicts do not rely on this: a word that happens
        to equal a renamed object ("fridge" for an object `Fridge`) would change too,
        so safety.violations words them from the names themselves."""
        if self.identity:
            return line
        return _TOKEN.sub(lambda m: self.to_scene.get(m.group(0), m.group(0)), line)


def _opt(rename: Callable[[str], str], name: str | None) -> str | None:
    return None if name is None else rename(name)
