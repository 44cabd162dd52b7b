"""A run that names a SPARQL endpoint: a real oxigraph server on 127.0.0.1
answers the classification; a dead endpoint falls back to the shipped WordNet,
says so in the report, and the abort is handled all the same."""

from __future__ import annotations

import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from conftest import assert_valid_report
from scenario_helpers import recipe, run_quietly
from test_ontology_endpoint import Oxigraph, free_port, oxigraph_binary

from ontology_client.wordnet import rdf_path


@pytest.fixture(scope="module")
def endpoint(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    location = tmp_path_factory.mktemp("oxigraph-run") / "store"
    subprocess.run(
        [oxigraph_binary(), "load", "--location", str(location), "--file", str(rdf_path())],
        check=True,
        capture_output=True,
        timeout=60,
    )
    server = Oxigraph(location).start()
    try:
        yield server.url
    finally:
        server.stop()


@pytest.fixture(autouse=True)
def private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("KITCHEN_ONTOLOGY_CACHE", str(tmp_path / "cache"))


def test_run_classifies_through_the_endpoint(endpoint: str) -> None:
    result = run_quietly(recipe("paper_cut_onion"), ontology=endpoint)
    report = result.report
    assert_valid_report(report)
    assert report["classification"]["onion"]["source"] == "endpoint"
    assert report["classification"]["onion"]["type"] == "perishable"
    assert report["classification"]["cookingKnife"]["source"] == "properties"
    assert report["knowledge_notes"] == []
    assert report["safe"] is True


def test_dead_endpoint_falls_back_and_says_so() -> None:
    url = f"http://127.0.0.1:{free_port()}/query"  # nothing listens there
    result = run_quietly(recipe("paper_cut_onion"), ontology=url)
    report = result.report
    assert_valid_report(report)
    onion = report["classification"]["onion"]
    assert onion["source"] == "ontology" and onion["type"] == "perishable"
    assert url in onion["evidence"]
    assert any(url in note and "local WordNet" in note for note in report["knowledge_notes"])
    assert report["safe"] is True and result.exit_code == 0
