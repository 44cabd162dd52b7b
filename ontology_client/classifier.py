"""Decide each object's PDDL type, and record why.

The order is the paper's: simulator properties first, because they describe
this very object (`canCut` makes a utensil whatever it is called); then the
knowledge graph, which knows what the kind usually is; then a conservative
default, so an unknown object is still put somewhere safe.

The default for an unknown kind is `perishable`. In the kitchen domain
(pddl/kitchen.pddl) a nonperishable, utensil or vessel is safe in any
storage, the open counter included, so any of those defaults would let the
cleanup leave an unknown object exactly where it lies; only `perishable`
makes the cleanup put it away, into the fridge: a closed storage, and the
only place where a food the graph does not know cannot spoil. Guessing
wrong the other way round (an unknown cheese left in the cabinet) is a harm
the robot cannot undo; a gadget in the fridge a person undoes in a second.
The costs: fridge capacity when a scene is full of unknown kinds, and an
unsolvable cleanup in a scene without a fridge.

Fixtures (immobile storages and devices) are typed from their flags and a few
well-known kinds only: whether a door opens or a device switches is a fact of
the scene, not of DBpedia.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass
from typing import Final, TypeVar

from ontology_client.errors import OntologyUnavailable
from ontology_client.names import Resolution, candidates, resolve_all
from ontology_client.queries import QUERIES
from ontology_client.sources import KnowledgeSource, LocalGraphSource
from ontology_client.vocabulary import FixtureType, ItemType, Source

#: Type given to a kind that neither properties nor the graph can type (see module doc).
DEFAULT_TYPE: Final[ItemType] = "perishable"
DEFAULT_EVIDENCE: Final = "no ontology match"

#: Simulator capabilities that make an item a tool. The paper used canCut and
#: canBake; the others are AbeSim's `fn` flags for what only tools do.
TOOL_PROPERTIES: Final = (
    "canCut",
    "canBake",
    "canPeel",
    "canSeed",
    "canMash",
    "canMix",
    "canMingle",
    "canSkim",
    "canSpread",
    "canLine",
)
#: A graspable item that can contain things is a vessel (bowl, pot, tray).
CONTAINER_PROPERTY: Final = "canContain"

#: Fixture kinds that keep perishables cold, and kinds that take waste, as
#: case-folded names with underscores removed (they are compared so).
FRIDGE_KINDS: Final = frozenset({"fridge", "refrigerator", "icebox"})
TRASH_KINDS: Final = frozenset(
    {
        "trashcan", "trash", "trashbin", "garbagecan", "garbagebin", "garbage",
        "wastebin", "wastebasket", "wastecontainer", "dustbin", "rubbishbin", "bin",
    }
)  # fmt: skip

K = TypeVar("K")


@dataclass(frozen=True, slots=True)
class Classification:
    """One typing decision and its provenance, as the run report shows it.

    `evidence` is what decided: a property (`canCut`), a category
    (`dbc:Edible_fruits`) or `no ontology match`. `resource` is the graph
    resource the kind resolved to (`dbr:Chef's_knife`), and `rule` how the
    kind's name led there (`CamelCase; redirect Cooking_knife -> Chef's_knife`).
    """

    kind: str
    type: ItemType | FixtureType
    source: Source
    evidence: str
    resource: str | None = None
    rule: str | None = None

    def as_dict(self) -> dict[str, str | None]:
        """The JSON object of `classify --json` (the contract's four keys first)."""
        return asdict(self)


class Classifier:
    """Types scene objects for the PDDL mapper; one per run, safe to share across threads.

    `source` is `"local"` (the embedded graph, offline) or a `KnowledgeSource`.
    Construction is cheap: the graph is loaded on first use, or by `load()`,
    which the executive should call at start-up so an abort never pays for it.
    Answers from the graph are cached per kind for the life of the object.
    """

    def __init__(self, source: str | KnowledgeSource = "local") -> None:
        if isinstance(source, str):
            if source == "local":
                self._source: KnowledgeSource = LocalGraphSource()
            elif source.startswith(("http://", "https://")):
                raise OntologyUnavailable(
                    f"SPARQL endpoint {source!r}: endpoints are not supported yet; use 'local'"
                )
            else:
                raise ValueError(
                    f"ontology source must be 'local' or an http(s) URL, got {source!r}"
                )
        elif isinstance(source, KnowledgeSource):
            self._source = source
        else:
            raise TypeError(
                f"source must be 'local', a URL or a KnowledgeSource, got {type(source).__name__}"
            )
        self._cache: dict[str, Classification] = {}
        self._lock = threading.Lock()

    @property
    def source(self) -> KnowledgeSource:
        """The knowledge source the ontology step asks."""
        return self._source

    def load(self) -> None:
        """Load the graph and prepare the queries now (once per process for 'local')."""
        self._source.load()

    def clear_cache(self) -> None:
        """Forget cached answers (after the graph behind the source has changed)."""
        with self._lock:
            self._cache.clear()

    # ------------------------------------------------------------------ items

    def classify(self, kind: str, properties: Mapping[str, object] | None = None) -> Classification:
        """Type one movable item: properties, then the graph, then the default."""
        return self.classify_many([(kind, properties)])[kind]

    def classify_many(
        self,
        kinds_with_props: Mapping[str, Mapping[str, object] | None]
        | Iterable[str | tuple[str, Mapping[str, object] | None]],
    ) -> dict[str, Classification]:
        """Type many kinds at once, keyed by kind; the graph is asked once per query.

        Accepts `{kind: properties}` or an iterable of kinds or `(kind,
        properties)` pairs. A kind given twice with different properties is
        ambiguous here (use `classify_items`, keyed by item name).
        """
        pairs = _pairs(kinds_with_props)
        merged: dict[str, Mapping[str, object] | None] = {}
        for kind, props in pairs:
            if kind in merged and dict(merged[kind] or {}) != dict(props or {}):
                raise ValueError(
                    f"kind {kind!r} given twice with different properties; use classify_items"
                )
            merged[kind] = props
        return self.classify_items({kind: (kind, props) for kind, props in merged.items()})

    def classify_items(
        self, items: Mapping[K, tuple[str, Mapping[str, object] | None]]
    ) -> dict[K, Classification]:
        """Type the items of a scene, `{name: (kind, properties)}` -> `{name: Classification}`.

        The mapper's entry point: items whose properties decide are typed at
        once; all the other kinds go to the graph in one batch.
        """
        decided: dict[K, Classification] = {}
        pending: dict[K, str] = {}
        for key, (kind, props) in items.items():
            _check_kind(kind)
            by_props = _from_properties(kind, props)
            if by_props is not None:
                decided[key] = by_props
            else:
                pending[key] = kind
        if pending:
            known = self._from_graph(set(pending.values()))
            for key, kind in pending.items():
                decided[key] = known[kind]
        return {key: decided[key] for key in items}

    def _from_graph(self, kinds: set[str]) -> dict[str, Classification]:
        """Graph answers for these kinds, from the cache or one batch of queries.

        The lock guards the cache only, not the queries, so that a slow source
        never blocks other threads' cache hits; two threads may then answer
        the same new kind twice, with the same result.
        """
        with self._lock:
            answers = {k: self._cache[k] for k in kinds if k in self._cache}
        missing = sorted(kinds - answers.keys())
        if not missing:
            return answers
        resolutions = {k: resolve_all(k, self._source) for k in missing}
        resources = list(dict.fromkeys(r.resource for rs in resolutions.values() for r in rs))
        matches = {q.name: self._source.match(q, resources) for q in QUERIES}
        fresh = {k: _decide(k, resolutions[k], matches, self._source.provenance) for k in missing}
        with self._lock:
            for kind, result in fresh.items():
                answers[kind] = self._cache.setdefault(kind, result)
        return answers

    # --------------------------------------------------------------- fixtures

    def classify_fixture(
        self,
        kind: str,
        opens: bool,
        switchable: bool,
        properties: Mapping[str, object] | None = None,
    ) -> Classification:
        """Type an immobile fixture from its kind and flags (source `properties`).

        A fridge is recognised by name or by AbeSim's `canRefrigerate`; a
        trash can by name. Otherwise a switchable fixture is a device (an
        oven must end switched off), one that opens is a clopenable storage
        (it must end closed), and anything else is an open storage.
        """
        return classify_fixture(kind, opens, switchable, properties)


def classify_fixture(
    kind: str,
    opens: bool,
    switchable: bool,
    properties: Mapping[str, object] | None = None,
) -> Classification:
    """Module-level form of `Classifier.classify_fixture`: it needs no graph."""
    _check_kind(kind)
    props = properties or {}
    cands = candidates(kind)
    # Any wine fridge or mini fridge is a fridge; but only a kind that *is* a
    # bin is a trash can (a bread bin is a storage), so no modifiers dropped.
    heads = {_fold_fixture(c.name) for c in cands}
    wholes = {_fold_fixture(c.name) for c in cands if "dropped" not in c.rule}
    fixture_type: FixtureType
    if heads & FRIDGE_KINDS:
        fixture_type, evidence = "fridge", f"kind {kind}"
    elif props.get("canRefrigerate") is True:
        fixture_type, evidence = "fridge", "canRefrigerate"
    elif wholes & TRASH_KINDS:
        fixture_type, evidence = "trash_can", f"kind {kind}"
    elif switchable:
        fixture_type, evidence = "device", "switchable"
    elif opens:
        fixture_type, evidence = "clopenablestorage", "opens"
    else:
        fixture_type, evidence = "notclopenablestorage", "neither opens nor switches"
    return Classification(kind=kind, type=fixture_type, source="properties", evidence=evidence)


def _fold_fixture(name: str) -> str:
    return name.replace("_", "").casefold()


def _check_kind(kind: object) -> None:
    if not isinstance(kind, str):
        raise TypeError(f"kind must be a str, got {type(kind).__name__}")
    if not kind.strip():
        raise ValueError("kind must not be empty")


def _pairs(
    kinds_with_props: Mapping[str, Mapping[str, object] | None]
    | Iterable[str | tuple[str, Mapping[str, object] | None]],
) -> list[tuple[str, Mapping[str, object] | None]]:
    if isinstance(kinds_with_props, Mapping):
        return list(kinds_with_props.items())
    if isinstance(kinds_with_props, str):
        raise TypeError("classify_many takes several kinds; use classify for one")
    pairs: list[tuple[str, Mapping[str, object] | None]] = []
    for entry in kinds_with_props:
        if isinstance(entry, str):
            pairs.append((entry, None))
        elif isinstance(entry, tuple) and len(entry) == 2:
            pairs.append((entry[0], entry[1]))
        else:
            raise TypeError(f"expected a kind or a (kind, properties) pair, got {entry!r}")
    return pairs


def _from_properties(kind: str, props: Mapping[str, object] | None) -> Classification | None:
    """The paper's first step: the simulator's own flags for this object.

    Flags must be literally True (YAML `true`): AbeSim's `fn` also holds
    dictionaries of tuning values, which are not capabilities. An item is
    taken as graspable unless it says otherwise, since only movable items
    are classified here.
    """
    if not props:
        return None
    for flag in TOOL_PROPERTIES:
        if props.get(flag) is True:
            return Classification(kind=kind, type="utensil", source="properties", evidence=flag)
    if props.get(CONTAINER_PROPERTY) is True and props.get("graspable", True) is not False:
        return Classification(
            kind=kind, type="vessel", source="properties", evidence=CONTAINER_PROPERTY
        )
    return None


def _decide(
    kind: str,
    resolutions: list[Resolution],
    matches: Mapping[str, Mapping[str, tuple[str, ...]]],
    provenance: Source,
) -> Classification:
    """The most specific candidate that any query answers, typed by query precedence."""
    for res in resolutions:
        for query in QUERIES:  # precedence order, see queries.QUERIES
            categories = matches[query.name].get(res.resource)
            if categories:
                return Classification(
                    kind=kind,
                    type=query.item_type,
                    source=provenance,
                    evidence=f"dbc:{categories[0]}",
                    resource=f"dbr:{res.resource}",
                    rule=res.rule,
                )
    first = resolutions[0] if resolutions else None
    return Classification(
        kind=kind,
        type=DEFAULT_TYPE,
        source="default",
        evidence=DEFAULT_EVIDENCE,
        resource=f"dbr:{first.resource}" if first else None,
        rule=first.rule if first else None,
    )
