"""Name resolution: scene kinds to candidate names and WordNet lemmas, with the rule recorded."""

from __future__ import annotations

import pytest

from ontology_client.names import Candidate, candidates, lemmas
from ontology_client.wordnet import noun_exceptions


@pytest.mark.parametrize(
    ("kind", "expected"),
    [
        (
            "PeeledRedOnion",
            [
                ("Peeled_red_onion", "CamelCase"),
                ("Red_onion", "stripped 'peeled'"),
                ("Onion", "stripped 'peeled'; dropped 'red'"),
            ],
        ),
        ("SugarBag", [("Sugar_bag", "CamelCase"), ("Sugar", "stripped 'bag'")]),
        ("MediumBowl", [("Medium_bowl", "CamelCase"), ("Bowl", "stripped 'medium'")]),
        ("MediumBowl3", [("Medium_bowl_3", "CamelCase"), ("Bowl", "stripped 'medium', '3'")]),
        ("CookingKnife", [("Cooking_knife", "CamelCase"), ("Knife", "dropped 'cooking'")]),
        (
            "GratedMozzarellaBag",
            [("Grated_mozzarella_bag", "CamelCase"), ("Mozzarella", "stripped 'grated', 'bag'")],
        ),
        ("BagOfSugar", [("Bag_of_sugar", "CamelCase"), ("Sugar", "stripped 'bag', 'of'")]),
        ("frying_pan", [("Frying_pan", "snake_case"), ("Pan", "dropped 'frying'")]),
        ("Frying_pan", [("Frying_pan", "as given"), ("Pan", "dropped 'frying'")]),
        ("frying pan", [("Frying_pan", "words"), ("Pan", "dropped 'frying'")]),
        ("Onion", [("Onion", "as given")]),
        ("onion", [("Onion", "snake_case")]),
        ("Jar", [("Jar", "as given")]),  # a packaging word alone is the thing itself
        ("Fresh", [("Fresh", "as given")]),  # nothing but a modifier: keep it
        ("Strawberries", [("Strawberries", "as given"), ("Strawberry", "as given; singular")]),
        ("Glass", [("Glass", "as given")]),  # "ss" is not a plural
        ("Parmigiano-Reggiano", [("Parmigiano-Reggiano", "as given")]),
    ],
)
def test_candidates_are_ordered_most_specific_first(
    kind: str, expected: list[tuple[str, str]]
) -> None:
    assert candidates(kind) == tuple(Candidate(n, r) for n, r in expected)


@pytest.mark.parametrize(
    ("kind", "lemma", "rule"),
    [
        ("PeeledRedOnion", "red_onion", "stripped 'peeled'"),
        ("frying_pan", "frying_pan", "snake_case"),
        ("TableSpoon", "tablespoon", "CamelCase; joined"),
        ("Strawberries", "strawberry", "as given; singular"),
        ("knives", "knife", "snake_case; singular"),  # WordNet's exception list
        ("Tomatoes", "tomato", "as given; singular"),
        ("cherries", "cherry", "snake_case; singular"),
        ("saucepan_with_lid", "saucepan", "cut at 'with'; snake_case"),
        ("kettle_non_electric", "kettle", "cut at 'non'; snake_case"),
        ("EggSeparator", "separator", "dropped 'egg'"),
        ("baking_sheet", "baking_sheet", "snake_case"),
        ("muffin_tin", "muffin_tin", "snake_case"),
    ],
)
def test_lemmas_include_compounds_heads_plurals_and_joined_words(
    kind: str, lemma: str, rule: str
) -> None:
    found = {c.name: c.rule for c in lemmas(kind, noun_exceptions())}
    assert found.get(lemma) == rule, found


def test_lemmas_are_tried_most_specific_first() -> None:
    order = [c.name for c in lemmas("GratedMozzarellaBag", noun_exceptions())]
    assert order.index("grated_mozzarella_bag") < order.index("mozzarella")


@pytest.mark.parametrize("kind", ["Onion> } DROP", "Bad{kind}", 'Quote"d'])
def test_names_that_could_break_a_query_are_never_candidates(kind: str) -> None:
    for cand in candidates(kind):
        assert not set(cand.name) & set('<>"{}|^`\\ ')


@pytest.mark.parametrize(("kind", "error"), [("", ValueError), ("   ", ValueError), (3, TypeError)])
def test_bad_kinds_are_rejected(kind: object, error: type[Exception]) -> None:
    with pytest.raises(error, match="kind"):
        candidates(kind)  # type: ignore[arg-type]
