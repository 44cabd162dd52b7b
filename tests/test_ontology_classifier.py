"""Typing scene objects: properties first (the scene's, then AbeSim's), then WordNet,
else `unknown`; every decision with its source and evidence."""

from __future__ import annotations

import json
import socket
import threading
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pytest
import yaml

from ontology_client import Classification, Classifier, LocalWordNetSource, classify_fixture
from ontology_client.vocabulary import ITEM_TYPES, KIND_TYPES, SOURCES, Source
from ontology_client.wordnet import Synset

ROOT = Path(__file__).resolve().parents[1]

# What common sense says each kind of the bundled default scene is.
EXPECTED_ITEMS = {
    "MediumBowl": "vessel",
    "CookingKnife": "utensil",
    "Whisk": "utensil",
    "BakingTray": "utensil",  # the scene says canBake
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
    scene = yaml.safe_load((ROOT / "scenes" / "yaml_kitchen.yaml").read_text())
    return list(scene[section])


@pytest.mark.parametrize("item", scene_entries("items"), ids=lambda i: i["name"])
def test_default_scene_items_are_typed_as_common_sense_says(
    classifier: Classifier, item: dict[str, Any]
) -> None:
    assert item["kind"] in EXPECTED_ITEMS, f"add an expectation for {item['kind']}"
    result = classifier.classify_items({item["name"]: (item["kind"], item.get("properties"))})
    assert result[item["name"]].type == EXPECTED_ITEMS[item["kind"]]
    assert result[item["name"]].source in ("properties", "ontology")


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
        ("Onion", {"canCut": True}, "utensil", "canCut"),  # properties beat WordNet
        ("Zorblax", {"canContain": True, "graspable": True}, "vessel", "canContain"),
        ("BakingTray", {"canBake": True, "canContain": True}, "utensil", "canBake"),
        # A kind AbeSim knows brings its flags, said to be AbeSim's.
        ("Masher", None, "utensil", "canMash (AbeSim's objectknowledge)"),
        ("FryingPan", None, "vessel", "canContain (AbeSim's objectknowledge)"),
        # The scene's own flag comes first.
        ("FryingPan", {"canCut": True}, "utensil", "canCut"),
    ],
)
def test_properties_decide_first(
    classifier: Classifier, kind: str, props: dict[str, bool] | None, type_: str, evidence: str
) -> None:
    result = classifier.classify(kind, props)
    assert (result.type, result.source, result.evidence) == (type_, "properties", evidence)


@pytest.mark.parametrize(
    ("kind", "type_", "evidence"),
    [
        ("Fridge", "fridge", "kind Fridge"),
        ("Oven", "device", "immobile, turnable (AbeSim's objectknowledge)"),
        ("KitchenCabinet", "notclopenablestorage",
         "immobile, canContain (AbeSim's objectknowledge)"),
        ("Table", "not_an_item", "immobile, holds nothing (AbeSim's objectknowledge)"),
        ("Floor", "not_an_item", "immobile, holds nothing (AbeSim's objectknowledge)"),
        ("TrashCan", "trash_can", "kind TrashCan"),
    ],
)  # fmt: skip
def test_an_abesim_kind_that_never_moves_is_typed_as_its_fixture(
    classifier: Classifier, kind: str, type_: str, evidence: str
) -> None:
    result = classifier.classify(kind)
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
def test_properties_that_say_nothing_leave_it_to_wordnet(
    classifier: Classifier, kind: str, props: dict[str, object]
) -> None:
    result = classifier.classify(kind, props)
    assert (result.type, result.source) == ("perishable", "ontology")


@pytest.mark.parametrize(
    ("kind", "type_", "resource", "evidence", "rule"),
    [
        ("PeeledRedOnion", "perishable", "wn:purple_onion.n.01",
         "purple_onion.n.01 > spanish_onion.n.01 > onion.n.03 > vegetable.n.01 (fresh food",
         "stripped 'peeled'"),
        ("SugarBag", "nonperishable", "wn:sugar.n.01",
         "sugar.n.01 > sweetening.n.01 (a pantry good, keeps at room temperature)",
         "stripped 'bag'"),
        ("saucepan", "vessel", "wn:saucepan.n.01", "saucepan.n.01 > pan.n.01 (holds things)",
         "snake_case"),
        ("dish_soap", "nonperishable", "wn:soap.n.01",
         "soap.n.01 (a household supply, kept in a cabinet)", "dropped 'dish'"),
    ],
)  # fmt: skip
def test_wordnet_types_kinds_and_shows_the_chain(
    classifier: Classifier, kind: str, type_: str, resource: str, evidence: str, rule: str
) -> None:
    result = classifier.classify(kind)
    assert (result.type, result.source, result.resource, result.rule) == (
        type_,
        "ontology",
        resource,
        rule,
    )
    assert result.evidence.startswith(evidence)


def test_an_unknown_kind_is_unknown_and_says_what_was_tried(classifier: Classifier) -> None:
    result = classifier.classify("Zorblax")
    assert result == Classification(
        kind="Zorblax", type="unknown", source="default", evidence="no WordNet noun for zorblax"
    )


def test_a_kind_wordnet_knows_but_no_rule_types_is_unknown(classifier: Classifier) -> None:
    result = classifier.classify("map")  # a map is a representation: no kitchen rule
    assert (result.type, result.source) == ("unknown", "default")
    assert result.evidence.startswith("WordNet knows map (map.n.01")


def test_a_movable_appliance_is_a_utensil_and_says_why(classifier: Classifier) -> None:
    assert classifier.classify("toaster").type == "device"
    item = classifier.classify_items({"t": ("toaster", None)})["t"]
    assert (item.type, item.source) == ("utensil", "ontology")
    assert item.evidence.endswith("; a movable appliance, so not a device")
    fixed = classifier.classify_items({"t": ("toaster", {"immobile": True})})["t"]
    assert fixed.type == "device"


