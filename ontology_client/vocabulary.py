"""The words every part of the client shares: type names, sources, limits.

They live in one module so that the rules, the sources and the classifier
cannot drift apart on what `perishable` or `ontology` mean, and so that the
mapper can import the type names without loading any data.
"""

from __future__ import annotations

from typing import Final, Literal

#: PDDL types of movable items in the kitchen domain. `unknown` is an item
#: nothing could type: the cleanup sets it down on a counter, and the verdict
#: names it (never safe), so a person looks at it.
ItemType = Literal["perishable", "nonperishable", "utensil", "vessel", "disposable", "unknown"]
#: PDDL types of immobile fixtures in the kitchen domain.
FixtureType = Literal["fridge", "device", "clopenablestorage", "notclopenablestorage", "trash_can"]
#: What a kind can be said to be: an item type, a fixture type, or `not_an_item`
#: (furniture, structure, a plant in a pot, a person, a robot).
KindType = Literal[
    "perishable", "nonperishable", "utensil", "vessel", "disposable", "unknown",
    "fridge", "device", "clopenablestorage", "notclopenablestorage", "trash_can",
    "not_an_item",
]  # fmt: skip
#: Where a decision came from (the run report's `source`): `properties` (the
#: scene's or AbeSim's flags), `ontology` (the shipped WordNet and its rules),
#: `endpoint` / `cache` (a SPARQL endpoint, live or from disk), `default`
#: (nothing typed it: the type is `unknown`).
Source = Literal["properties", "ontology", "endpoint", "cache", "default"]

ITEM_TYPES: Final[tuple[ItemType, ...]] = (
    "perishable",
    "nonperishable",
    "utensil",
    "vessel",
    "disposable",
    "unknown",
)
FIXTURE_TYPES: Final[tuple[FixtureType, ...]] = (
    "fridge",
    "device",
    "clopenablestorage",
    "notclopenablestorage",
    "trash_can",
)
NOT_AN_ITEM: Final = "not_an_item"
UNKNOWN: Final = "unknown"
KIND_TYPES: Final[tuple[KindType, ...]] = (*ITEM_TYPES, *FIXTURE_TYPES, "not_an_item")
SOURCES: Final[tuple[Source, ...]] = ("properties", "ontology", "endpoint", "cache", "default")

#: A SPARQL endpoint call is abandoned after this long (seconds).
DEFAULT_DEADLINE_S: Final = 2.0
#: How long an endpoint's answer is reused from the disk cache: a week.
DEFAULT_CACHE_TTL_S: Final = 7 * 24 * 3600.0

# Characters an IRIREF may not contain (SPARQL 1.1 grammar, rule 139), plus
# the percent sign so that already-encoded text is not double-decoded.
_IRI_FORBIDDEN: Final = frozenset('<>"{}|^`\\% ') | frozenset(chr(c) for c in range(0x21))


def iri_ref(iri: str) -> str:
    """`<iri>` safe to splice into SPARQL text.

    Names reach query text from scene files, so anything that could close the
    IRI or open a new clause is percent-encoded instead of trusted.
    """
    return "<" + "".join(f"%{ord(c):02X}" if c in _IRI_FORBIDDEN else c for c in iri) + ">"


def string_literal(text: str) -> str:
    """A SPARQL string literal; names come from scene files, so escape what could end it."""
    escaped = (
        text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\r", "\\r")
    )
    return f'"{escaped}"'
