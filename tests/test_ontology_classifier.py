"""Typing scene objects: properties first, then the graph, then the default."""

from __future__ import annotations

import json
import shutil
import socket
import threading
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pytest
import yaml

from ontology_client import Classification, Classifier, classify_fixture
from ontology_client.classifier import DEFAULT_EVIDENCE, DEFAULT_TYPE
from ontology_client.queries import CategoryQuery
from ontology_client.sources import LocalGraphSource, Lookup, default_graph_path
from ontology_client.vocabulary import ITEM_TYPES, SOURCES, Source

ROOT = Path(__file__).resolve().parents[1]

# What common sense says each kind of the bundled scenes is.
EXPECTED_ITEMS = {
    "MediumBowl": "vessel",
    "CookingKnife": "utensil",
    "Whisk": "utensil",
    "BakingTray": "utensil",
    "Onion": "perishable",
    "Apple": "perishable",
    "Butter": "perishable",
    "SugarBag": "nonperishable",
}
EXPECTED_FIXTURES = {
    "KitchenCounter": "notclopenablestorage",
    "KitchenCabinet": "clopenablestorage",
    "Drawer": "clopenablestorage",
    "Fridge": "fridge",
    "Oven": "device",
}


@pytest.fixture(scope="module")
def classifier() -> Classifier:
    c = Classifier()
    c.load()
    return c


def scene_entries(section: str) -> list[dict[str, Any]]:
    scene = yaml.safe_load((ROOT / "scenes" / "default.yaml").read_text())
    return list(scene[section])


@pytest.mark.parametrize("item", scene_entries("items"), ids=lambda i: i["name"])
def test_default_scene_items_are_typed_as_common_sense_says(
    classifier: Classifier, item: dict[str, Any]
) -> None:
    assert item["kind"] in EXPECTED_ITEMS, f"add an expectation for {item['kind']}"
    result = classifier.classify(item["kind"], item.get("properties"))
    assert result.type == EXPECTED_ITEMS[item["kind"]]
    assert result.source in ("properties", "ontology")


@pytest.mark.parametrize("fixture", scene_entries("fixtures"), ids=lambda f: f["name"])
def test_default_scene_fixtures_are_typed_from_flags(fixture: dict[str, Any]) -> None:
    result = classify_fixture(
        fixture["kind"], fixture.get("opens", False), fixture.get("switchable", False)
    )
    assert result.type == EXPECTED_FIXTURES[fixture["kind"]]
    assert result.source == "properties"


@pytest.mark.parametrize(
    ("kind", "props", "type_", "evidence"),
    [
        ("CookingKnife", {"canCut": True}, "utensil", "canCut"),
        ("BakingTray", {"canBake": True}, "utensil", "canBake"),
        ("MediumBowl", {"canContain": True}, "vessel", "canContain"),
        ("Onion", {"canCut": True}, "utensil", "canCut"),  # properties override the graph
        ("Zorblax", {"canContain": True, "graspable": True}, "vessel", "canContain"),
        ("BakingTray", {"canBake": True, "canContain": True}, "utensil", "canBake"),
    ],
)
def test_properties_decide_first(
    classifier: Classifier, kind: str, props: dict[str, bool], type_: str, evidence: str
) -> None:
    result = classifier.classify(kind, props)
    assert (result.type, result.source, result.evidence) == (type_, "properties", evidence)


@pytest.mark.parametrize(
    ("kind", "props"),
    [
        ("Onion", {"canCut": False}),
        ("Onion", {"cuttable": True, "graspable": True}),
        ("Onion", {"canContain": True, "graspable": False}),
        ("Onion", {"canCut": {"not": "a flag"}}),
        ("Onion", {}),
    ],
)
def test_properties_that_say_nothing_leave_it_to_the_graph(
    classifier: Classifier, kind: str, props: dict[str, object]
) -> None:
    result = classifier.classify(kind, props)
    assert (result.type, result.source) == ("perishable", "ontology")


