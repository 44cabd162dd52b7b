"""The SPARQL queries that type kitchen objects from DBpedia categories.

The abort paper asked DBpedia two questions: which `dbo:Food` resources sit in
a fresh-produce, dairy or meat category (perishables, they go to the fridge),
and which resources sit in a kitchenware, cookware, knives or utensils
category (utensils, they are put away). The executive also needs pantry
foods, vessels and throw-away items, so three more queries ask the same kind
of question with other categories.

Every query is one text for both the embedded graph and a remote endpoint:
the candidate resources arrive in a `VALUES ?x { ... }` block, so a whole
scene is classified with one round trip per query, and each answer row binds
`?category`, which becomes the classification's evidence. Category lists are
ordered from the most telling to the least: when a resource sits in several,
the first listed is the evidence.

Adding a concept is adding Turtle to `data/kitchen.ttl` with one of the
categories below; only a new category needs an edit here.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Final

from ontology_client.vocabulary import (
    DBC,
    DBO,
    DBR,
    DCTERMS,
    ItemType,
    category_iri,
    iri_ref,
)

PREFIXES: Final = (
    f"PREFIX dbo: <{DBO}>\nPREFIX dbr: <{DBR}>\nPREFIX dbc: <{DBC}>\nPREFIX dcterms: <{DCTERMS}>\n"
)


@dataclass(frozen=True)
class CategoryQuery:
    """One classification question: resources in these categories are of this type.

    `foods_only` adds the paper's `?x a dbo:Food` constraint, which keeps a
    category such as Sugar from typing a sugar bowl as an ingredient.
    """

    name: str
    item_type: ItemType
    categories: tuple[str, ...]
    foods_only: bool
    doc: str

    def render(self, resources: Iterable[str] | None) -> str:
        """The SPARQL text for these candidate resources (DBpedia local names).

        With `resources=None` the `VALUES ?x` block is left out and the query
        lists every matching resource of the graph, as the paper's did.
        """
        if resources is None:
            return self._build(None)
        return self._build(" ".join(_term(DBR, "dbr", r) for r in resources))

    @property
    def template(self) -> str:
        """The query as shown to people: `$candidates` stands for the batch."""
        return self._build("$candidates")

    def _build(self, candidates: str | None) -> str:
        # The candidate block comes first and the category block last: rdflib
        # then binds ?x before matching triples (0.5 ms instead of 50 ms when
        # the category block came first, measured on a 400-concept graph).
        lines = [PREFIXES + "SELECT ?x ?category WHERE {"]
        if candidates is not None:
            lines.append(f"  VALUES ?x {{ {candidates} }}")
        if self.foods_only:
            lines.append("  ?x a dbo:Food ;\n     dcterms:subject ?category .")
        else:
            lines.append("  ?x dcterms:subject ?category .")
        cats = "\n    ".join(_term(DBC, "dbc", c) for c in self.categories)
        lines.append(f"  VALUES ?category {{\n    {cats}\n  }}")
        lines.append("}")
        return "\n".join(lines) + "\n"

    def rank(self, category: str) -> int:
        """Position of a category (IRI or local name) in the list; lower is more telling."""
        name = category[len(DBC) :] if category.startswith(DBC) else category
        try:
            return self.categories.index(name)
        except ValueError:
            return len(self.categories)

    @property
    def category_iris(self) -> tuple[str, ...]:
        """The categories as full IRIs, for tests and for remote sources."""
        return tuple(category_iri(c) for c in self.categories)


_PLAIN_LOCAL = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*")


def _term(namespace: str, prefix: str, name: str) -> str:
    """`dbc:Sugar` when the name is a plain prefixed name, else a full `<IRI>`.

    Names such as `Eggs_(food)` or `Chef's_knife` are legal IRIs but not legal
    prefixed names without escapes, which not every endpoint parses alike.
    """
    if _PLAIN_LOCAL.fullmatch(name):
        return f"{prefix}:{name}"
    return iri_ref(namespace + name)


#: The paper's first query: fresh foods that spoil outside the fridge. Sauces
#: are here on purpose: most want the fridge once opened, and a needless trip to
#: the fridge is harmless while a spoiled jar is not.
PERISHABLE: Final = CategoryQuery(
    name="perishable",
    item_type="perishable",
    categories=(
        "Edible_fruits",
        "Fruit_vegetables",
        "Root_vegetables",
        "Leaf_vegetables",
        "Vegetables",
        "Herbs",
        "Edible_fungi",
        "Dairy_products",
        "Cheeses",
        "Eggs_(food)",
        "Meat",
        "Poultry",
        "Seafood",
        "Sauces",
        "Berries",
        "Citrus",
        "Onions",
    ),
    foods_only=True,
    doc="dbo:Food resources in a fresh-produce, dairy, egg, meat, fish or sauce category",
)

#: Pantry foods: they keep at room temperature and are put away in a cabinet.
NONPERISHABLE: Final = CategoryQuery(
    name="nonperishable",
    item_type="nonperishable",
    categories=(
        "Sugar",
        "Flour",
        "Cooking_oils",
        "Spices",
        "Condiments",
        "Edible_salt",
        "Vinegars",
        "Flavorings",
        "Sweeteners",
        "Leavening_agents",
        "Food_additives",
        "Staple_foods",
        "Pasta",
        "Cereals",
        "Breads",
        "Edible_nuts_and_seeds",
        "Chocolate",
        "Coffee",
        "Tea",
    ),
    foods_only=True,
    doc="dbo:Food resources in a pantry category (sugar, flour, oils, spices, condiments...)",
)

#: The paper's second query: tools, which are put away in a drawer or cabinet.
#: Small appliances are here because, once they are movable items, they are
#: put away like any other tool.
UTENSIL: Final = CategoryQuery(
    name="utensil",
    item_type="utensil",
    categories=(
        "Kitchen_knives",
        "Knives",
        "Eating_utensils",
        "Food_preparation_utensils",
        "Kitchenware",
        "Cookware_and_bakeware",
        "Home_appliances",
    ),
    foods_only=False,
    doc="resources in a kitchenware, cookware, knives, utensils or appliance category",
)

#: Things that hold other things: they are put away with what they contain.
VESSEL: Final = CategoryQuery(
    name="vessel",
    item_type="vessel",
    categories=(
        "Cooking_vessels",
        "Bowls",
        "Dishware",
        "Drinkware",
        "Containers",
    ),
    foods_only=False,
    doc="resources in a cooking-vessel, bowl, dishware, drinkware or container category",
)

#: Waste and single-use items: they go to the trash can.
DISPOSABLE: Final = CategoryQuery(
    name="disposable",
    item_type="disposable",
    categories=("Food_waste", "Disposable_products", "Waste"),
    foods_only=False,
    doc="resources in a waste or single-use category",
)

#: Every query, in precedence order: when one resource answers several, the
#: first wins. Perishable before pantry (a needless trip to the fridge is
#: harmless, a spoiled food is not); food before objects (categories of foods
#: are the more specific); vessel before utensil (Cooking_vessels is a
#: subcategory of Cookware_and_bakeware, and a pan holding food must be put
#: away as a container); disposable last (throwing away is irreversible).
QUERIES: Final[tuple[CategoryQuery, ...]] = (PERISHABLE, NONPERISHABLE, VESSEL, UTENSIL, DISPOSABLE)

#: The two queries of the paper, by their role there.
PAPER_QUERIES: Final[tuple[CategoryQuery, ...]] = (PERISHABLE, UTENSIL)
