"""Decide each object's PDDL type, and record why.

The order is the paper's: simulator properties first, because they describe
this very object (`canCut` makes a utensil whatever it is called); then the
knowledge graph, which knows what the kind usually is; then a conservative
default, so an unknown object is still put somewhere safe.

The knowledge graph is the embedded one (`Classifier()`, offline), or a
SPARQL endpoint the user names (`Classifier("https://dbpedia.org/sparql")`).
An endpoint is asked with a hard deadline per call and its answers are
cached on disk; on any failure the classifier falls back to the embedded
graph for the rest of its life (a circuit breaker: one failure costs one
deadline, not one per kind), and says so in each decision's `evidence` and
in `notes`, which the executive copies into the run report. A kind the
endpoint knows nothing of is typed by the embedded graph too (`fill_misses`),
again with evidence that says so. Each decision's `source` is where its
answer came from: `properties`, `ontology` (the embedded graph), `endpoint`,
`cache` (the endpoint's answer, read from disk) or `default`.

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

Appliances are the domain's `device`: `classify("Toaster")` says so. But a
device is a fixture in the domain (it is switched off where it stands, never
carried), so a *movable* item whose kind is an appliance cannot be one: the
planner could not put it away. Items are movable when they come through
`classify_items` (the scene's `items`, movable by the contract) or when their
properties say `graspable: true`; `immobile: true` or `graspable: false`
keeps the device type. A movable appliance takes the next type its
categories give: a kettle is a vessel, a toaster or blender a utensil (put
away like a tool), and its evidence says "a movable appliance, so not a
device". Whether such an item is switched on is not modelled for items.

Fixtures (immobile storages and devices) are typed from their flags and a few
well-known kinds only: whether a door opens or a device switches is a fact of
the scene, not of DBpedia.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Final, Literal, TypeVar

from ontology_client.errors import EndpointError
from ontology_client.names import Resolution, candidates, resolve_batch
from ontology_client.queries import DEVICE, QUERIES
from ontology_client.sources import KnowledgeSource, LocalGraphSource
from ontology_client.vocabulary import (
    DEFAULT_CACHE_TTL_S,
    DEFAULT_DEADLINE_S,
    FixtureType,
    ItemType,
    Source,
)

#: Type given to a kind that neither properties nor the graph can type (see module doc).
DEFAULT_TYPE: Final[ItemType] = "perishable"
DEFAULT_EVIDENCE: Final = "no ontology match"
#: Added to the evidence of a movable item whose kind is an appliance.
MOVABLE_APPLIANCE: Final = "a movable appliance, so not a device"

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
Properties = Mapping[str, object] | None


@dataclass(frozen=True, slots=True)
class Classification:
    """One typing decision and its provenance, as the run report shows it.

    `evidence` is what decided: a property (`canCut`), a category
    (`dbc:Edible_fruits`) or `no ontology match`, followed by remarks when
    the endpoint failed or a movable appliance was not made a device.
    `resource` is the graph resource the kind resolved to
    (`dbr:Chef's_knife`), and `rule` how the kind's name led there
    (`CamelCase; redirect Cooking_knife -> Chef's_knife`).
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


@dataclass(frozen=True, slots=True)
class _Knowledge:
    """What one source said about one kind, before the mobility rule picks a type."""

    resolutions: tuple[Resolution, ...]
    matches: Mapping[str, Mapping[str, tuple[str, ...]]]  # query name -> resource -> categories
    provenance: Source
    remark: str | None = None  # why this source answered rather than the one asked

    @property
    def answered(self) -> bool:
        return any(self.matches[q.name].get(r.resource) for r in self.resolutions for q in QUERIES)


