"""The SPARQL queries a server holding the shipped WordNet RDF answers.

The classifier asks a knowledge source two questions (sources.py): which
synsets a batch of lemmas denote, in WordNet's sense order, and the
hypernym graph above a batch of synsets. These are the same two questions
as SPARQL, for `--ontology URL` (any SPARQL 1.1 server loaded with
`data/wordnet/wordnet-kitchen.nt.gz`); the shipped index answers them
offline without a query. The batch arrives in a `VALUES` block, so a whole
scene costs one request per question, whatever its size.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Final

from ontology_client.vocabulary import iri_ref, string_literal
from ontology_client.wordnet import KX, WN30

PREFIXES: Final = f"PREFIX kx: <{KX}>\nPREFIX wn: <{WN30}>\n"


def senses_query(lemmas: Iterable[str]) -> str:
    """Each lemma's senses: `?lemma ?rank ?synset ?name ?lexname ?shipped`.

    `?shipped` is true for a synset whose hypernyms the data holds (a
    `kx:Synset`), false for a sense outside the shipped part.
    """
    values = " ".join(string_literal(lemma) for lemma in lemmas)
    return (
        PREFIXES
        + "SELECT ?lemma ?rank ?synset ?name ?lexname ?shipped WHERE {\n"
        + f"  VALUES ?lemma {{ {values} }}\n"
        + "  ?sense kx:lemma ?lemma ; kx:rank ?rank ; kx:synset ?synset .\n"
        + "  ?synset kx:name ?name ; kx:lexname ?lexname .\n"
        + "  BIND(EXISTS { ?synset a kx:Synset } AS ?shipped)\n"
        + "}\n"
    )


def ancestry_query(ids: Iterable[str]) -> str:
    """These synsets and all above them: `?s ?name ?lexname ?h` (one row per hypernym)."""
    values = " ".join(iri_ref(f"{WN30}{i}-n") for i in ids)
    return (
        PREFIXES
        + "SELECT ?s ?name ?lexname ?h WHERE {\n"
        + f"  VALUES ?x {{ {values} }}\n"
        + "  ?x kx:hypernym* ?s .\n"
        + "  ?s kx:name ?name ; kx:lexname ?lexname .\n"
        + "  OPTIONAL { ?s kx:hypernym ?h }\n"
        + "}\n"
    )


def synset_id(iri: str) -> str | None:
    """`http://wordnet-rdf.princeton.edu/wn30/03724417-n` -> `03724417`, else None."""
    if not iri.startswith(WN30) or not iri.endswith("-n"):
        return None
    offset = iri[len(WN30) : -2]
    return offset if offset.isdigit() and len(offset) == 8 else None
