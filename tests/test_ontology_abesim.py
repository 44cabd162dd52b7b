"""AbeSim's knowledge and world dumps, typed as common sense says: the vendored
`objectknowledge.json` flags come before WordNet, and a dump's graspable
entries (this project's own small dump) are typed through `classify_items`
with their `fn` flags as the simulator properties."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from ontology_client import Classifier, classify_fixture
from ontology_client.abesim import KNOWLEDGE_PATH, flags_for, knowledge

HERE = Path(__file__).resolve().parent
MINI_DUMP = HERE / "fixtures" / "ontology" / "mini_dump.json"
ABESIM_KINDS = HERE.parent / "benchmarks" / "data" / "abesim_kinds.tsv"

# Common sense, with the dump's flags.
EXPECTED: dict[str, str] = {
    "PeeledRedOnion": "perishable", "MayonnaiseJar": "perishable", "SugarBag": "nonperishable",
    "WheatFlourBag": "nonperishable", "CiderVinegar": "nonperishable", "CookingKnife": "utensil",
    "Whisk": "utensil", "MediumBowl": "vessel", "Kettle": "vessel",
}  # fmt: skip


def graspable_items(path: Path) -> dict[str, tuple[str, dict[str, Any]]]:
    """`{entry name: (type, properties)}` for the dump's graspable, movable entries."""
    dump = json.loads(path.read_text())
    items: dict[str, tuple[str, dict[str, Any]]] = {}
    for name, entry in dump.items():
        fn = entry.get("fn") or {}
        if fn.get("graspable") is True and not entry.get("immobile"):
            items[name] = (entry["type"], {k: v for k, v in fn.items() if v is True})
    return items


@pytest.fixture(scope="module")
def classifier() -> Classifier:
    return Classifier()


def test_the_vendored_knowledge_is_abesims_with_its_licence() -> None:
    vendor = KNOWLEDGE_PATH.parent
    assert (vendor / "LICENSE").read_text().startswith("BSD 2-Clause License")
    assert "f169c038" in (vendor / "ORIGIN.md").read_text()
    types = knowledge()
    assert len(types) == 375
    assert flags_for("CookingKnife")["canCut"] is True
    assert flags_for("Fridge")["canRefrigerate"] is True
    assert flags_for("Zorblax") == {}
    # Tuning dictionaries are not capabilities: only literal `true` flags are kept.
    assert all(v is True for flags in types.values() for v in flags.values())


def test_the_benchmarks_abesim_list_is_in_the_repo() -> None:
    kinds = [ln.split("\t")[0] for ln in ABESIM_KINDS.read_text().splitlines() if "\t" in ln]
    assert len(kinds) == 155
    assert {"Masher", "Tabasco", "EggSeparator", "PepperShaker", "Abe"} <= set(kinds)


def test_the_projects_own_dump_is_typed_as_common_sense_says(classifier: Classifier) -> None:
    items = graspable_items(MINI_DUMP)
    typed = classifier.classify_items(items)
    wrong = {
        name: (items[name][0], c.type, c.evidence)
        for name, c in typed.items()
        if c.type != EXPECTED[items[name][0]]
    }
    assert wrong == {}
    assert all(c.source in ("properties", "ontology") for c in typed.values())


def test_own_dump_decisions_and_their_provenance(classifier: Classifier) -> None:
    typed = classifier.classify_items(graspable_items(MINI_DUMP))
    shown = {name: (c.type, c.source) for name, c in typed.items()}
    assert shown["cookingKnife"] == ("utensil", "properties")
    assert typed["cookingKnife"].evidence == "canCut"
    assert shown["mediumBowl1"] == ("vessel", "properties")
    assert shown["redOnion"] == ("perishable", "ontology")
    assert typed["redOnion"].resource == "wn:purple_onion.n.01"
    assert typed["flourBag"].rule == "stripped 'bag'"
    # A graspable kettle is WordNet's pot: a vessel the robot carries.
    assert typed["kettle"].evidence.startswith("kettle.n.01 > pot.n.01 (holds things)")


def test_own_dumps_immobile_appliance_is_a_device(classifier: Classifier) -> None:
    dump = json.loads(MINI_DUMP.read_text())
    toaster = dump["toaster"]
    assert toaster["immobile"] is True
    fixture = classify_fixture(toaster["type"], False, toaster["fn"].get("turnable") is True)
    assert (fixture.type, fixture.source) == ("device", "properties")
    assert classifier.classify("Toaster").type == "device"
    item = classifier.classify_items({"toaster": ("Toaster", {"immobile": True})})["toaster"]
    assert item.type == "device"


@pytest.mark.parametrize(
    ("kind", "expected"),
    [
        ("PepperShaker", "vessel"), ("AllspiceShaker", "vessel"), ("CuminShaker", "vessel"),
        ("Tabasco", "nonperishable"), ("Marshmallow", "nonperishable"),
        ("AlmondFlakes", "nonperishable"), ("EggSeparator", "utensil"), ("Sift", "utensil"),
        ("KitchenCabinet", "notclopenablestorage"), ("KitchenCounter", "notclopenablestorage"),
        ("KitchenSink", "not_an_item"), ("Table", "not_an_item"), ("Chair", "not_an_item"),
        ("Floor", "not_an_item"), ("Wall", "not_an_item"), ("Abe", "not_an_item"),
    ],
)  # fmt: skip
def test_the_kinds_that_fell_to_the_old_default_are_typed(
    classifier: Classifier, kind: str, expected: str
) -> None:
    result = classifier.classify(kind)
    assert result.type == expected, result.evidence
    assert result.source != "default"
