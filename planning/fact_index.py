"""A set of facts indexed by predicate and by first object, kept per set.

Most of a large kitchen's facts are rank facts (32,000 of 34,000 at 400
items), and most passes over a problem read something else: where things
rest, what the hands hold, where the robot stands, or the facts of a few
objects. Each such pass over the whole set cost 5-10 ms at 400 items, more
beside the ticking simulation, and the first batch of an abort made a dozen
of them (measured). An index is built in one pass and kept for the set it was
built from (a frozenset: the same object, the same facts; planning.kept), so
that the passes that follow read only what they ask for.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from planning.kept import kept_for
from planning.problem import Atom


class FactIndex:
    """The facts of one set, by predicate and by first object."""

    def __init__(self, facts: Iterable[Atom]) -> None:
        self.by_head: dict[str, list[Atom]] = {}
        self.by_first: dict[str, list[Atom]] = {}
        self.bare: list[Atom] = []  # the facts that name no object
        for atom in facts:
            self.by_head.setdefault(atom[0], []).append(atom)
            if len(atom) > 1:
                self.by_first.setdefault(atom[1], []).append(atom)
            else:
                self.bare.append(atom)

    def of(self, *heads: str) -> Iterator[Atom]:
        """The facts of these predicates."""
        for head in heads:
            yield from self.by_head.get(head, ())

    def naming_first(self, names: Iterable[str]) -> Iterator[Atom]:
        """The facts whose first object is one of `names`."""
        for name in names:
            yield from self.by_first.get(name, ())


def index_of(facts: Iterable[Atom]) -> FactIndex:
    """The index of `facts`, built once while the same frozenset is asked about
    (planning.kept; any other collection is indexed each time: it could change)."""
    if not isinstance(facts, frozenset):
        return FactIndex(facts)
    return kept_for(facts, FactIndex)
