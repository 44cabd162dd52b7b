"""Where classification knowledge comes from: the seam between classifier and graph.

The classifier only asks two things of a knowledge source: which resource a
name denotes (following labels and redirects), and which of a batch of
resources answer a category query. `LocalGraphSource` answers from the
embedded Turtle graph with rdflib; `endpoint.SparqlEndpointSource` answers
the same two questions over HTTP with the same category query texts, and
reports `provenance = "endpoint"` (or `"cache"` for answers it had on disk).

The embedded graph is parsed once per process and shared by every source and
thread; queries are prepared once, so a batch costs a fraction of a
millisecond per query instead of the 10-30 ms that parsing SPARQL costs.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources as importlib_resources
from pathlib import Path
from typing import Protocol, runtime_checkable

from ontology_client.errors import KnowledgeGraphError
from ontology_client.queries import QUERIES, CategoryQuery
from ontology_client.vocabulary import DBO, DBR, RDFS, Source, is_category, local_name

#: How many redirects to follow before calling a chain broken (DBpedia has
#: double redirects only by mistake; a cycle must not hang the classifier).
MAX_REDIRECTS = 4


@dataclass(frozen=True)
class Lookup:
    """What a name denotes in the graph, and how that was found.

    `via` is `"resource"` for an exact resource name, `"label"` for an
    rdfs:label or a case-insensitive match, and it ends with the redirect
    chain when one was followed, e.g. `"resource, redirect Cooking_knife ->
    Chef's_knife"`.
    """

    name: str
    resource: str
    via: str


@runtime_checkable
class KnowledgeSource(Protocol):
    """A graph the classifier can ask; implementations must be thread-safe.

    Optional extras the classifier uses when a source has them (see
    endpoint.SparqlEndpointSource): `prefetch(names, queries)` for `load()`,
    `provenance_for(names, resources)` when answers differ in origin
    (`endpoint` or `cache`), `notes` for the run report, `forget()` for
    `clear_cache()`, and `vocabulary()` on a fallback, the names to prefetch.
    """

    #: What a classification from this source reports as its `source`.
    provenance: Source
    #: For messages and reports: "local (kitchen.ttl)", an endpoint URL, ...
    description: str

    def load(self) -> None:
        """Pay the start-up cost now (parse, prepare, connect) rather than on first use."""
        ...

    def resolve(self, names: Iterable[str]) -> dict[str, Lookup]:
        """Look DBpedia-style names up; names the graph does not know are left out."""
        ...

    def match(self, query: CategoryQuery, resources: Sequence[str]) -> dict[str, tuple[str, ...]]:
        """Run one category query over a batch of resource names.

        Returns, for each resource that answers, the category local names it
        matched, most telling first (the query's own order).
        """
        ...


def lookup_via_redirects(
    name: str, resource: str, via: str, redirects: Mapping[str, str]
) -> Lookup:
    """The Lookup for `name`, found as `resource` by `via`, after following redirects.

    At most MAX_REDIRECTS hops, and a cycle stops at the last new resource:
    a broken chain must not hang the classifier. Every source uses this, so
    that a remote graph and the embedded one name the same resource.
    """
    chain = [resource]
    while resource in redirects and len(chain) <= MAX_REDIRECTS:
        resource = redirects[resource]
        if resource in chain:
            break
        chain.append(resource)
    if len(chain) > 1:
        via += ", redirect " + " -> ".join(chain)
    return Lookup(name=name, resource=chain[-1], via=via)


def default_graph_path() -> Path:
    """The Turtle file shipped inside the package (see pyproject package-data)."""
    return Path(str(importlib_resources.files("ontology_client") / "data" / "kitchen.ttl"))


@dataclass
class _LoadedGraph:
    """A parsed graph with the indexes and prepared queries built from it."""

    graph: object  # rdflib.Graph; typed loosely so this module imports without rdflib
    names: set[str]  # every resource local name, redirects included
    folded: dict[str, tuple[str, str]]  # folded name or label -> (resource, how found)
    redirects: dict[str, str]  # redirect local name -> target local name
    prepared: dict[str, object]  # query name -> rdflib prepared Query
    resource_var: object  # rdflib Variable("x")
    triples: int
    concepts: int
    # rdflib's in-memory store is not documented as safe for concurrent SPARQL
    # evaluation, and every source on this path shares the graph: one query
    # at a time per graph costs nothing at a fraction of a millisecond each.
    lock: threading.Lock = field(default_factory=threading.Lock)


_GRAPHS: dict[Path, _LoadedGraph] = {}
_GRAPHS_LOCK = threading.Lock()


def _fold(name: str) -> str:
    return name.replace(" ", "_").casefold()


def _load(path: Path) -> _LoadedGraph:
    """Parse the Turtle file once per process; later calls share the result."""
    with _GRAPHS_LOCK:
        loaded = _GRAPHS.get(path)
        if loaded is None:
            loaded = _build(path)
            _GRAPHS[path] = loaded
        return loaded


def _build(path: Path) -> _LoadedGraph:
    # rdflib is imported here, not at module level, so that importing the
    # package (for type names, or to build a tree offline) stays cheap.
    from rdflib import Graph, Literal, URIRef, Variable
    from rdflib.plugins.sparql import prepareQuery

    graph = Graph()
    try:
        graph.parse(path, format="turtle")
    except FileNotFoundError as err:
        raise KnowledgeGraphError(f"{path}: knowledge graph not found") from err
    except Exception as err:  # rdflib raises several unrelated types for bad Turtle
        raise KnowledgeGraphError(f"{path}: cannot parse the knowledge graph: {err}") from err

    redirect_p = URIRef(DBO + "wikiPageRedirects")
    label_p = URIRef(RDFS + "label")
    names: set[str] = set()
    redirects: dict[str, str] = {}
    for subject in set(graph.subjects()):
        iri = str(subject)
        if iri.startswith(DBR) and not is_category(iri):
            names.add(local_name(iri))
    for subject, target in graph.subject_objects(redirect_p):
        if str(subject).startswith(DBR) and str(target).startswith(DBR):
            redirects[local_name(str(subject))] = local_name(str(target))
    # A case-insensitive name beats a label when both fold alike: "Glass"
    # must find a resource named Glass before one labelled "Glass".
    folded: dict[str, tuple[str, str]] = {}
    for name in sorted(names):
        folded.setdefault(_fold(name), (name, "case-insensitive name"))
    labelled: set[str] = set()
    for subject, label in sorted(graph.subject_objects(label_p)):
        iri = str(subject)
        if not iri.startswith(DBR) or is_category(iri) or not isinstance(label, Literal):
            continue
        labelled.add(iri)
        if label.language in (None, "en"):
            folded.setdefault(_fold(str(label)), (local_name(iri), f"label {str(label)!r}"))

    prepared = {q.name: prepareQuery(q.render(["x-placeholder"])) for q in QUERIES}
    return _LoadedGraph(
        graph=graph,
        names=names,
        folded=folded,
        redirects=redirects,
        prepared=prepared,
        resource_var=Variable("x"),
        triples=len(graph),
        concepts=len(labelled),
    )


class LocalGraphSource:
    """The embedded knowledge graph (rdflib, in process, no network).

    Cheap to construct: the file is parsed on first use (or on `load()`), once
    per process and path, and shared between instances.
    """

    provenance: Source = "ontology"

    def __init__(self, path: Path | str | None = None) -> None:
        self._path = Path(path).resolve() if path is not None else default_graph_path()
        self.description = f"local ({self._path.name})"

    @property
    def path(self) -> Path:
        """The Turtle file this source reads."""
        return self._path

    def load(self) -> None:
        """Parse the graph and prepare the queries now (0.15 s here, once per process)."""
        _load(self._path)

    @property
    def graph(self) -> object:
        """The rdflib Graph, for tests and tools that want to run their own SPARQL."""
        return _load(self._path).graph

    @property
    def concept_count(self) -> int:
        """Labelled resources (concepts) in the graph; redirects and categories excluded."""
        return _load(self._path).concepts

    def resolve(self, names: Iterable[str]) -> dict[str, Lookup]:
        """Exact resource name first, then a label or case-insensitive match; then redirects."""
        loaded = _load(self._path)
        found: dict[str, Lookup] = {}
        for name in names:
            if name in found:
                continue
            if name in loaded.names:
                resource, via = name, "resource"
            elif (hit := loaded.folded.get(_fold(name))) is not None:
                resource, via = hit
            else:
                continue
            found[name] = lookup_via_redirects(name, resource, via, loaded.redirects)
        return found

    def vocabulary(self) -> list[str]:
        """Every resource name of the graph, redirect pages included, sorted.

        A remote source prefetches these on `load()`: they are the names a
        scene's kinds most often resolve to.
        """
        return sorted(_load(self._path).names)

    def match(self, query: CategoryQuery, resources: Sequence[str]) -> dict[str, tuple[str, ...]]:
        """Evaluate the prepared query with the batch spliced into its `VALUES ?x` block."""
        if not resources:
            return {}
        loaded = _load(self._path)
        prepared = loaded.prepared.get(query.name)
        with loaded.lock:
            if prepared is None or query not in QUERIES:
                rows = loaded.graph.query(query.render(resources))  # type: ignore[attr-defined]
            else:
                bound = _with_values(prepared, loaded.resource_var, resources)
                rows = loaded.graph.query(bound)  # type: ignore[attr-defined]
            hits: dict[str, list[str]] = {}
            for x, category in rows:  # type: ignore[misc]
                hits.setdefault(local_name(str(x)), []).append(local_name(str(category)))
        return {r: tuple(sorted(set(c), key=query.rank)) for r, c in hits.items()}


def _with_values(prepared: object, var: object, resources: Sequence[str]) -> object:
    """A copy of a prepared query whose `VALUES ?x` block holds these resources.

    rdflib binds only one value per variable through `initBindings`, and
    parsing a new query text per batch costs 10-30 ms; so the algebra of the
    prepared query is copied along the path to its `values` node (the rest
    is shared, and the prepared query itself is never changed), which is what
    rdflib does itself to apply `initBindings`.
    """
    from rdflib import URIRef
    from rdflib.plugins.sparql.parserutils import CompValue
    from rdflib.plugins.sparql.sparql import Query

    rows = [{var: URIRef(DBR + r)} for r in dict.fromkeys(resources)]

    def rebind(node: object) -> object:
        if isinstance(node, CompValue):
            if node.name == "values" and node.get("res") and var in node["res"][0]:
                copy = node.clone()
                copy["res"] = rows
                return copy
            changed = {k: rebind(v) for k, v in node.items()}
            changed = {k: v for k, v in changed.items() if v is not node[k]}
            if changed:
                copy = node.clone()
                copy.update(changed)
                return copy
        return node

    if not isinstance(prepared, Query):
        raise TypeError(f"expected a prepared rdflib Query, got {type(prepared).__name__}")
    algebra = rebind(prepared.algebra)
    if algebra is prepared.algebra:
        raise KnowledgeGraphError("prepared query has no VALUES ?x block to bind")
    return Query(prepared.prologue, algebra)


def graph_stats(source: LocalGraphSource) -> Mapping[str, int]:
    """Triples, concepts and redirects of a local graph, for reports and tests."""
    loaded = _load(source.path)
    return {
        "triples": loaded.triples,
        "concepts": loaded.concepts,
        "redirects": len(loaded.redirects),
    }
