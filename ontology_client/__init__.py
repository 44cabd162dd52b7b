"""Classification of kitchen object kinds for the cleanup planner.

`Classifier.classify(kind, properties)` types a kind as the kitchen domain's
`perishable`, `nonperishable`, `utensil`, `vessel`, `disposable`, (an
appliance) `device`, a fixture type or `not_an_item`, from simulator
properties first (the scene's, then AbeSim's knowledge of the kind), then
WordNet (shipped with the product, offline, or a SPARQL endpoint the user
names, with a deadline, a disk cache and a fallback to the shipped copy);
what nothing can type is `unknown`. Every decision says which source decided
and on what evidence. `classify_items` types a scene's movable items in one
batch; `classify_fixture` types storages and devices.
"""

from typing import TYPE_CHECKING, Any

from ontology_client.classifier import Classification, Classifier, classify_fixture
from ontology_client.errors import (
    EndpointError,
    KnowledgeGraphError,
    OntologyError,
    OntologyUnavailable,
)
from ontology_client.sources import KnowledgeSource, LocalWordNetSource

if TYPE_CHECKING:
    from ontology_client.cache import QueryCache
    from ontology_client.endpoint import SparqlEndpointSource

__all__ = [
    "Classification",
    "Classifier",
    "EndpointError",
    "KnowledgeGraphError",
    "KnowledgeSource",
    "LocalWordNetSource",
    "OntologyError",
    "OntologyUnavailable",
    "QueryCache",
    "SparqlEndpointSource",
    "classify_fixture",
]


def __getattr__(name: str) -> Any:
    """The endpoint client is imported on first use: offline runs never load HTTP code."""
    if name == "SparqlEndpointSource":
        from ontology_client.endpoint import SparqlEndpointSource

        return SparqlEndpointSource
    if name == "QueryCache":
        from ontology_client.cache import QueryCache

        return QueryCache
    raise AttributeError(f"module 'ontology_client' has no attribute {name!r}")
