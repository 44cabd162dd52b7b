"""The embedded knowledge graph: coverage and consistency, so it can grow safely."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from ontology_client.errors import KnowledgeGraphError
from ontology_client.queries import QUERIES
from ontology_client.sources import LocalGraphSource, default_graph_path, graph_stats
from ontology_client.vocabulary import DBO, DBR, DCTERMS, RDFS, is_category, local_name

# The concepts the first issue asked for, by resource name.
REQUIRED = [
    "Onion",
    "Red_onion",
    "Apple",
    "Banana",
    "Tomato",
    "Broccoli",
    "Carrot",
    "Potato",
    "Lettuce",
    "Cucumber",
    "Bell_pepper",
    "Garlic",
    "Coriander",
    "Cilantro",
    "Parsley",
    "Basil",
    "Lemon",
    "Orange_(fruit)",
    "Strawberry",
    "Butter",
    "Milk",
    "Cheese",
    "Mozzarella",
    "Feta",
    "Egg_as_food",
    "Bacon",
    "Chicken_as_food",
    "Beef",
    "Fish_as_food",
    "Bread",
    "Sugar",
    "Flour",
    "Salt",
    "Black_pepper",
    "Olive_oil",
    "Vinegar",
    "Vanilla_extract",
    "Almond_extract",
    "Rice",
    "Pasta",
    "Honey",
    "Bowl",
    "Mixing_bowl",
    "Knife",
    "Kitchen_knife",
    "Chef's_knife",
    "Cooking_knife",
    "Whisk",
    "Spoon",
    "Fork",
    "Spatula",
    "Ladle",
    "Cutting_board",
    "Frying_pan",
    "Saucepan",
    "Cooking_pot",
    "Colander",
    "Baking_tray",
    "Sheet_pan",
    "Baking_sheet",
    "Plate_(dishware)",
    "Cup",
    "Glass_(drinkware)",
    "Jar",
    "Toaster",
    "Blender",
    "Kettle",
    "Microwave_oven",
]
# The second issue: at least 300 kitchen concepts, one or more of each group.
REQUIRED_GROUPS = {
    "fruit": ["Peach", "Mango", "Raspberry", "Grapefruit", "Kiwifruit"],
    "vegetables": ["Leek", "Kale", "Asparagus", "Beetroot", "Chili_pepper"],
    "herbs": ["Mint", "Rosemary", "Thyme", "Salvia_officinalis"],
    "dairy and eggs": ["Sour_cream", "Ricotta", "Crème_fraîche", "Egg_yolk"],
    "meat and fish": ["Lamb_and_mutton", "Salami", "Shrimp", "Tuna", "Cod"],
    "prepared foods": ["Soup", "Salad", "Pizza", "Lasagna", "Omelette", "Hummus"],
    "flours": ["Whole_wheat_flour", "Corn_starch", "Almond_meal"],
    "sugars": ["Brown_sugar", "White_sugar", "Molasses"],
    "oils": ["Canola_oil", "Coconut_oil", "Sesame_oil"],
    "vinegars": ["Balsamic_vinegar", "Rice_vinegar", "Wine_vinegar"],
    "spices": ["Turmeric", "Cardamom", "Clove", "Saffron"],
    "grains": ["Quinoa", "Barley", "Couscous", "Basmati"],
    "canned goods": ["Canned_food", "Baked_beans", "Coconut_milk", "Tomato_paste"],
    "baking mixes": ["Cake_mix", "Pancake_mix", "Baking_powder", "Baker's_yeast"],
    "cutlery": ["Tablespoon", "Steak_knife", "Santoku", "Fork"],
    "utensils": ["Piping_bag", "Pastry_brush", "Zester", "Salad_spinner"],
    "cookware": ["Sauté_pan", "Roasting_pan", "Pressure_cooker", "Wok"],
    "bakeware": ["Cake_pan", "Loaf_pan", "Springform_pan", "Muffin_tin"],
    "containers": ["Mason_jar", "Lunch_box", "Cookie_jar", "Vacuum_flask"],
    "appliances": ["Slow_cooker", "Rice_cooker", "Air_fryer", "Dishwasher", "Oven"],
}
# The categories the issue names, each used by some concept and asked by some query.
ISSUE_CATEGORIES = [
    "Edible_fruits", "Fruit_vegetables", "Root_vegetables", "Leaf_vegetables", "Herbs",
    "Dairy_products", "Cheeses", "Meat", "Spices", "Condiments", "Cookware_and_bakeware",
    "Cooking_vessels", "Kitchen_knives", "Kitchenware", "Home_appliances",
]  # fmt: skip


@pytest.fixture(scope="module")
def source() -> LocalGraphSource:
    return LocalGraphSource()


def concepts(source: LocalGraphSource) -> list[str]:
    graph: Any = source.graph
    from rdflib import URIRef

    return sorted(
        local_name(str(s))
        for s in set(graph.subjects(URIRef(RDFS + "label"), None))
        if str(s).startswith(DBR) and not is_category(str(s))
    )


def redirects(source: LocalGraphSource) -> dict[str, str]:
    graph: Any = source.graph
    from rdflib import URIRef

    return {
        local_name(str(s)): local_name(str(o))
        for s, o in graph.subject_objects(URIRef(DBO + "wikiPageRedirects"))
    }


def test_required_concepts_are_present(source: LocalGraphSource) -> None:
    known = set(concepts(source)) | set(redirects(source))
    assert [name for name in REQUIRED if name not in known] == []


@pytest.mark.parametrize("group", sorted(REQUIRED_GROUPS))
def test_every_group_of_kitchen_concepts_is_present(source: LocalGraphSource, group: str) -> None:
    assert [n for n in REQUIRED_GROUPS[group] if n not in set(concepts(source))] == []


def test_graph_size_is_reported(source: LocalGraphSource) -> None:
    stats = graph_stats(source)
    assert stats["concepts"] == len(concepts(source)) >= 300
    assert stats["redirects"] == len(redirects(source)) >= 150


def test_the_issues_categories_are_used_and_queried(source: LocalGraphSource) -> None:
    graph: Any = source.graph
    from rdflib import URIRef

    used = {local_name(str(o)) for o in graph.objects(None, URIRef(DCTERMS + "subject"))}
    queried = {c for q in QUERIES for c in q.categories}
    assert [c for c in ISSUE_CATEGORIES if c not in used or c not in queried] == []


def test_every_concept_has_one_english_label(source: LocalGraphSource) -> None:
    graph: Any = source.graph
    from rdflib import Literal, URIRef

    for name in concepts(source):
        labels = list(graph.objects(URIRef(DBR + name), URIRef(RDFS + "label")))
        assert len(labels) == 1 and isinstance(labels[0], Literal), name
        assert labels[0].language == "en", name


def test_foods_and_things_are_told_apart(source: LocalGraphSource) -> None:
    # The food queries need `a dbo:Food`; an object typed by a food category would
    # be a mistake in the graph (a sugar bowl is no sugar).
    from ontology_client.queries import NONPERISHABLE, PERISHABLE

    graph: Any = source.graph
    from rdflib import RDF, URIRef

    foods = {local_name(str(s)) for s in graph.subjects(RDF.type, URIRef(DBO + "Food"))}
    food_cats = set(PERISHABLE.categories) | set(NONPERISHABLE.categories)
    subject = URIRef(DCTERMS + "subject")
    for name in concepts(source):
        cats = {local_name(str(o)) for o in graph.objects(URIRef(DBR + name), subject)}
        if name not in foods:
            assert not cats & food_cats, (name, cats & food_cats)


def test_every_concept_answers_exactly_one_type_first(source: LocalGraphSource) -> None:
    # A concept that no query answers would silently get the default.
    names = concepts(source)
    answered: dict[str, list[str]] = {}
    for query in QUERIES:
        for resource in source.match(query, names):
            answered.setdefault(resource, []).append(query.item_type)
    assert [n for n in names if n not in answered] == []


def test_every_redirect_lands_on_a_concept(source: LocalGraphSource) -> None:
    names = set(concepts(source))
    assert {s: t for s, t in redirects(source).items() if t not in names} == {}


def test_every_category_used_is_queried_or_declared(source: LocalGraphSource) -> None:
    graph: Any = source.graph
    from rdflib import URIRef
    from rdflib.namespace import SKOS

    declared = {str(s) for s in graph.subjects(None, SKOS.Concept)}
    used = {str(o) for o in graph.objects(None, URIRef("http://purl.org/dc/terms/subject"))}
    assert used - declared == set()
    queried = {iri for q in QUERIES for iri in q.category_iris}
    assert queried - declared == set(), "a query lists a category no concept can use"


def test_the_graph_is_parsed_once_per_process() -> None:
    assert LocalGraphSource().graph is LocalGraphSource().graph


def test_the_default_graph_ships_inside_the_package() -> None:
    path = default_graph_path()
    assert path.is_file()
    assert path.parent.parent.name == "ontology_client"


def test_a_broken_graph_file_is_a_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.ttl"
    bad.write_text("@prefix dbr: <http://dbpedia.org/resource/> .\ndbr:Onion dbr:is \n")
    with pytest.raises(KnowledgeGraphError, match=r"bad\.ttl: cannot parse"):
        LocalGraphSource(bad).load()
    with pytest.raises(KnowledgeGraphError, match="not found"):
        LocalGraphSource(tmp_path / "missing.ttl").load()
