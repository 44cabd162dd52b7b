"""The rule table from WordNet classes to the domain's types, the kitchen sense
choice, and the override file, on real object names."""

from __future__ import annotations

from pathlib import Path

import pytest

from ontology_client import Classifier
from ontology_client.rules import SENSE_TIERS, class_overrides, overrides, rule_table
from ontology_client.vocabulary import KIND_TYPES
from ontology_client.wordnet import LEXNAMES, shared_index


@pytest.fixture(scope="module")
def classifier() -> Classifier:
    return Classifier()


# Real names as simulators write them (none of these is an AbeSim type, so WordNet
# decides), with the type common sense gives the kind.
@pytest.mark.parametrize(
    ("kind", "expected"),
    [
        ("saucepan", "vessel"), ("frying_pan", "vessel"), ("pot", "vessel"),
        ("mixing_bowl", "vessel"), ("wine_glass", "vessel"), ("salt_shaker", "vessel"),
        ("teapot", "vessel"), ("colander", "vessel"), ("kettle", "vessel"),
        ("scissors", "utensil"), ("ladle", "utensil"), ("spatula", "utensil"),
        ("whisk", "utensil"), ("corkscrew", "utensil"), ("rolling_pin", "utensil"),
        ("grater", "utensil"), ("cutting_board", "utensil"), ("placemat", "utensil"),
        ("candle", "utensil"), ("dish_towel", "utensil"), ("tongs", "utensil"),
        ("apple", "perishable"), ("bacon", "perishable"), ("milk", "perishable"),
        ("yogurt", "perishable"), ("mayonnaise", "perishable"), ("salmon", "perishable"),
        ("strawberries", "perishable"), ("orange_juice", "perishable"),
        ("cider_vinegar", "nonperishable"), ("flour", "nonperishable"),
        ("sugar", "nonperishable"), ("rice", "nonperishable"), ("olive_oil", "nonperishable"),
        ("raisins", "nonperishable"), ("honey", "nonperishable"), ("soap", "nonperishable"),
        ("detergent", "nonperishable"), ("soy_sauce", "nonperishable"),
        ("paper_towel", "disposable"),
        ("toaster", "device"), ("blender", "device"), ("dishwasher", "device"),
        ("microwave", "device"), ("coffee_maker", "device"),
        ("table", "not_an_item"), ("chair", "not_an_item"), ("cabinet", "not_an_item"),
        ("sink", "not_an_item"), ("countertop", "not_an_item"), ("houseplant", "not_an_item"),
        ("robot", "not_an_item"), ("wall", "not_an_item"),
    ],
)  # fmt: skip
def test_real_names_are_typed_as_common_sense_says(
    classifier: Classifier, kind: str, expected: str
) -> None:
    result = classifier.classify(kind)
    assert (result.type, result.source) == (expected, "ontology"), result.evidence


@pytest.mark.parametrize(
    ("kind", "synset", "type_", "passed"),
    [
        ("masher", "masher.n.02", "utensil", "not wolf.n.04 (noun.person)"),
        ("tabasco", "tabasco.n.02", "nonperishable", "not tabasco.n.01 (noun.location)"),
        ("scale", "scale.n.07", "device", "not scale.n.01 (noun.relation)"),  # weighing scale
        ("pepper", "pepper.n.03", "nonperishable", "not pepper.n.01 (noun.plant)"),
        ("plate", "plate.n.04", "vessel", "not home_plate.n.01 (noun.artifact)"),
        ("pan", "pan.n.01", "vessel", ""),
    ],
)
def test_the_kitchen_sense_is_chosen_and_the_evidence_says_which(
    classifier: Classifier, kind: str, synset: str, type_: str, passed: str
) -> None:
    result = classifier.classify(kind)
    assert (result.resource, result.type) == (f"wn:{synset}", type_)
    assert result.evidence.startswith(synset)
    assert passed in result.evidence


