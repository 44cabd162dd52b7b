"""What a cut or a peel makes, by name and kind: plain data shared by the recipe (which
knows at load what each step will make, so that classification is done before the
run) and the simulation (which makes the bodies).

- A cut of `n` strokes turns an item into `n` pieces of the same kind: each stroke
  cuts one piece off, the last stroke leaves the last one, and the item itself is gone.
  The pieces are named after it: `onion_piece_1` .. `onion_piece_4`, or in AbeSim's
  camelCase (`redOnionPiece1`) when the item's name has capitals.
- A peel leaves the item, peeled, and its peel: an item of kind `<Kind>Peel`
  (AbeSim's `OnionPeel`, `CarrotPeel`, ...; the knowledge types it as waste), named
  `onion_peel` / `redOnionPeel`.

A name already taken gets a number: `onion_peel_2`, `redOnionPeel2`.
"""

from __future__ import annotations

from collections.abc import Iterable

from world.scene import ItemSpec

#: The property a peeled item has (a simulator flag, like AbeSim's `fn` flags).
PEELED = "peeled"


def _camel(name: str) -> bool:
    return any(ch.isupper() for ch in name)


def _free(base: str, camel: bool, taken: set[str]) -> str:
    if base not in taken:
        return base
    n = 2
    while True:
        name = f"{base}{n}" if camel else f"{base}_{n}"
        if name not in taken:
            return name
        n += 1


def piece_names(item: str, count: int, taken: Iterable[str]) -> list[str]:
    """The names of the `count` pieces a cut of `item` makes, none in `taken`."""
    used = set(taken)
    camel = _camel(item)
    names: list[str] = []
    for i in range(1, count + 1):
        base = f"{item}Piece{i}" if camel else f"{item}_piece_{i}"
        name = _free(base, camel, used)
        used.add(name)
        names.append(name)
    return names


def peel_name(item: str, taken: Iterable[str]) -> str:
    camel = _camel(item)
    return _free(f"{item}Peel" if camel else f"{item}_peel", camel, set(taken))


def peel_kind(kind: str) -> str:
    """`Onion` -> `OnionPeel` (AbeSim's name for what peeling an onion leaves)."""
    return f"{kind}Peel"


def pieces_of(item: ItemSpec, count: int, taken: Iterable[str]) -> tuple[ItemSpec, ...]:
    """The pieces a cut of `item` in `count` strokes makes (where they rest is the sim's)."""
    return tuple(ItemSpec(name, item.kind, at="", properties=dict(item.properties),
                          origin=item.name)
                 for name in piece_names(item.name, count, taken))


def peel_of(item: ItemSpec, taken: Iterable[str]) -> ItemSpec:
    """The peel a peel of `item` leaves."""
    return ItemSpec(peel_name(item.name, taken), peel_kind(item.kind), at="", origin=item.name)