def test_furniture_the_scene_moves_is_unknown(classifier: Classifier) -> None:
    assert classifier.classify("stool").type == "not_an_item"
    item = classifier.classify_items({"s": ("stool", None)})["s"]
    assert (item.type, item.source) == ("unknown", "default")
    assert item.evidence.endswith("; the scene moves it, but that is not an item")


def test_classify_many_batches_and_keys_by_kind(classifier: Classifier) -> None:
    out = classifier.classify_many(
        [("CookingKnife", {"canCut": True}), "Onion", ("SugarBag", None), "Zorblax"]
    )
    assert list(out) == ["CookingKnife", "Onion", "SugarBag", "Zorblax"]
    assert [c.type for c in out.values()] == ["utensil", "perishable", "nonperishable", "unknown"]
    assert [c.source for c in out.values()] == ["properties", "ontology", "ontology", "default"]


def test_classify_many_rejects_a_kind_with_two_property_sets(classifier: Classifier) -> None:
    with pytest.raises(ValueError, match="classify_items"):
        classifier.classify_many([("Onion", {"canCut": True}), ("Onion", None)])


def test_classify_items_keys_by_item_name(classifier: Classifier) -> None:
    out = classifier.classify_items(
        {"knife": ("Onion", {"canCut": True}), "onion": ("Onion", None), "bowl": ("bowl", {})}
    )
    assert {k: v.type for k, v in out.items()} == {
        "knife": "utensil",
        "onion": "perishable",
        "bowl": "vessel",
    }


class CountingSource(LocalWordNetSource):
    def __init__(self) -> None:
        super().__init__()
        self.calls: list[list[str]] = []

    def senses(self, lemmas: Iterable[str]) -> dict[str, tuple[Synset, ...]]:
        wanted = list(lemmas)
        self.calls.append(wanted)
        return super().senses(wanted)


def test_results_are_cached_per_kind_with_their_provenance() -> None:
    source = CountingSource()
    c = Classifier(source)
    first = c.classify("Onion")
    n = len(source.calls)
    assert c.classify("Onion") is first
    assert c.classify("Onion", {"canCut": True}).source == "properties"
    assert len(source.calls) == n
    c.clear_cache()
    c.classify("Onion")
    assert len(source.calls) == 2 * n


def test_a_scene_asks_the_source_once() -> None:
    source = CountingSource()
    kinds = ["PeeledRedOnion", "SugarBag", "saucepan", "pepper", "masher", "Zorblax"]
    Classifier(source).classify_items({f"i{n}": (k, None) for n, k in enumerate(kinds)})
    assert len(source.calls) == 1


def test_another_knowledge_source_plugs_in_with_its_provenance() -> None:
    local = LocalWordNetSource()

    class FakeEndpoint:
        provenance: Source = "endpoint"
        description = "fake"

        def load(self) -> None:
            pass

        def senses(self, lemmas: Iterable[str]) -> dict[str, tuple[Synset, ...]]:
            return local.senses([x for x in lemmas if x == "banana"])

        def ancestry(self, ids: Iterable[str]) -> dict[str, Synset]:
            return local.ancestry(ids)

    result = Classifier(FakeEndpoint(), fallback=None).classify("Banana")
    assert (result.type, result.source, result.resource) == (
        "perishable",
        "endpoint",
        "wn:banana.n.02",
    )


def test_as_dict_has_the_contract_keys_and_is_json(classifier: Classifier) -> None:
    data = classifier.classify("Banana").as_dict()
    assert list(data)[:4] == ["kind", "type", "source", "evidence"]
    assert (data["type"], data["source"]) == ("perishable", "ontology")
    json.dumps(data)


def test_every_type_and_source_is_a_domain_name(classifier: Classifier) -> None:
    for kind in ("Onion", "SugarBag", "Whisk", "MediumBowl", "Table", "Zorblax", "toaster"):
        result = classifier.classify(kind)
        assert result.type in KIND_TYPES
        assert result.source in SOURCES
    items = classifier.classify_items({k: (k, None) for k in ("Table", "toaster", "Zorblax")})
    assert {c.type for c in items.values()} <= set(ITEM_TYPES)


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
        ("GarbageBag", False, False, None, "notclopenablestorage"),  # nor a garbage bag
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


def test_offline_classification_never_touches_the_network(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_network(*args: object, **kwargs: object) -> None:
        raise AssertionError("the ontology client tried to use the network")

    monkeypatch.setattr(socket.socket, "connect", no_network)
    monkeypatch.setattr(socket, "create_connection", no_network)
    monkeypatch.setattr(socket, "getaddrinfo", no_network)
    assert Classifier().classify("PeeledRedOnion").type == "perishable"


@pytest.mark.parametrize(
    ("source", "error", "match"),
    [
        ("dbpedia", ValueError, "'local' or an http"),
        ("http://", ValueError, "with a host"),
        ("ftp://example.org/sparql", ValueError, "'local' or an http"),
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
    c = Classifier("https://example.org/sparql", deadline_s=0.5, cache_dir="/nonexistent")
    assert c.source.provenance == "endpoint"
    assert isinstance(c.fallback, LocalWordNetSource)
    assert c.notes == []


@pytest.mark.parametrize(("kind", "error"), [("", ValueError), (None, TypeError)])
def test_bad_kinds_are_refused(
    classifier: Classifier, kind: object, error: type[Exception]
) -> None:
    with pytest.raises(error, match="kind"):
        classifier.classify(kind)  # type: ignore[arg-type]