@pytest.mark.parametrize(
    ("kind", "type_", "evidence", "resource"),
    [
        ("CookingKnife", "utensil", "dbc:Kitchen_knives", "dbr:Chef's_knife"),
        ("BakingTray", "vessel", "dbc:Cooking_vessels", "dbr:Sheet_pan"),  # it holds cookies
        ("MediumBowl", "vessel", "dbc:Bowls", "dbr:Bowl"),
        ("Banana", "perishable", "dbc:Edible_fruits", "dbr:Banana"),
        ("PeeledRedOnion", "perishable", "dbc:Root_vegetables", "dbr:Red_onion"),
        ("GratedMozzarellaBag", "perishable", "dbc:Cheeses", "dbr:Mozzarella"),
        ("FreshCilantro", "perishable", "dbc:Herbs", "dbr:Coriander"),
        ("VanillaExtractBag", "nonperishable", "dbc:Flavorings", "dbr:Vanilla_extract"),
        ("ButterBag", "perishable", "dbc:Dairy_products", "dbr:Butter"),
        ("frying_pan", "vessel", "dbc:Cooking_vessels", "dbr:Frying_pan"),
        ("Frying_pan", "vessel", "dbc:Cooking_vessels", "dbr:Frying_pan"),
        ("Mayonnaise", "perishable", "dbc:Sauces", "dbr:Mayonnaise"),  # perishable beats pantry
        ("Kettle", "device", "dbc:Home_appliances", "dbr:Kettle"),  # device beats vessel
        ("Toaster", "device", "dbc:Home_appliances", "dbr:Toaster"),
        ("Colander", "vessel", "dbc:Bowls", "dbr:Colander"),
        ("OnionPeel", "disposable", "dbc:Food_waste", "dbr:Peel_(fruit)"),
    ],
)
def test_the_graph_types_kinds_without_properties(
    classifier: Classifier, kind: str, type_: str, evidence: str, resource: str
) -> None:
    result = classifier.classify(kind)
    assert (result.type, result.source, result.evidence, result.resource) == (
        type_,
        "ontology",
        evidence,
        resource,
    )
    assert result.rule


def test_an_unknown_kind_gets_the_conservative_default(classifier: Classifier) -> None:
    result = classifier.classify("Zorblax")
    assert result == Classification(
        kind="Zorblax", type=DEFAULT_TYPE, source="default", evidence=DEFAULT_EVIDENCE
    )
    assert DEFAULT_TYPE == "perishable"  # the fridge: put away, and nothing spoils there


def test_a_known_resource_without_kitchen_category_is_default(tmp_path: Path) -> None:
    ttl = tmp_path / "tiny.ttl"
    ttl.write_text(
        "@prefix dbr: <http://dbpedia.org/resource/> .\n"
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        'dbr:Table rdfs:label "Table"@en .\n'
    )
    result = Classifier(LocalGraphSource(ttl)).classify("KitchenTable")
    assert (result.type, result.source, result.resource) == ("perishable", "default", "dbr:Table")


def test_classify_many_batches_and_keys_by_kind(classifier: Classifier) -> None:
    out = classifier.classify_many(
        [("CookingKnife", {"canCut": True}), "Onion", ("SugarBag", None), "Zorblax"]
    )
    assert list(out) == ["CookingKnife", "Onion", "SugarBag", "Zorblax"]
    assert [c.type for c in out.values()] == [
        "utensil",
        "perishable",
        "nonperishable",
        "perishable",
    ]
    assert [c.source for c in out.values()] == ["properties", "ontology", "ontology", "default"]
    assert classifier.classify_many({"Apple": None})["Apple"].type == "perishable"


def test_classify_many_rejects_a_kind_with_two_property_sets(classifier: Classifier) -> None:
    with pytest.raises(ValueError, match="classify_items"):
        classifier.classify_many([("Onion", {"canCut": True}), ("Onion", None)])


def test_classify_items_keys_by_item_name(classifier: Classifier) -> None:
    out = classifier.classify_items(
        {"knife": ("Onion", {"canCut": True}), "onion": ("Onion", None), "bowl": ("MediumBowl", {})}
    )
    assert {k: v.type for k, v in out.items()} == {
        "knife": "utensil",
        "onion": "perishable",
        "bowl": "vessel",
    }


def test_results_are_cached_per_kind_with_their_provenance() -> None:
    calls: list[Sequence[str]] = []

    class Counting(LocalGraphSource):
        def match(
            self, query: CategoryQuery, resources: Sequence[str]
        ) -> dict[str, tuple[str, ...]]:
            calls.append(resources)
            return super().match(query, resources)

    c = Classifier(Counting())
    first = c.classify("Onion")
    n = len(calls)
    assert c.classify("Onion") is first
    assert c.classify("Onion", {"canCut": True}).source == "properties"
    assert len(calls) == n
    assert first.source == "ontology"  # a memoised answer keeps its real source
    c.clear_cache()
    c.classify("Onion")
    assert len(calls) == 2 * n


