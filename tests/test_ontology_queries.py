"""The SPARQL queries, run directly on the embedded graph with rdflib."""

from __future__ import annotations

from typing import Any

import pytest

from ontology_client.queries import (
    DEVICE,
    NONPERISHABLE,
    PAPER_QUERIES,
    PERISHABLE,
    QUERIES,
    UTENSIL,
    VESSEL,
    CategoryQuery,
    resolve_names_query,
    resolve_variants_query,
)
from ontology_client.sources import LocalGraphSource
from ontology_client.vocabulary import local_name


@pytest.fixture(scope="module")
def source() -> LocalGraphSource:
    return LocalGraphSource()


def run_text(source: LocalGraphSource, text: str) -> dict[str, set[str]]:
    graph: Any = source.graph
    out: dict[str, set[str]] = {}
    for x, category in graph.query(text):
        out.setdefault(local_name(str(x)), set()).add(local_name(str(category)))
    return out


def test_the_papers_two_queries_are_perishable_and_utensil() -> None:
    assert [q.item_type for q in PAPER_QUERIES] == ["perishable", "utensil"]


def test_perishable_query_finds_fresh_foods_only(source: LocalGraphSource) -> None:
    found = run_text(source, PERISHABLE.render(None))
    for food in (
        "Onion",
        "Red_onion",
        "Apple",
        "Banana",
        "Tomato",
        "Butter",
        "Milk",
        "Mozzarella",
        "Feta",
        "Egg_as_food",
        "Bacon",
        "Chicken_as_food",
        "Coriander",
    ):
        assert food in found, food
    for other in ("Sugar", "Flour", "Olive_oil", "Whisk", "Bowl", "Chef's_knife"):
        assert other not in found, other
    assert found["Banana"] >= {"Edible_fruits"}


def test_utensil_query_finds_tools_only(source: LocalGraphSource) -> None:
    found = run_text(source, UTENSIL.render(None))
    for tool in (
        "Whisk",
        "Chef's_knife",
        "Kitchen_knife",
        "Knife",
        "Spoon",
        "Fork",
        "Spatula",
        "Ladle_(spoon)",
        "Cutting_board",
        "Sheet_pan",
        "Toaster",
    ):
        assert tool in found, tool
    for other in ("Onion", "Butter", "Sugar", "Bowl", "Jar"):
        assert other not in found, other


def test_food_queries_require_dbo_food(source: LocalGraphSource) -> None:
    # The Kettle sits in Cooking_vessels; a category alone must not make it a food,
    # and a food category must not type a non-food.
    found = run_text(source, NONPERISHABLE.render(None)) | run_text(source, PERISHABLE.render(None))
    assert "Kettle" not in found
    assert "Frying_pan" not in found


def test_values_block_restricts_the_query_to_the_batch(source: LocalGraphSource) -> None:
    found = run_text(source, PERISHABLE.render(["Onion", "Red_onion", "Sugar", "Whisk", "Nope"]))
    assert set(found) == {"Onion", "Red_onion"}
    found = run_text(source, VESSEL.render(["Chef's_knife", "Frying_pan", "Glass_(drinkware)"]))
    assert set(found) == {"Frying_pan", "Glass_(drinkware)"}


@pytest.mark.parametrize("query", QUERIES, ids=lambda q: q.name)
def test_prepared_batch_matches_the_query_text(
    source: LocalGraphSource, query: CategoryQuery
) -> None:
    # The local source splices batches into a prepared query's algebra; it must
    # answer exactly what the plain text answers (the text is what an endpoint gets).
    everything = sorted(
        local_name(str(s))
        for s in source.graph.subjects()  # type: ignore[attr-defined]
        if str(s).startswith("http://dbpedia.org/resource/")
        and not str(s).startswith("http://dbpedia.org/resource/Category:")
    )
    by_text = run_text(source, query.render(everything))
    by_prepared = source.match(query, everything)
    assert {r: set(c) for r, c in by_prepared.items()} == by_text
    assert by_text  # every query answers something on the embedded graph


def test_evidence_order_follows_the_query_list(source: LocalGraphSource) -> None:
    # Grape is in Berries and Edible_fruits; Edible_fruits is listed first.
    assert source.match(PERISHABLE, ["Grape"]) == {"Grape": ("Edible_fruits", "Berries")}


def test_template_shows_the_values_placeholder() -> None:
    for query in QUERIES:
        assert "VALUES ?x { $candidates }" in query.template
        assert "?category" in query.template


def test_awkward_names_are_written_as_full_iris() -> None:
    text = PERISHABLE.render(["Chef's_knife", "Orange_(fruit)", "Onion"])
    assert "<http://dbpedia.org/resource/Chef's_knife>" in text
    assert "<http://dbpedia.org/resource/Orange_(fruit)>" in text
    assert "dbr:Onion" in text
    assert "<http://dbpedia.org/resource/Category:Eggs_(food)>" in text


def test_names_cannot_escape_the_values_block() -> None:
    text = PERISHABLE.render(["Onion> } ?x ?y ?z . {"])
    assert "Onion%3E%20%7D%20" in text
    assert text.count("{") == text.count("}")


def test_device_query_finds_appliances_only(source: LocalGraphSource) -> None:
    found = run_text(source, DEVICE.render(None))
    for device in ("Toaster", "Blender", "Kettle", "Microwave_oven", "Oven", "Slow_cooker"):
        assert device in found, device
    for other in ("Whisk", "Frying_pan", "Bowl", "Onion", "Chef's_knife"):
        assert other not in found, other


def test_precedence_puts_foods_first_and_devices_before_vessels() -> None:
    order = [q.name for q in QUERIES]
    assert order == ["perishable", "nonperishable", "device", "vessel", "utensil", "disposable"]


def _rows(source: LocalGraphSource, text: str) -> list[dict[str, str]]:
    graph: Any = source.graph
    return [
        {str(k): str(v) for k, v in row.asdict().items()}  # type: ignore[union-attr]
        for row in graph.query(text)
    ]


def test_the_name_lookup_query_finds_resources_and_redirects(source: LocalGraphSource) -> None:
    # The endpoint's lookup, run here with rdflib: the same answers as the local index.
    rows = _rows(source, resolve_names_query(["Onion", "Cilantro", "Chef's_knife", "Nope"]))
    by_x = {local_name(r["x"]): r for r in rows}
    assert set(by_x) == {"Onion", "Cilantro", "Chef's_knife"}
    assert local_name(by_x["Cilantro"]["t1"]) == "Coriander"
    assert "t1" not in by_x["Onion"]


def test_the_variant_lookup_query_finds_spellings_and_labels(source: LocalGraphSource) -> None:
    rows = _rows(source, resolve_variants_query(["Frying_pan", "Zz"], ["Orange", 'Say "hi"']))
    spelled = {local_name(r["x"]) for r in rows if "label" not in r}
    labelled = {local_name(r["x"]): r["label"] for r in rows if "label" in r}
    assert spelled == {"Frying_pan"}
    assert labelled == {"Orange_(fruit)": "Orange"}


def test_lookup_queries_escape_what_scene_files_could_inject() -> None:
    text = resolve_variants_query(["A> } ?s ?p ?o {"], ['x" } DROP ALL { "'])
    assert "A%3E%20%7D%20" in text
    assert 'x\\" } DROP ALL { \\"' in text
