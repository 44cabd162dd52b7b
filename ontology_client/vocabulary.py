"""The words every part of the client shares: namespaces, type names, sources.

They live in one module so that the queries, the graph source and the
classifier cannot drift apart on what `dbc:`, `perishable` or `ontology`
mean, and so that the mapper can import the type names without loading
rdflib.
"""

from __future__ import annotations

from typing import Final, Literal

DBR: Final = "http://dbpedia.org/resource/"
DBC: Final = "http://dbpedia.org/resource/Category:"
DBO: Final = "http://dbpedia.org/ontology/"
DCTERMS: Final = "http://purl.org/dc/terms/"
RDFS: Final = "http://www.w3.org/2000/01/rdf-schema#"

#: PDDL types of movable items in the kitchen domain.
ItemType = Literal["perishable", "nonperishable", "utensil", "vessel", "disposable"]
#: PDDL types of immobile fixtures in the kitchen domain.
FixtureType = Literal["fridge", "device", "clopenablestorage", "notclopenablestorage", "trash_can"]
#: What a category query can say a kind is: a movable item type, or `device`
#: (an appliance; a fixture type, so only for kinds the scene does not move).
KindType = Literal["perishable", "nonperishable", "utensil", "vessel", "disposable", "device"]
#: Where a decision came from (the run report's `source`, see CONTRACT.md).
Source = Literal["properties", "ontology", "endpoint", "cache", "default"]

ITEM_TYPES: Final[tuple[ItemType, ...]] = (
    "perishable",
    "nonperishable",
    "utensil",
    "vessel",
    "disposable",
)
FIXTURE_TYPES: Final[tuple[FixtureType, ...]] = (
    "fridge",
    "device",
    "clopenablestorage",
    "notclopenablestorage",
    "trash_can",
)
KIND_TYPES: Final[tuple[KindType, ...]] = (*ITEM_TYPES, "device")
SOURCES: Final[tuple[Source, ...]] = ("properties", "ontology", "endpoint", "cache", "default")

#: A SPARQL endpoint call is abandoned after this long (seconds).
DEFAULT_DEADLINE_S: Final = 2.0
#: How long an endpoint's answer is reused from the disk cache: a week.
DEFAULT_CACHE_TTL_S: Final = 7 * 24 * 3600.0


def resource_iri(name: str) -> str:
    """The DBpedia resource IRI for a local name such as `Chef's_knife`."""
    return DBR + name


def category_iri(name: str) -> str:
    """The DBpedia category IRI for a local name such as `Edible_fruits`."""
    return DBC + name


def is_category(iri: str) -> bool:
    """Categories share the resource namespace in DBpedia, so test the longer prefix."""
    return iri.startswith(DBC)


def local_name(iri: str) -> str:
    """`http://dbpedia.org/resource/Banana` -> `Banana` (categories lose `Category:`)."""
    if iri.startswith(DBC):
        return iri[len(DBC) :]
    if iri.startswith(DBR):
        return iri[len(DBR) :]
    raise ValueError(f"not a DBpedia resource or category IRI: {iri!r}")


def curie(iri: str) -> str:
    """The short form the report shows as evidence: `dbc:Edible_fruits`, `dbr:Banana`."""
    if iri.startswith(DBC):
        return "dbc:" + iri[len(DBC) :]
    if iri.startswith(DBR):
        return "dbr:" + iri[len(DBR) :]
    return iri


# Characters an IRIREF may not contain (SPARQL 1.1 grammar, rule 139), plus
# the percent sign so that already-encoded text is not double-decoded.
_IRI_FORBIDDEN: Final = frozenset('<>"{}|^`\\% ') | frozenset(chr(c) for c in range(0x21))


def iri_ref(iri: str) -> str:
    """`<iri>` safe to splice into SPARQL text.

    Names reach query text from scene files, so anything that could close the
    IRI or open a new clause is percent-encoded instead of trusted.
    """
    return "<" + "".join(f"%{ord(c):02X}" if c in _IRI_FORBIDDEN else c for c in iri) + ">"