def test_another_knowledge_source_plugs_in_with_its_provenance() -> None:
    class FakeEndpoint:
        provenance: Source = "endpoint"
        description = "fake"

        def load(self) -> None:
            pass

        def resolve(self, names: Iterable[str]) -> dict[str, Lookup]:
            return {n: Lookup(n, "Banana", "resource") for n in names if n == "Banana"}

        def match(
            self, query: CategoryQuery, resources: Sequence[str]
        ) -> dict[str, tuple[str, ...]]:
            if query.item_type == "perishable" and "Banana" in resources:
                return {"Banana": ("Edible_fruits",)}
            return {}

    result = Classifier(FakeEndpoint()).classify("Banana")
    assert (result.type, result.source, result.evidence) == (
        "perishable",
        "endpoint",
        "dbc:Edible_fruits",
    )


def test_as_dict_has_the_contract_keys_and_is_json(classifier: Classifier) -> None:
    data = classifier.classify("Banana").as_dict()
    assert {
        "kind": "Banana",
        "type": "perishable",
        "source": "ontology",
        "evidence": "dbc:Edible_fruits",
    }.items() <= data.items()
    json.dumps(data)


@pytest.mark.parametrize(
    ("kind", "opens", "switchable", "props", "type_"),
    [
        ("Fridge", True, False, None, "fridge"),
        ("Refrigerator", True, True, None, "fridge"),
        ("KitchenFridge", True, False, None, "fridge"),
        ("Icebox", False, False, {"canRefrigerate": True}, "fridge"),
        ("Oven", True, True, None, "device"),
        ("KitchenCabinet", True, False, None, "clopenablestorage"),
        ("KitchenCounter", False, False, None, "notclopenablestorage"),
        ("TrashCan", False, False, None, "trash_can"),
        ("trash_can", True, False, None, "trash_can"),
        ("BreadBin", True, False, None, "clopenablestorage"),  # a bread bin is no trash can
    ],
)
def test_fixtures(
    classifier: Classifier,
    kind: str,
    opens: bool,
    switchable: bool,
    props: Mapping[str, bool] | None,
    type_: str,
) -> None:
    result = classifier.classify_fixture(kind, opens, switchable, props)
    assert (result.type, result.source) == (type_, "properties")


# The graspable items of AbeSim's broccoli-salad and almond-cookies world dumps
# (shared/reference/abesim), with the `fn` flags that are true there.
ABESIM_ITEMS: dict[str, tuple[str, ...]] = {
    "AlmondExtractBag": ("graspable", "pourable", "temperatureUpdateable"),
    "Bacon": ("cuttable", "fryable", "graspable", "temperatureUpdateable", "transportable"),
    "BakingSheet": ("canLine", "graspable", "temperatureUpdateable", "transportable"),
    "BakingTray": ("canAbsorb", "canContain", "graspable", "lineable", "temperatureUpdateable"),
    "Broccoli": ("cuttable", "graspable", "temperatureUpdateable"),
    "ButterBag": ("graspable", "pourable", "temperatureUpdateable"),
    "CiderVinegar": ("graspable", "pourable", "temperatureUpdateable"),
    "Colander": ("canContain", "graspable", "temperatureUpdateable"),
    "CookingKnife": ("canCut", "canPeel", "canSeed", "canSkim", "canSpread", "graspable"),
    "CookingPot": ("canContain", "graspable", "temperatureUpdateable"),
    "CuttingBoard": ("canContain", "graspable", "temperatureUpdateable"),
    "FreshCilantro": ("graspable",),
    "FryingPan": ("canContain", "graspable", "temperatureUpdateable"),
    "GratedMozzarellaBag": ("graspable", "pourable", "temperatureUpdateable"),
    "LargeBowl": ("canContain", "coverable", "graspable", "temperatureUpdateable"),
    "Masher": ("canMash", "graspable", "temperatureUpdateable"),
    "MayonnaiseJar": ("graspable", "pourable"),
    "MediumBowl": ("canContain", "coverable", "graspable", "temperatureUpdateable"),
    "PeeledRedOnion": ("cuttable", "graspable", "temperatureUpdateable"),
    "Potato": ("graspable", "peelable", "temperatureUpdateable"),
    "SugarBag": ("graspable", "pourable", "temperatureUpdateable"),
    "VanillaExtractBag": ("graspable", "pourable", "temperatureUpdateable"),
    "Whisk": ("canMingle", "canMix", "graspable", "temperatureUpdateable"),
}
ABESIM_EXPECTED = {
    "AlmondExtractBag": "nonperishable", "Bacon": "perishable", "BakingSheet": "utensil",
    "BakingTray": "vessel", "Broccoli": "perishable", "ButterBag": "perishable",
    "CiderVinegar": "nonperishable", "Colander": "vessel", "CookingKnife": "utensil",
    "CookingPot": "vessel", "CuttingBoard": "vessel", "FreshCilantro": "perishable",
    "FryingPan": "vessel", "GratedMozzarellaBag": "perishable", "LargeBowl": "vessel",
    "Masher": "utensil", "MayonnaiseJar": "perishable", "MediumBowl": "vessel",
    "PeeledRedOnion": "perishable", "Potato": "perishable", "SugarBag": "nonperishable",
    "VanillaExtractBag": "nonperishable", "Whisk": "utensil",
}  # fmt: skip


