"""Which items a later batch of a large cleanup may have made unsafe again.

After its item batches, planning.batches asks whether a later batch undid an
earlier one's work (took the perishable out of a bowl that made a cracker in
it safe in the fridge, freed room in a drawer that an earlier item was put
beside because the drawer was full). Judging every item of the kitchen again
took 0.85 s at 400 items (measured), more than five batches' planner calls.

An item's safety (pddl/kitchen.pddl) reads only the facts of the things that
move with it (its containers up to the fixture, and everything inside its
topmost container: a vessel holds perishables or not) and whether the
fixtures it ranks best have room (the slot facts). So an item known safe
since some batch can be unsafe now only when a later batch changed a fact
naming one of those things, or the slot facts of such a fixture: only these
suspects are judged again. What is not judged here is still judged at the
end: the joined plan's verdict reads the whole kitchen, so a suspect missed
here costs a failed verdict, never a kitchen called safe that is not.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping, Sequence

from planning.problem import (
    SLOT_PREDICATES,
    Atom,
    better_places,
    outermost_below,
    what_rests_where,
    with_contents,
)

_NOT_READ = ("in-scope",)  # a batch's own scope: no item's safety reads it


class ChangeLog:
    """When the facts naming each object last changed (a batch's number, from 1)
    and since when each item is known safe (0: the state the planning began
    from, if its caller judged it there)."""

    def __init__(self, ranks: Mapping[str, Sequence[Atom]], stops: Collection[str]) -> None:
        self._ranks = ranks  # each item's rank facts (static)
        self._stops = stops  # the fixtures and floors: nothing above them moves
        self._changed: dict[str, int] = {}
        self._slots_changed: dict[str, int] = {}
        self._safe_since: dict[str, int] = {}

    def record(self, before: frozenset[Atom], after: frozenset[Atom], batch: int) -> None:
        """What batch number `batch` changed, from `before` to `after`."""
        for atom in before ^ after:
            if atom[0] in _NOT_READ:
                continue
            into = self._slots_changed if atom[0] in SLOT_PREDICATES else self._changed
            for name in atom[1:]:
                into[name] = batch

    def known_safe(self, items: Iterable[str], batch: int) -> None:
        """`items` were judged safe after batch number `batch`."""
        for x in items:
            self._safe_since[x] = batch

    def suspects(self, items: Iterable[str], state: Iterable[Atom]) -> set[str]:
        """Those of `items` that a batch after the one that left them safe may have
        made unsafe, in `state` (the basic facts now). A rank is the last character
        of its predicate's name (rank0..rank3)."""
        parent, children = what_rests_where(state)
        out: set[str] = set()
        for x in items:
            since = self._safe_since.get(x, 0)
            root = outermost_below(x, parent, self._stops)
            # a fact naming what moves with it changed, or a better place's slots
            if any(self._changed.get(y, -1) > since for y in with_contents([root], children)) \
                    or any(self._slots_changed.get(f, -1) > since
                           for f in better_places(self._ranks.get(x, ()), parent.get(root))):
                out.add(x)
        return out

