"""Classification of kitchen object kinds for the cleanup planner.

`Classifier.classify(kind, properties)` types a movable item as the kitchen
domain's `perishable`, `nonperishable`, `utensil`, `vessel` or `disposable`,
from simulator properties first, then an embedded DBpedia-style knowledge
graph (offline), then a conservative default, and says which of the three
decided and on what evidence. `classify_fixture` types storages and devices.
"""

from ontology_client.classifier import Classification, Classifier, classify_fixture
from ontology_client.errors import KnowledgeGraphError, OntologyError, OntologyUnavailable
from ontology_client.sources import KnowledgeSource, LocalGraphSource, Lookup

__all__ = [
    "Classification",
    "Classifier",
    "KnowledgeGraphError",
    "KnowledgeSource",
    "LocalGraphSource",
    "Lookup",
    "OntologyError",
    "OntologyUnavailable",
    "classify_fixture",
]