class Classifier:
    """Types scene objects for the PDDL mapper; one per run, safe to share across threads.

    `source` is `"local"` (the embedded graph, offline), an http(s) URL of a
    SPARQL endpoint, or any `KnowledgeSource`. The keywords configure an
    endpoint (they are ignored for `"local"`): `deadline_s` bounds each HTTP
    call, `cache_dir` (default `$KITCHEN_ONTOLOGY_CACHE`, else
    `~/.cache/kitchen-executive/sparql`) and `cache_ttl_s` (default 7 days;
    `<= 0` turns caching off) the disk cache. `fallback` answers when the
    source fails or knows nothing of a kind: `"local"` (the embedded graph)
    or another source, or None for no fallback; `fill_misses=False` keeps
    the source's "no match" (then typed by the default).

    Construction is cheap and offline: the graph is loaded, and an endpoint
    first asked, on first use or by `load()`, which the executive should call
    at start-up so an abort never pays for it. Answers are cached per kind
    for the life of the object.
    """

    def __init__(
        self,
        source: str | KnowledgeSource = "local",
        *,
        deadline_s: float = DEFAULT_DEADLINE_S,
        cache_dir: Path | str | None = None,
        cache_ttl_s: float = DEFAULT_CACHE_TTL_S,
        fallback: KnowledgeSource | Literal["local"] | None = "local",
        fill_misses: bool = True,
    ) -> None:
        if isinstance(source, str):
            if source == "local":
                self._source: KnowledgeSource = LocalGraphSource()
            elif source.startswith(("http://", "https://")):
                # Imported here: HTTP and the cache are not needed offline.
                from ontology_client.endpoint import SparqlEndpointSource

                self._source = SparqlEndpointSource(
                    source, deadline_s=deadline_s, cache_dir=cache_dir, cache_ttl_s=cache_ttl_s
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
        self._fallback: KnowledgeSource | None
        if fallback is None or isinstance(self._source, LocalGraphSource):
            self._fallback = None
        elif fallback == "local":
            self._fallback = LocalGraphSource()
        elif isinstance(fallback, KnowledgeSource):
            self._fallback = fallback
        else:
            raise TypeError(
                f"fallback must be 'local', a KnowledgeSource or None, got {fallback!r}"
            )
        self._fill_misses = fill_misses
        self._known: dict[str, _Knowledge] = {}
        self._decided: dict[tuple[str, bool], Classification] = {}
        self._lock = threading.Lock()
        self._notes: list[str] = []
        self._failure: str | None = None

    @property
    def source(self) -> KnowledgeSource:
        """The knowledge source the ontology step asks first."""
        return self._source

    @property
    def fallback(self) -> KnowledgeSource | None:
        """The source asked when the first one fails or knows nothing (None for 'local')."""
        return self._fallback

    @property
    def notes(self) -> list[str]:
        """What the run report should say about the knowledge used: failures, fallbacks.

        E.g. "endpoint http://127.0.0.1:9/query unreachable (connection
        refused in 1 ms); used the embedded graph". Empty when all went well.
        """
        with self._lock:
            notes = list(self._notes)
        return notes + [n for n in getattr(self._source, "notes", ()) if n not in notes]

    @property
    def endpoint_failure(self) -> str | None:
        """Why the source was given up on (the breaker is open), or None."""
        return self._failure

    def retry_endpoint(self) -> None:
        """Close the breaker: ask the source again from the next new kind on."""
        with self._lock:
            self._failure = None

    def load(self, kinds: Iterable[str] | None = None) -> None:
        """Pay the start-up costs now: parse the embedded graph, prefetch from an endpoint.

        For an endpoint, `kinds` (a scene's kinds) are classified now, in one
        batch; without them the embedded graph's whole vocabulary is looked
        up and categorised (a few batched requests, then cached on disk), so
        that later kinds mostly need no request. A failure here opens the
        breaker and adds a note; it is not raised.
        """
        if isinstance(kinds, str):
            kinds = [kinds]
        wanted = list(kinds) if kinds is not None else None
        for kind in wanted or ():
            _check_kind(kind)
        self._source.load()
        if self._fallback is not None:
            self._fallback.load()
        if wanted is not None:
            self._knowledge(set(wanted))
            return
        prefetch = getattr(self._source, "prefetch", None)
        vocabulary = getattr(self._fallback, "vocabulary", None)
        if prefetch is None or vocabulary is None or self._failure is not None:
            return
        try:
            prefetch(vocabulary(), QUERIES)
        except Exception as err:  # any failure: the embedded graph answers instead
            self._trip(err)

    def clear_cache(self) -> None:
        """Forget answers held in memory (after the graph behind the source has changed).

        The disk cache of an endpoint is left alone (it expires by itself).
        """
        with self._lock:
            self._known.clear()
            self._decided.clear()
        forget = getattr(self._source, "forget", None)
        if forget is not None:
            forget()

    # ------------------------------------------------------------------ items

    def classify(self, kind: str, properties: Properties = None) -> Classification:
        """Type one kind: properties, then the graph, then the default.

        Without properties this is what the kind *is* (a toaster is a
        `device`); with `graspable: true` it is typed as a movable item.
        """
        return self._classify({kind: (kind, properties)}, movable=False)[kind]

    def classify_many(
        self,
        kinds_with_props: Mapping[str, Properties] | Iterable[str | tuple[str, Properties]],
    ) -> dict[str, Classification]:
        """Type many kinds at once, keyed by kind; the graph is asked once per query.

        Accepts `{kind: properties}` or an iterable of kinds or `(kind,
        properties)` pairs. A kind given twice with different properties is
        ambiguous here (use `classify_items`, keyed by item name). Kinds are
        typed as `classify` types them (appliances are devices).
        """
        pairs = _pairs(kinds_with_props)
        merged: dict[str, Properties] = {}
        for kind, props in pairs:
            if kind in merged and dict(merged[kind] or {}) != dict(props or {}):
                raise ValueError(
                    f"kind {kind!r} given twice with different properties; use classify_items"
                )
            merged[kind] = props
        return self._classify(
            {kind: (kind, props) for kind, props in merged.items()}, movable=False
        )

    def classify_items(self, items: Mapping[K, tuple[str, Properties]]) -> dict[K, Classification]:
        """Type a scene's movable items: `{name: (kind, properties)}` -> `{name: Classification}`.

        The mapper's entry point at scene load: items whose properties decide
        are typed at once; all the other kinds go to the graph in one batch
        (for an endpoint: one or two name lookups and one request per
        category query, whatever the scene's size). Items are movable, so an
        appliance among them is not a device (see the module doc) unless its
        properties say `immobile: true` or `graspable: false`.
        """
        return self._classify(items, movable=True)

    def _classify(
        self, items: Mapping[K, tuple[str, Properties]], movable: bool
    ) -> dict[K, Classification]:
        decided: dict[K, Classification] = {}
        pending: dict[K, tuple[str, bool]] = {}
        for key, (kind, props) in items.items():
            _check_kind(kind)
            by_props = _from_properties(kind, props)
            if by_props is not None:
                decided[key] = by_props
                continue
            is_movable = _mobility(props, movable)
            by_name = None if is_movable else _fixture_by_name(kind)
            if by_name is not None:
                decided[key] = by_name
            else:
                pending[key] = (kind, is_movable)
        if pending:
            known = self._knowledge({kind for kind, _ in pending.values()})
            for key, (kind, is_movable) in pending.items():
                decided[key] = self._decision(kind, known[kind], is_movable)
        return {key: decided[key] for key in items}

    def _decision(self, kind: str, knowledge: _Knowledge, movable: bool) -> Classification:
        with self._lock:
            cached = self._decided.get((kind, movable))
            if cached is not None:
                return cached
        result = _decide(kind, knowledge, movable)
        with self._lock:
            return self._decided.setdefault((kind, movable), result)

    # ------------------------------------------------------------------ graph

    def _knowledge(self, kinds: set[str]) -> dict[str, _Knowledge]:
        """Graph answers for these kinds, from memory or one batch of queries.

        The lock guards the memory only, not the queries, so that a slow source
        never blocks other threads' hits; two threads may then answer the
        same new kind twice, with the same result.
        """
        with self._lock:
            answers = {k: self._known[k] for k in kinds if k in self._known}
        missing = sorted(kinds - answers.keys())
        if not missing:
            return answers
        fresh = self._consult(missing)
        with self._lock:
            for kind, result in fresh.items():
                answers[kind] = self._known.setdefault(kind, result)
        return answers

    def _consult(self, kinds: list[str]) -> dict[str, _Knowledge]:
        """Ask the source; on any failure, or for kinds it does not know, the fallback."""
        if self._fallback is None:
            return _ask(self._source, kinds)
        if self._failure is None:
            try:
                found = _ask(self._source, kinds)
            except Exception as err:  # any failure: fall back, and say so
                self._trip(err)
            else:
                return self._fill(found) if self._fill_misses else found
        remark = f"{self._source_label} {self._failure}; {_name(self._fallback)} answered"
        return _ask(self._fallback, kinds, remark)

    def _fill(self, found: dict[str, _Knowledge]) -> dict[str, _Knowledge]:
        """Kinds the source could not type at all: the fallback's answer, when it has one."""
        assert self._fallback is not None
        misses = [kind for kind, knowledge in found.items() if not knowledge.answered]
        if not misses:
            return found
        fallback = _name(self._fallback)
        remark = f"{self._source_label} had no match; {fallback} answered"
        filled = _ask(self._fallback, misses, remark)
        typed = [kind for kind in misses if filled[kind].answered]
        for kind in typed:
            found[kind] = filled[kind]
        if typed:
            shown = ", ".join(typed[:8]) + (", ..." if len(typed) > 8 else "")
            self._note(
                f"{self._source_label} had no match for {len(typed)} kind(s) ({shown}); "
                f"{fallback} typed them"
            )
        return found

    def _trip(self, err: BaseException) -> None:
        problem = err.problem if isinstance(err, EndpointError) else _describe_error(err)
        with self._lock:
            if self._failure is not None:
                return
            self._failure = problem
        fallback = _name(self._fallback) if self._fallback is not None else "nothing"
        self._note(f"{self._source_label} {problem}; used {fallback}")

    def _note(self, text: str) -> None:
        with self._lock:
            self._notes.append(text)

    @property
    def _source_label(self) -> str:
        url = getattr(self._source, "url", None)
        if self._source.provenance == "endpoint" and isinstance(url, str):
            return f"endpoint {url}"
        return f"knowledge source {self._source.description}"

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


def _ask(
    source: KnowledgeSource, kinds: list[str], remark: str | None = None
) -> dict[str, _Knowledge]:
    """One batch: every kind's names looked up at once, then each query over all resources."""
    resolutions = resolve_batch(kinds, source)
    resources = list(dict.fromkeys(r.resource for rs in resolutions.values() for r in rs))
    matches = {q.name: source.match(q, resources) for q in QUERIES}
    provenance_for = getattr(source, "provenance_for", None)
    out: dict[str, _Knowledge] = {}
    for kind in kinds:
        found = resolutions[kind]
        own = {r.resource for r in found}
        mine = {q.name: {r: c for r, c in matches[q.name].items() if r in own} for q in QUERIES}
        if provenance_for is not None:
            provenance = provenance_for([c.name for c in candidates(kind)], own)
        else:
            provenance = source.provenance
        out[kind] = _Knowledge(tuple(found), mine, provenance, remark)
    return out


def _name(source: KnowledgeSource) -> str:
    return "the embedded graph" if isinstance(source, LocalGraphSource) else source.description


def _describe_error(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return f"failed ({type(err).__name__}{': ' + text[:120] if text else ''})"


def _mobility(props: Properties, default: bool) -> bool:
    """Whether an item is movable: its flags if they say, else the caller's default."""
    if props:
        if props.get("immobile") is True or props.get("graspable") is False:
            return False
        if props.get("graspable") is True or props.get("immobile") is False:
            return True
    return default


def _fixture_by_name(kind: str) -> Classification | None:
    """A fridge or trash can named as a kind (not as an item) is typed like the fixture."""
    cands = candidates(kind)
    heads = {_fold_fixture(c.name) for c in cands}
    wholes = {_fold_fixture(c.name) for c in cands if "dropped" not in c.rule}
    if heads & FRIDGE_KINDS:
        return Classification(
            kind=kind, type="fridge", source="properties", evidence=f"kind {kind}"
        )
    if wholes & TRASH_KINDS:
        return Classification(
            kind=kind, type="trash_can", source="properties", evidence=f"kind {kind}"
        )
    return None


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


def _decide(kind: str, knowledge: _Knowledge, movable: bool) -> Classification:
    """The most specific candidate that any query answers, typed by query precedence.

    A movable item skips the device query (see the module doc): the next
    query its resource answers decides, and the evidence says why.
    """
    remark = f"; {knowledge.remark}" if knowledge.remark else ""
    for res in knowledge.resolutions:
        appliance = bool(knowledge.matches[DEVICE.name].get(res.resource))
        for query in QUERIES:  # precedence order, see queries.QUERIES
            if movable and query is DEVICE:
                continue
            categories = knowledge.matches[query.name].get(res.resource)
            if categories:
                why = f"; {MOVABLE_APPLIANCE}" if movable and appliance else ""
                return Classification(
                    kind=kind,
                    type=query.item_type,
                    source=knowledge.provenance,
                    evidence=f"dbc:{categories[0]}{why}{remark}",
                    resource=f"dbr:{res.resource}",
                    rule=res.rule,
                )
    first = knowledge.resolutions[0] if knowledge.resolutions else None
    return Classification(
        kind=kind,
        type=DEFAULT_TYPE,
        source="default",
        evidence=DEFAULT_EVIDENCE + remark,
        resource=f"dbr:{first.resource}" if first else None,
        rule=first.rule if first else None,
    )
