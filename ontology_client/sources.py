"""Where classification knowledge comes from: the seam between classifier and WordNet.

The classifier asks a knowledge source two things: which synsets a batch of
lemmas denote (each lemma's senses in WordNet's order), and the hypernym
graph above a batch of synsets. `LocalWordNetSource` answers from the
shipped index (offline, in process); `endpoint.SparqlEndpointSource` asks
the same two questions as SPARQL (queries.py) of a server loaded with the
shipped RDF, and reports `endpoint` or `cache` as its provenance.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Protocol, runtime_checkable

from ontology_client.vocabulary import Source
from ontology_client.wordnet import Synset, WordNetIndex, shared_index


@runtime_checkable
class KnowledgeSource(Protocol):
    """A WordNet the classifier can ask; implementations must be thread-safe.

    Optional extras the classifier uses when a source has them (see
    endpoint.SparqlEndpointSource): `provenance_for(lemmas, ids)` when
    answers differ in origin (`endpoint` or `cache`), `notes` for the run
    report, `forget()` for `clear_cache()`.
    """

    #: What a classification from this source reports as its `source`.
    provenance: Source
    #: For messages and reports: "local WordNet", an endpoint URL, ...
    description: str

    def load(self) -> None:
        """Pay the start-up cost now rather than on first use."""
        ...

    def senses(self, lemmas: Iterable[str]) -> dict[str, tuple[Synset, ...]]:
        """Each known lemma's synsets in WordNet's order; unknown lemmas are left out."""
        ...

    def ancestry(self, ids: Iterable[str]) -> dict[str, Synset]:
        """These synsets and every hypernym above them, by id."""
        ...


class LocalWordNetSource:
    """The shipped WordNet index (in process, no network); cheap to construct."""

    provenance: Source = "ontology"
    description = "local WordNet"

    def __init__(self, index: WordNetIndex | None = None) -> None:
        self._index = index if index is not None else shared_index()

    def load(self) -> None:
        """Read the index now (about 20 ms, once per process)."""
        self._index.load()

    def senses(self, lemmas: Iterable[str]) -> dict[str, tuple[Synset, ...]]:
        return self._index.senses(lemmas)

    def ancestry(self, ids: Iterable[str]) -> dict[str, Synset]:
        return self._index.ancestry(ids)