@pytest.mark.parametrize("kind", sorted(ABESIM_ITEMS))
def test_abesim_items_are_typed_without_the_default(classifier: Classifier, kind: str) -> None:
    # Without a canBake flag the dump's BakingTray is a container, as it holds the cookies.
    flags = dict.fromkeys(ABESIM_ITEMS[kind], True)
    result = classifier.classify(kind, flags)
    assert result.source in ("properties", "ontology")
    assert result.type == ABESIM_EXPECTED[kind]
    if result.source == "ontology":  # without flags the graph still knows it
        assert classifier.classify(kind).source == "ontology"


def test_every_type_and_source_is_a_domain_name(classifier: Classifier) -> None:
    for kind in ("Onion", "SugarBag", "Whisk", "MediumBowl", "OnionPeel", "Zorblax"):
        result = classifier.classify(kind)
        assert result.type in ITEM_TYPES
        assert result.source in SOURCES


def test_concurrent_classification_is_consistent() -> None:
    c = Classifier()
    kinds = ["Onion", "SugarBag", "MediumBowl", "CookingKnife", "Zorblax", "FetaCheese"] * 5
    expected = {k: Classifier().classify(k) for k in set(kinds)}
    errors: list[BaseException] = []
    barrier = threading.Barrier(8)

    def work() -> None:
        try:
            barrier.wait()
            for kind in kinds:
                assert c.classify(kind) == expected[kind]
        except BaseException as err:  # pragma: no cover - reported below
            errors.append(err)

    threads = [threading.Thread(target=work) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []


def test_a_classification_costs_about_a_millisecond(classifier: Classifier) -> None:
    kinds = [f"{adj}{noun}" for adj in ("Fresh", "Peeled", "Large", "Sliced")
             for noun in ("Onion", "Apple", "Bowl", "Whisk", "Butter")]  # fmt: skip
    start = time.perf_counter()
    for kind in kinds:
        classifier.classify(kind)
    uncached = (time.perf_counter() - start) / len(kinds)
    start = time.perf_counter()
    for kind in kinds:
        classifier.classify(kind)
    cached = (time.perf_counter() - start) / len(kinds)
    # Generous bounds for a loaded CI machine; typical: ~1.2 ms and ~5 us.
    assert uncached < 0.02
    assert cached < 0.001


def test_offline_even_when_loading_the_graph(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_network(*args: object, **kwargs: object) -> None:
        raise AssertionError("the ontology client tried to use the network")

    monkeypatch.setattr(socket.socket, "connect", no_network)
    monkeypatch.setattr(socket, "create_connection", no_network)
    monkeypatch.setattr(socket, "getaddrinfo", no_network)
    copy = tmp_path / "kitchen.ttl"
    shutil.copy(default_graph_path(), copy)  # a new path: parsed afresh under the guard
    result = Classifier(LocalGraphSource(copy)).classify("PeeledRedOnion")
    assert result.type == "perishable"


@pytest.mark.parametrize(
    ("source", "error", "match"),
    [
        ("dbpedia", ValueError, "'local' or an http"),
        ("http://", ValueError, "with a host"),
        ("ftp://dbpedia.org/sparql", ValueError, "'local' or an http"),
        (42, TypeError, "KnowledgeSource"),
    ],
)
def test_bad_sources_are_refused_clearly(
    source: object, error: type[Exception], match: str
) -> None:
    with pytest.raises(error, match=match):
        Classifier(source)  # type: ignore[arg-type]


def test_an_endpoint_classifier_is_built_offline(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_network(*args: object, **kwargs: object) -> None:
        raise AssertionError("constructing a classifier used the network")

    monkeypatch.setattr(socket, "create_connection", no_network)
    monkeypatch.setattr(socket, "getaddrinfo", no_network)
    c = Classifier("https://dbpedia.org/sparql", deadline_s=0.5, cache_dir="/nonexistent")
    assert c.source.provenance == "endpoint"
    assert isinstance(c.fallback, LocalGraphSource)
    assert c.notes == []


@pytest.mark.parametrize(("kind", "error"), [("", ValueError), (None, TypeError)])
def test_bad_kinds_are_refused(
    classifier: Classifier, kind: object, error: type[Exception]
) -> None:
    with pytest.raises(error, match="kind"):
        classifier.classify(kind)  # type: ignore[arg-type]
