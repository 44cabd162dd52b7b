"""AbeSim world dumps, typed as common sense says: every graspable entry's `type`,
with its `fn` flags as the simulator properties, through `classify_items`.

The paper's own dumps are bundled under scenes/ with AbeSim's file names; a small
dump of this project's own (tests/fixtures/ontology/mini_dump.json) always runs.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from test_ontology_classifier import ABESIM_EXPECTED

from ontology_client import Classifier, classify_fixture

HERE = Path(__file__).resolve().parent
MINI_DUMP = HERE / "fixtures" / "ontology" / "mini_dump.json"
BUNDLED = HERE.parent / "scenes"  # AbeSim's dumps, bundled under their own names
BUNDLED_DUMPS = ("broccoliSaladInitialState.json", "almondCookiesInitialState.json")

# Common sense, with the dump's flags: fresh produce, dairy, meat and opened
# jars of mayonnaise go to the fridge; sugar, flour, oils, vinegars, spices and
# extracts to the pantry; knives, whisks and mashers are utensils; bowls,
# pots, pans, colanders, baking trays (and a cutting board, which AbeSim lets
# hold the cut pieces) are vessels. AbeSim's BakingSheet is a liner for the
# tray (canLine): a utensil.
EXPECTED: dict[str, str] = {
    **ABESIM_EXPECTED,  # the shared dumps' kinds, as the classifier tests expect them
    # the project's own dump
    "WheatFlourBag": "nonperishable", "Kettle": "vessel",
}
# What the graph alone says, without the flags (a baking sheet is then a sheet
# pan, and a cutting board the tool it usually is).
EXPECTED_WITHOUT_FLAGS = {**EXPECTED, "BakingSheet": "vessel", "CuttingBoard": "utensil"}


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
    c = Classifier()
    c.load()
    return c


def check_dump(classifier: Classifier, path: Path) -> None:
    items = graspable_items(path)
    assert items, f"{path}: no graspable entries"
    unknown = sorted({kind for kind, _ in items.values()} - EXPECTED.keys())
    assert not unknown, f"add common-sense expectations for {unknown}"
    typed = classifier.classify_items(items)
    wrong = {
        name: (items[name][0], c.type, c.source, c.evidence)
        for name, c in typed.items()
        if c.type != EXPECTED[items[name][0]]
    }
    assert wrong == {}
    assert all(c.source in ("properties", "ontology") for c in typed.values()), typed
    # The graph alone types every kind too: nothing falls to the default.
    bare = classifier.classify_items({name: (kind, None) for name, (kind, _) in items.items()})
    assert {n: c.source for n, c in bare.items() if c.source != "ontology"} == {}
    assert {
        n: c.type for n, c in bare.items() if c.type != EXPECTED_WITHOUT_FLAGS[items[n][0]]
    } == {}


@pytest.mark.parametrize("dump", BUNDLED_DUMPS)
def test_the_papers_dumps_are_typed_as_common_sense_says(classifier: Classifier, dump: str) -> None:
    path = BUNDLED / dump
    check_dump(classifier, path)


def test_the_projects_own_dump_is_typed_as_common_sense_says(classifier: Classifier) -> None:
    check_dump(classifier, MINI_DUMP)


def test_own_dump_decisions_and_their_provenance(classifier: Classifier) -> None:
    items = graspable_items(MINI_DUMP)
    typed = classifier.classify_items(items)
    shown = {name: (c.type, c.source, c.evidence) for name, c in typed.items()}
    assert shown["cookingKnife"] == ("utensil", "properties", "canCut")
    assert shown["mediumBowl1"] == ("vessel", "properties", "canContain")
    assert shown["redOnion"] == ("perishable", "ontology", "dbc:Root_vegetables")
    assert shown["mayonnaiseJar"] == ("perishable", "ontology", "dbc:Sauces")
    assert shown["flourBag"] == ("nonperishable", "ontology", "dbc:Flour")
    assert shown["ciderVinegarBottle"] == ("nonperishable", "ontology", "dbc:Vinegars")
    # A graspable kettle is an appliance the robot can carry: not a device.
    assert shown["kettle"] == (
        "vessel",
        "ontology",
        "dbc:Cooking_vessels; a movable appliance, so not a device",
    )
    assert typed["flourBag"].rule == "stripped 'bag'; redirect Wheat_flour -> Flour"


def test_own_dumps_immobile_appliance_is_a_device(classifier: Classifier) -> None:
    dump = json.loads(MINI_DUMP.read_text())
    toaster = dump["toaster"]
    assert toaster["immobile"] is True
    # As a fixture its flags decide (it switches: a device) ...
    fixture = classify_fixture(toaster["type"], False, toaster["fn"].get("turnable") is True)
    assert (fixture.type, fixture.source) == ("device", "properties")
    # ... and the graph agrees when asked what the kind is, or for an immobile item.
    assert classifier.classify("Toaster").type == "device"
    item = classifier.classify_items({"toaster": ("Toaster", {"immobile": True})})["toaster"]
    assert (item.type, item.evidence) == ("device", "dbc:Home_appliances")
