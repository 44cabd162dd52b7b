"""The compound rules a kitchen reads from a name's words, beyond WordNet's lemma."""

from __future__ import annotations

import pytest

from ontology_client import Classifier


@pytest.fixture(scope="module")
def classifier() -> Classifier:
    return Classifier()


@pytest.mark.parametrize(
    ("kind", "expected", "said"),
    [
        # A container goods are sold in is the goods, even where WordNet has the compound.
        ("beer_bottle", "nonperishable", "beer"),
        ("soda_can", "nonperishable", "soft_drink"),
        ("milk_carton", "perishable", "milk"),
        ("tea_bags", "nonperishable", "tea"),
        ("cereal_box", "nonperishable", "cereal"),
        # ... unless what it holds is no provision: then the container.
        ("water_bottle", "vessel", "bottle"),
        ("water_jug", "vessel", "jug"),
        ("lunch_box", "vessel", "box"),
        # Kept jars and kitchen containers stay containers.
        ("cookie_jar", "vessel", "jar"),
        ("storage_container", "vessel", "container"),
        # A tin named for a baked good is bakeware.
        ("pie_tin", "vessel", "bakeware"),
        ("tin_of_tomatoes", "nonperishable", "canned"),
        # The words of the name: dried, canned, frozen, electric, paper.
        ("dried_basil", "nonperishable", "dried"),
        ("onion_powder", "nonperishable", "dried"),
        ("chili_flakes", "nonperishable", "dried"),
        ("canned_tuna", "nonperishable", "canned"),
        ("frozen_bagels", "perishable", "frozen"),
        ("electric_kettle", "device", "electric"),
        ("kettle_non_electric", "vessel", "kettle"),
        ("paper_plate", "disposable", "paper"),
        ("sausage_roll", "perishable", "filled with sausage"),
    ],
)
def test_compound_rules(classifier: Classifier, kind: str, expected: str, said: str) -> None:
    result = classifier.classify(kind)
    assert result.type == expected, result.evidence
    assert said in result.evidence, result.evidence


@pytest.mark.parametrize(
    ("kind", "synset"),
    [
        ("canister", "canister.n.02"),  # a container, not only some artifact (case shot)
        ("casserole", "casserole.n.02"),  # the vessel the dish is named after
        ("ramekin", "ramekin.n.02"),
    ],
)
def test_sense_choice_prefers_what_says_more(
    classifier: Classifier, kind: str, synset: str
) -> None:
    result = classifier.classify(kind)
    assert result.resource == f"wn:{synset}", result.evidence
    assert result.type == "vessel"


def test_a_modifier_is_read_only_when_no_head_is_known(classifier: Classifier) -> None:
    assert classifier.classify("PeeledRedOnion").rule == "stripped 'peeled'"
    result = classifier.classify("almond_zorblax")
    assert result.rule == "head unknown; modifier", result.evidence
    assert result.type == "nonperishable"
