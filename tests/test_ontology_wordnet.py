"""The shipped WordNet data: rebuilt byte for byte from Debian's wordnet-base,
licensed, small, and the index and the RDF say the same; the SPARQL texts
keep scene names inside their literals."""

from __future__ import annotations

import gzip
import re
from pathlib import Path

import pytest

from ontology_client import KnowledgeGraphError
from ontology_client.queries import ancestry_query, senses_query, synset_id
from ontology_client.wordnet import KX, WN30, WordNetIndex, data_dir, rdf_path, shared_index
from ontology_client.wordnet_build import DEBIAN_WORDNET, build

DATA = data_dir()


@pytest.mark.skipif(
    not (DEBIAN_WORDNET / "data.noun").is_file(),
    reason="Debian's wordnet-base is not installed (CI installs it)",
)
def test_the_build_reproduces_the_committed_data_byte_for_byte() -> None:
    built = build(DEBIAN_WORDNET)
    assert sorted(built) == sorted(p.name for p in DATA.iterdir())
    for name, data in built.items():
        assert (DATA / name).read_bytes() == data, f"{name} differs: rerun the build"


def test_the_data_ships_with_wordnets_licence_and_stays_small() -> None:
    licence = (DATA / "LICENSE").read_text()
    assert "WordNet 3.0 Copyright 2006 by Princeton University" in licence
    assert "Permission to use, copy, modify and distribute" in licence
    total = sum(p.stat().st_size for p in DATA.iterdir())
    assert total < 4_000_000


def test_the_index_and_the_rdf_hold_the_same_senses_and_hypernyms() -> None:
    index = shared_index()
    lines = gzip.decompress(rdf_path().read_bytes()).decode().splitlines()
    assert lines == sorted(lines)
    senses: dict[str, dict[int, str]] = {}
    hypernyms: dict[str, set[str]] = {}
    ranks: dict[str, tuple[str, int]] = {}
    for line in lines:
        s, p, o = re.match(r"(<[^>]+>) <([^>]+)> (.+) \.$", line).groups()  # type: ignore[union-attr]
        if p == f"{KX}hypernym":
            hypernyms.setdefault(s[len(WN30) + 1 : -3], set()).add(o[len(WN30) + 1 : -3])
        elif p == f"{KX}lemma":
            ranks.setdefault(s, ("", 0))
            ranks[s] = (o.strip('"'), ranks[s][1])
        elif p == f"{KX}rank":
            ranks.setdefault(s, ("", 0))
            ranks[s] = (ranks[s][0], int(o.split('"')[1]))
        elif p == f"{KX}synset":
            senses.setdefault(s, {})[0] = o[len(WN30) + 1 : -3]
    for lemma in ("masher", "pepper", "saucepan", "cider_vinegar", "refrigerator"):
        in_rdf = sorted((r, senses[s][0]) for s, (w, r) in ranks.items() if w == lemma)
        in_index = [(i + 1, s.id) for i, s in enumerate(index.senses([lemma])[lemma])]
        assert in_rdf == in_index
        for sense in index.senses([lemma])[lemma]:
            if sense.shipped:
                assert set(sense.hypernyms or ()) == hypernyms.get(sense.id, set())


def test_the_index_knows_the_kitchen_and_not_the_rest() -> None:
    index = shared_index()
    found = index.senses(["saucepan", "tabasco", "masher", "democracy", "zorblax"])
    assert set(found) == {"saucepan", "tabasco", "masher"}
    person = found["masher"][0]
    assert (person.name, person.lexname, person.shipped) == ("wolf.n.04", "noun.person", False)
    chain = {s.name for s in index.ancestry([found["saucepan"][0].id]).values()}
    assert {"pan.n.01", "cooking_utensil.n.01", "kitchen_utensil.n.01", "entity.n.01"} <= chain


def test_a_missing_or_broken_index_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(KnowledgeGraphError, match="not found"):
        WordNetIndex(tmp_path / "none.tsv.gz").load()
    broken = tmp_path / "broken.tsv.gz"
    broken.write_bytes(gzip.compress(b"not an index\n"))
    with pytest.raises(KnowledgeGraphError, match="not a format"):
        WordNetIndex(broken).load()


def test_scene_names_cannot_escape_the_senses_literals() -> None:
    text = senses_query(['Onion" } DROP ALL ; #', "back\\slash"])
    assert '"Onion\\" } DROP ALL ; #"' in text
    assert '"back\\\\slash"' in text
    assert text.count("VALUES ?lemma {") == 1


def test_the_ancestry_query_names_synsets_by_princeton_iris() -> None:
    text = ancestry_query(["03724417"])
    assert f"<{WN30}03724417-n>" in text
    assert "kx:hypernym* ?s" in text
    assert synset_id(f"{WN30}03724417-n") == "03724417"
    assert synset_id(f"{WN30}../x-n") is None


def test_the_queries_give_the_index_answers_on_rdflib_too() -> None:
    """The SPARQL is plain 1.1: rdflib, over the shipped triples of a few lemmas and
    their ancestry, answers as the index does (oxigraph is checked in the endpoint tests)."""
    import rdflib

    index = shared_index()
    found = index.senses(["masher", "saucepan", "pepper"])
    ids = sorted({s.id for ss in found.values() for s in ss if s.shipped})
    keep = {f"<{WN30}{i}-n>" for i in index.ancestry(ids)}
    keep |= {f"<{WN30}{s.id}-n>" for ss in found.values() for s in ss}
    lines = gzip.decompress(rdf_path().read_bytes()).decode().splitlines()
    wanted_senses = {f'"{lemma}"' for lemma in found}
    sense_nodes = {ln.split(" ", 1)[0] for ln in lines if ln.split(" ", 2)[2][:-2] in wanted_senses}
    graph = rdflib.Graph()
    graph.parse(
        data="\n".join(ln for ln in lines if ln.split(" ", 1)[0] in keep | sense_nodes),
        format="nt",
    )
    rows = graph.query(senses_query(sorted(found)))
    by_lemma: dict[str, list[tuple[int, str, bool]]] = {}
    for lemma, rank, synset, _name, _lexname, shipped in rows:  # type: ignore[misc]
        by_lemma.setdefault(str(lemma), []).append(
            (int(rank), synset_id(str(synset)) or "", bool(shipped.toPython()))
        )
    for lemma, senses in found.items():
        assert sorted(by_lemma[lemma]) == [
            (i + 1, s.id, s.shipped) for i, s in enumerate(senses)
        ], lemma
    above = {synset_id(str(row[0])) for row in graph.query(ancestry_query(ids))}  # type: ignore[index]
    assert above == set(index.ancestry(ids))
