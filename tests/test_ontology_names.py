"""Name resolution: scene kinds to DBpedia resource names, with the rule recorded."""

from __future__ import annotations

import pytest

from ontology_client.names import Candidate, candidates, resolve, resolve_all
from ontology_client.sources import LocalGraphSource


@pytest.fixture(scope="module")
def graph() -> LocalGraphSource:
    return LocalGraphSource()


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
    ("kind", "resource", "rule"),
    [
        ("PeeledRedOnion", "Red_onion", "stripped 'peeled'"),
        ("RedOnion", "Red_onion", "CamelCase"),
        ("ChoppedOnion", "Onion", "stripped 'chopped'"),
        ("SugarBag", "Sugar", "stripped 'bag'"),
        ("MediumBowl", "Bowl", "stripped 'medium'"),
        ("LargeBowl", "Bowl", "stripped 'large'"),
        ("CookingKnife", "Chef's_knife", "CamelCase; redirect Cooking_knife -> Chef's_knife"),
        ("GratedMozzarellaBag", "Mozzarella", "stripped 'grated', 'bag'"),
        ("ButterBag", "Butter", "stripped 'bag'"),
        ("FreshCilantro", "Coriander", "stripped 'fresh'; redirect Cilantro -> Coriander"),
        ("VanillaExtractBag", "Vanilla_extract", "stripped 'bag'"),
        ("AlmondExtractBag", "Almond_extract", "stripped 'bag'"),
        ("FetaCheese", "Feta", "CamelCase; redirect Feta_cheese -> Feta"),
        (
            "CiderVinegar",
            "Apple_cider_vinegar",
            "CamelCase; redirect Cider_vinegar -> Apple_cider_vinegar",
        ),
        ("BakingTray", "Sheet_pan", "CamelCase; redirect Baking_tray -> Sheet_pan"),
        ("frying_pan", "Frying_pan", "snake_case"),
        ("Frying_pan", "Frying_pan", "as given"),
        ("Chef's_knife", "Chef's_knife", "as given"),
        ("Orange", "Orange_(fruit)", "as given; label 'Orange'"),
        ("Eggs", "Egg_as_food", "as given; singular; label 'Egg'"),
        ("FRYING_PAN", "Frying_pan", "as given; case-insensitive name"),
        ("ChickenBreast", "Chicken_as_food", "stripped 'breast'; label 'Chicken'"),
        ("SalmonFillet", "Salmon_as_food", "stripped 'fillet'; label 'Salmon'"),
        ("ChocolateBar", "Chocolate", "stripped 'bar'"),
        ("GarlicBulb", "Garlic", "stripped 'bulb'"),
        ("UnopenedMilkCarton", "Milk", "stripped 'unopened', 'carton'"),
        ("SmokedSalmon", "Smoked_salmon", "CamelCase"),  # the whole name first
        ("SunflowerSeeds", "Sunflower_seed", "CamelCase; singular"),
        ("BayLeaves", "Bay_leaf", "CamelCase; redirect Bay_leaves -> Bay_leaf"),
        ("WheatFlourBag", "Flour", "stripped 'bag'; redirect Wheat_flour -> Flour"),
        ("ElectricKettle", "Kettle", "CamelCase; redirect Electric_kettle -> Kettle"),
        ("Skillet", "Frying_pan", "as given; redirect Skillet -> Frying_pan"),
        ("SautePan", "Sauté_pan", "CamelCase; redirect Saute_pan -> Sauté_pan"),
        ("CannedTomatoes", "Tomato", "stripped 'canned'; singular"),
        ("Parmigiano-reggiano", "Parmigiano-Reggiano", "as given; case-insensitive name"),
        (
            "button mushroom",
            "Agaricus_bisporus",
            "words; redirect Button_mushroom -> Agaricus_bisporus",
        ),
    ],
)
def test_kinds_resolve_to_graph_resources(
    graph: LocalGraphSource, kind: str, resource: str, rule: str
) -> None:
    found = resolve(kind, graph)
    assert found is not None
    assert (found.resource, found.rule) == (resource, rule)


def test_resolve_all_keeps_the_less_specific_fallbacks(graph: LocalGraphSource) -> None:
    # The classifier falls back to these when a specific resource has no category.
    hits = [r.resource for r in resolve_all("PeeledRedOnion", graph)]
    assert hits == ["Red_onion", "Onion"]


def test_unknown_kind_resolves_to_nothing(graph: LocalGraphSource) -> None:
    assert resolve("Zorblax", graph) is None


@pytest.mark.parametrize("kind", ["Onion> } DROP", "Bad{kind}", 'Quote"d'])
def test_names_that_could_break_a_query_are_never_candidates(kind: str) -> None:
    for cand in candidates(kind):
        assert not set(cand.name) & set('<>"{}|^`\\ ')


@pytest.mark.parametrize(("kind", "error"), [("", ValueError), ("   ", ValueError), (3, TypeError)])
def test_bad_kinds_are_rejected(kind: object, error: type[Exception]) -> None:
    with pytest.raises(error, match="kind"):
        candidates(kind)  # type: ignore[arg-type]