def test_the_issues_chains_are_the_evidence(classifier: Classifier) -> None:
    assert classifier.classify("saucepan").evidence.startswith("saucepan.n.01 > pan.n.01")
    assert classifier.classify("salt_shaker").evidence.startswith("saltshaker.n.01 > shaker.n.03")
    bacon = classifier.classify("bacon")
    assert bacon.evidence.startswith("bacon.n.01 > cut_of_pork.n.01 > cut.n.06 > meat.n.01")


@pytest.mark.parametrize(
    ("kind", "type_", "lemma_rule"),
    [
        ("EggSeparator", "utensil", "dropped 'egg'"),  # the head noun, in a kitchen
        ("saucepan_with_lid", "vessel", "cut at 'with'; snake_case"),
        ("kettle_non_electric", "vessel", "cut at 'non'; snake_case"),
        ("muffin_tin", "vessel", "snake_case"),  # the override: a baking pan
        ("baking_sheet", "vessel", "snake_case"),  # the override: WordNet's cookie sheet
        ("TableSpoon", "utensil", "CamelCase; joined"),
        ("Strawberries", "perishable", "as given; singular"),
        ("knives", "utensil", "snake_case; singular"),
        ("AllspiceShaker", "vessel", "dropped 'allspice'"),
        ("CinnamonShaker", "vessel", "dropped 'cinnamon'"),
        ("SugarBag", "nonperishable", "stripped 'bag'"),
        ("PeeledRedOnion", "perishable", "stripped 'peeled'"),
    ],
)
def test_compounds_and_plurals(
    classifier: Classifier, kind: str, type_: str, lemma_rule: str
) -> None:
    result = classifier.classify(kind, {})  # {}: no scene flags (AbeSim's may still count)
    assert result.type == type_, result.evidence
    if result.source == "ontology":
        assert result.rule == lemma_rule


def test_every_rule_names_a_shipped_synset() -> None:
    index = shared_index()
    names = {s.name for s in index.ancestry(_all_ids(index)).values()}
    missing = [rule.synset for rule in rule_table() if rule.synset not in names]
    assert missing == []
    assert {rule.type for rule in rule_table()} <= set(KIND_TYPES)
    assert rule_table()[: len(class_overrides())] == class_overrides()  # corrections first


def test_a_class_override_carries_its_hyponyms(classifier: Classifier) -> None:
    soup_ladle = classifier.classify("soup_ladle")
    assert soup_ladle.type == "utensil"
    assert soup_ladle.evidence.startswith("soup_ladle.n.01 > ladle.n.01 (override: WordNet files")


def test_sense_tiers_name_lexicographer_files() -> None:
    assert set(SENSE_TIERS) <= set(LEXNAMES)


def test_every_override_says_why_and_names_a_shipped_synset() -> None:
    index = shared_index()
    table = overrides()
    assert table
    for word, entry in table.items():
        assert entry.why and word == word.lower() and " " not in word
        if entry.synset is not None:
            senses = index.senses([entry.synset.split(".")[0]])
            assert entry.synset in {s.name for ss in senses.values() for s in ss}, word


def test_a_bad_override_file_is_refused_with_the_rule(tmp_path: Path) -> None:
    bad = tmp_path / "overrides.toml"
    bad.write_text('[words.x]\ntype = "perishable"\n')  # no `why`
    with pytest.raises(ValueError, match=r"\[words.x\] needs `why`"):
        overrides(bad)
    bad.write_text('[synsets."x.n.01"]\ntype = "food"\nwhy = "no such type"\n')
    with pytest.raises(ValueError, match=r"needs `why` and a `type`"):
        class_overrides(bad)


def _all_ids(index: object) -> list[str]:
    """Every synset a rule could name: the ancestry of every lemma's shipped senses."""
    from ontology_client.wordnet import WordNetIndex

    assert isinstance(index, WordNetIndex)
    words = {rule.synset.split(".")[0] for rule in rule_table()}
    return [s.id for ss in index.senses(words).values() for s in ss if s.shipped]
