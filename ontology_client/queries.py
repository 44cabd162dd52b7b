"""The SPARQL queries that type kitchen objects from DBpedia categories.

The abort paper asked DBpedia two questions: which `dbo:Food` resources sit in
a fresh-produce, dairy or meat category (perishables, they go to the fridge),
and which resources sit in a kitchenware, cookware, knives or utensils
category (utensils, they are put away). The executive also needs pantry
foods, vessels, appliances and throw-away items, so four more queries ask the
same kind of question with other categories.

Two more queries (`resolve_names_query`, `resolve_variants_query`) are for
remote endpoints only: they say which candidate names a graph knows, by
resource name or by label, and where their redirects lead. The embedded graph
answers the same questions from indexes built when it is parsed.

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
    RDFS,
    KindType,
    category_iri,
    iri_ref,
)

PREFIXES: Final = (
    f"PREFIX dbo: <{DBO}>\nPREFIX dbr: <{DBR}>\nPREFIX dbc: <{DBC}>\nPREFIX dcterms: <{DCTERMS}>\n"
)
#: How many redirects a resolution query follows in one round trip (the
#: embedded graph follows as many, see sources.MAX_REDIRECTS).
REDIRECT_HOPS: Final = 4


@dataclass(frozen=True)
class CategoryQuery:
    """One classification question: resources in these categories are of this type.

    `foods_only` adds the paper's `?x a dbo:Food` constraint, which keeps a
    category such as Sugar from typing a sugar bowl as an ingredient.
    """

    name: str
    item_type: KindType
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


#: The paper's first query: fresh foods that spoil outside the fridge. Sauces,
#: dips, preserves, juices and plant milks are here on purpose: they want the
#: fridge once opened (an opened mayonnaise jar spoils), and a needless trip to
#: the fridge is harmless while a spoiled jar is not. Cooked dishes spoil like
#: fresh food.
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
        "Shellfish",
        "Dips",
        "Fruit_preserves",
        "Fruit_juice",
        "Plant_milk",
        "Soy-based_foods",
        "Doughs",
        "Frozen_desserts",
        "Salads",
        "Soups",
        "Stews",
        "Sandwiches",
        "Pizza",
        "Pasta_dishes",
        "Rice_dishes",
        "Egg_dishes",
    ),
    foods_only=True,
    doc="dbo:Food resources in a fresh-produce, dairy, egg, meat, fish, sauce or dish category",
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
        "Thickening_agents",
        "Legumes",
        "Canned_food",
        "Convenience_foods",
        "Breakfast_cereals",
        "Baked_goods",
        "Snack_foods",
        "Dried_fruit",
        "Confectionery",
        "Drinks",
    ),
    foods_only=True,
    doc="dbo:Food resources in a pantry category (sugar, flour, oils, spices, condiments...)",
)

#: Appliances: the domain's `device`, which must end switched off. A device is
#: a fixture in the kitchen domain (it cannot be carried), so this query
#: answers only for kinds that are not movable items; for a movable one (a
#: toaster a scene lists among its items) the classifier skips it and the
#: next query decides: a kettle is then a vessel, a toaster a utensil.
DEVICE: Final = CategoryQuery(
    name="device",
    item_type="device",
    categories=("Home_appliances", "Cooking_appliances"),
    foods_only=False,
    doc="resources in a home- or cooking-appliance category",
)

#: The paper's second query: tools, which are put away in a drawer or cabinet.
#: Appliances are here because, once they are movable items, they are put
#: away like any other tool (DEVICE comes first for fixtures).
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
        "Cleaning_tools",
        "Home_appliances",
        "Cooking_appliances",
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
        "Food_storage_containers",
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
#: are the more specific); device before vessel and utensil (a kettle is an
#: appliance that must end off, unless it is a movable item); vessel before
#: utensil (Cooking_vessels is a subcategory of Cookware_and_bakeware, and a
#: pan holding food must be put away as a container); disposable last
#: (throwing away is irreversible).
QUERIES: Final[tuple[CategoryQuery, ...]] = (
    PERISHABLE,
    NONPERISHABLE,
    DEVICE,
    VESSEL,
    UTENSIL,
    DISPOSABLE,
)

#: The two queries of the paper, by their role there.
PAPER_QUERIES: Final[tuple[CategoryQuery, ...]] = (PERISHABLE, UTENSIL)


# ------------------------------------------------------------ name lookup
# For remote endpoints: which candidate names does the graph know, and where do
# their redirects lead? The embedded graph answers this from indexes instead
# (sources.LocalGraphSource.resolve); the rules are the same, see
# endpoint.SparqlEndpointSource.resolve.


def _redirect_chain(var: str = "x") -> str:
    """`OPTIONAL { ?x redirects ?t1 . OPTIONAL { ?t1 redirects ?t2 ... } }`, REDIRECT_HOPS deep."""
    text = ""
    for hop in range(REDIRECT_HOPS, 0, -1):
        source = var if hop == 1 else f"t{hop - 1}"
        inner = f" {text}" if text else ""
        text = f"OPTIONAL {{ ?{source} dbo:wikiPageRedirects ?t{hop} .{inner} }}"
    return "  " + text


def resolve_names_query(names: Iterable[str]) -> str:
    """Which of these resource names exist (as subjects), and their redirect chains.

    Binds `?x` and `?t1`..`?t4` (the redirect targets, hop by hop).
    """
    values = " ".join(_term(DBR, "dbr", n) for n in names)
    hops = " ".join(f"?t{i}" for i in range(1, REDIRECT_HOPS + 1))
    return (
        PREFIXES
        + f"SELECT ?x {hops} WHERE {{\n"
        # The filter sits in its own group so that it cannot be read as applying
        # to the OPTIONALs (rdflib then dropped every name without a redirect).
        + f"  {{ VALUES ?x {{ {values} }}\n"
        + "    FILTER EXISTS { ?x ?p ?o } }\n"
        + _redirect_chain()
        + "\n}\n"
    )


def resolve_variants_query(names: Iterable[str], labels: Iterable[str]) -> str:
    """Which of these other spellings exist as resources, which resources carry one of
    these labels (English or untagged), and their redirect chains: the second
    step of a lookup, for the names the first step did not find.

    Binds `?x`, `?label` (unbound for a name hit) and `?t1`..`?t4`. Categories
    are left out of label hits, as the embedded graph leaves them out.
    """
    values = " ".join(_term(DBR, "dbr", n) for n in names)
    literals = " ".join(
        f"{lit}@en {lit}" for lit in (_string_literal(label) for label in dict.fromkeys(labels))
    )
    branches = []
    if values:
        branches.append(f"  {{ VALUES ?x {{ {values} }}\n    FILTER EXISTS {{ ?x ?p ?o }} }}\n")
    if literals:
        branches.append(
            f"  {{ VALUES ?label {{ {literals} }}\n"
            "    ?x rdfs:label ?label .\n"
            f'    FILTER(STRSTARTS(STR(?x), "{DBR}") && !STRSTARTS(STR(?x), "{DBC}")) }}\n'
        )
    if not branches:
        raise ValueError("resolve_variants_query needs names or labels")
    hops = " ".join(f"?t{i}" for i in range(1, REDIRECT_HOPS + 1))
    return (
        PREFIXES
        + f"PREFIX rdfs: <{RDFS}>\n"
        + f"SELECT ?x ?label {hops} WHERE {{\n"
        + "  UNION\n".join(branches)
        + _redirect_chain()
        + "\n}\n"
    )


def _string_literal(text: str) -> str:
    """A SPARQL string literal; names come from scene files, so escape what could end it."""
    escaped = (
        text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\r", "\\r")
    )
    return f'"{escaped}"'
