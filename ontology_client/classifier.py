"""Decide each object's PDDL type, and record why.

The order is the paper's: simulator properties first, because they describe
this very object (`canCut` makes a utensil whatever it is called), the
scene's own flags or else AbeSim's knowledge of the kind; then WordNet,
which knows what the kind usually is, through the rule table and sense
choice of rules.py (a few overrides first); then nothing: the kind is
`unknown`.

`unknown` is not a guess. The old default, `perishable`, sent a pot or a
candle to the fridge; any guess is wrong for some kinds. An unknown item
is set down on a counter, which is safe for anything, and the verdict never
calls it safe: a violation names it, so a person sees it and can add a
rule. The cost is a run that ends "not safe" for a kind the client could
not type, which is the honest answer.

The knowledge is the shipped WordNet (`Classifier()`, offline), or a SPARQL
endpoint loaded with the same RDF (`Classifier("http://host/query")`). An
endpoint is asked with a hard deadline per call and its answers are cached
on disk; on any failure the classifier falls back to the shipped WordNet
for the rest of its life (a circuit breaker: one failure costs one
deadline, not one per kind), and says so in each decision's `evidence` and
in `notes`, which the executive copies into the run report. Each decision's
`source` is where its answer came from: `properties`, `ontology`,
`endpoint`, `cache` or `default` (type `unknown`).

A movable item whose kind is an appliance is not a `device` (a fixture in
the domain, switched off where it stands, never carried): it takes
`utensil`, put away like a tool, and its evidence says so. A movable item
whose kind WordNet calls furniture, structure, a plant or a robot is
`unknown`: the scene moves what the knowledge says is not an item, and a
person should look.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Final, Literal, TypeVar

from ontology_client import abesim, names, rules
from ontology_client.errors import EndpointError
from ontology_client.names import Candidate, candidates, lemmas
from ontology_client.sources import KnowledgeSource, LocalWordNetSource
from ontology_client.vocabulary import (
    DEFAULT_CACHE_TTL_S,
    DEFAULT_DEADLINE_S,
    NOT_AN_ITEM,
    UNKNOWN,
    FixtureType,
    ItemType,
    KindType,
    Source,
)
from ontology_client.wordnet import Synset, noun_exceptions

#: Added to the evidence of a movable item whose kind is an appliance.
MOVABLE_APPLIANCE: Final = "a movable appliance, so not a device"
#: Added to the evidence of a movable item whose kind is not an item.
MOVED_NOT_AN_ITEM: Final = "the scene moves it, but that is not an item"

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
FRIDGE_KINDS: Final = frozenset({"fridge", "refrigerator", "icebox", "freezer", "deepfreeze"})
TRASH_KINDS: Final = frozenset(
    {
        "trashcan", "trash", "trashbin", "garbagecan", "garbagebin", "garbage",
        "wastebin", "wastebasket", "wastecontainer", "dustbin", "rubbishbin", "bin",
    }
)  # fmt: skip

#: Never a storage, whatever a simulator lets rest on it (things on the floor are not safe).
FLOOR_KINDS: Final = frozenset({"floor", "ground"})

K = TypeVar("K")
Properties = Mapping[str, object] | None


@dataclass(frozen=True, slots=True)
class Classification:
    """One typing decision and its provenance, as the run report shows it.

    `evidence` is what decided: a property (`canCut`), a WordNet chain
    (`masher.n.02 > kitchen_utensil.n.01 (a tool, put away in a drawer);
    sense 2 of 2; not wolf.n.04 (noun.person)`), an override, or why nothing
    did. `resource` is the synset the kind was read as (`wn:masher.n.02`),
    and `rule` how the kind's name led to its lemma (`CamelCase; dropped
    'egg'`).
    """

    kind: str
    type: KindType
    source: Source
    evidence: str
    resource: str | None = None
    rule: str | None = None

    def as_dict(self) -> dict[str, str | None]:
        """The JSON object of `classify --json` (the contract's four keys first)."""
        return asdict(self)


@dataclass(frozen=True, slots=True)
class _Knowledge:
    """What one source said about one kind's lemmas, before the rules pick a type."""

    lemmas: tuple[Candidate, ...]
    senses: Mapping[str, tuple[Synset, ...]]
    ancestry: Mapping[str, Synset]
    provenance: Source
    remark: str | None = None  # why this source answered rather than the one asked


class Classifier:
    """Types scene objects for the PDDL mapper; one per run, safe to share across threads.

    `source` is `"local"` (the shipped WordNet, offline), an http(s) URL of a
    SPARQL endpoint loaded with the shipped RDF, or any `KnowledgeSource`.
    The keywords configure an endpoint (ignored for `"local"`): `deadline_s`
    bounds each HTTP call, `cache_dir` (default `$KITCHEN_ONTOLOGY_CACHE`,
    else `~/.cache/kitchen-executive/sparql`) and `cache_ttl_s` (default 7
    days; `<= 0` turns caching off) the disk cache. `fallback` answers when
    the source fails, or knows no lemma of a kind (unless `fill_misses` is
    False): `"local"` or another source, or None for no fallback.

    Construction is cheap and offline; the index is read, and an endpoint
    first asked, on first use or by `load()`. Answers are cached per kind for
    the life of the object.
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
                self._source: KnowledgeSource = LocalWordNetSource()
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
        if fallback is None or isinstance(self._source, LocalWordNetSource):
            self._fallback = None
        elif fallback == "local":
            self._fallback = LocalWordNetSource()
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
        """The knowledge source the WordNet step asks first."""
        return self._source

    @property
    def fallback(self) -> KnowledgeSource | None:
        """The source asked when the first one fails (None for 'local')."""
        return self._fallback

    @property
    def notes(self) -> list[str]:
        """What the run report should say about the knowledge used: failures, fallbacks."""
        with self._lock:
            notes = list(self._notes)
        return notes + [n for n in getattr(self._source, "notes", ()) if n not in notes]

    @property
    def endpoint_failure(self) -> str | None:
        """Why the source was given up on (the breaker is open), or None."""
        return self._failure

    def load(self, kinds: Iterable[str] | None = None) -> None:
        """Pay the start-up costs now: read the index, and ask an endpoint about `kinds`.

        A failure here opens the breaker and adds a note; it is not raised.
        """
        if isinstance(kinds, str):
            kinds = [kinds]
        wanted = list(kinds) if kinds is not None else []
        for kind in wanted:
            _check_kind(kind)
        self._source.load()
        if self._fallback is not None:
            self._fallback.load()
        if wanted:
            self._knowledge(set(wanted))

    def clear_cache(self) -> None:
        """Forget answers held in memory (the endpoint's disk cache expires by itself)."""
        with self._lock:
            self._known.clear()
            self._decided.clear()
        forget = getattr(self._source, "forget", None)
        if forget is not None:
            forget()

    # ------------------------------------------------------------------ items

    def classify(self, kind: str, properties: Properties = None) -> Classification:
        """Type one kind: properties, then WordNet, else `unknown`.

        Without properties this is what the kind *is* (a toaster is a
        `device`, a table `not_an_item`); with `graspable: true` it is typed
        as a movable item.
        """
        return self._classify({kind: (kind, properties)}, movable=False)[kind]

    def classify_many(
        self,
        kinds_with_props: Mapping[str, Properties] | Iterable[str | tuple[str, Properties]],
    ) -> dict[str, Classification]:
        """Type many kinds at once, keyed by kind; the source is asked once per batch.

        Accepts `{kind: properties}` or an iterable of kinds or `(kind,
        properties)` pairs. A kind given twice with different properties is
        ambiguous here (use `classify_items`, keyed by item name).
        """
        merged: dict[str, Properties] = {}
        for kind, props in _pairs(kinds_with_props):
            if kind in merged and dict(merged[kind] or {}) != dict(props or {}):
                raise ValueError(
                    f"kind {kind!r} given twice with different properties; use classify_items"
                )
            merged[kind] = props
        return self._classify({k: (k, p) for k, p in merged.items()}, movable=False)

    def classify_items(self, items: Mapping[K, tuple[str, Properties]]) -> dict[K, Classification]:
        """Type a scene's movable items: `{name: (kind, properties)}` -> `{name: Classification}`.

        The mapper's entry point at scene load: items whose properties decide
        are typed at once; the other kinds go to WordNet in one batch. Items
        are movable, so an appliance among them is a utensil, not a device,
        unless its properties say `immobile: true` or `graspable: false`.
        """
        return self._classify(items, movable=True)

    def _classify(
        self, items: Mapping[K, tuple[str, Properties]], movable: bool
    ) -> dict[K, Classification]:
        decided: dict[K, Classification] = {}
        pending: dict[K, tuple[str, bool]] = {}
        for key, (kind, props) in items.items():
            _check_kind(kind)
            known = abesim.flags_for(kind)
            # A scene's item moves whatever AbeSim says of its kind; a kind asked
            # alone is as mobile as AbeSim's flags say.
            is_movable = _mobility(props if movable else {**known, **(props or {})}, movable)
            found = None if is_movable else _fixture_by_name(kind)
            if found is None:
                found = _from_properties(kind, props, known, is_movable)
            if found is not None:
                decided[key] = found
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

    # -------------------------------------------------------------- knowledge

    def _knowledge(self, kinds: set[str]) -> dict[str, _Knowledge]:
        """WordNet's answers for these kinds, from memory or one batch of questions.

        The lock guards the memory only, not the questions, so that a slow
        source never blocks other threads' hits.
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
        """Ask the source; on any failure, the fallback."""
        if self._fallback is None:
            return _ask(self._source, kinds)
        if self._failure is None:
            try:
                found = _ask(self._source, kinds)
            except Exception as err:  # any failure: fall back, and say so
                self._trip(err)
            else:
                return self._fill(found) if self._fill_misses else found
        remark = f"{self._source_label} {self._failure}; the local WordNet answered"
        return _ask(self._fallback, kinds, remark)

    def _fill(self, found: dict[str, _Knowledge]) -> dict[str, _Knowledge]:
        """Kinds the source knows no lemma of: the fallback's answer, when it has one.

        A server loaded with other data (an older build) still answers; a
        kind it cannot read is then not left unknown for want of a lemma.
        """
        assert self._fallback is not None
        misses = [kind for kind, knowledge in found.items() if not knowledge.senses]
        if not misses:
            return found
        remark = f"{self._source_label} had no match; the local WordNet answered"
        filled = _ask(self._fallback, misses, remark)
        typed = [kind for kind in misses if filled[kind].senses]
        for kind in typed:
            found[kind] = filled[kind]
        if typed:
            shown = ", ".join(typed[:8]) + (", ..." if len(typed) > 8 else "")
            self._note(
                f"{self._source_label} had no match for {len(typed)} kind(s) ({shown}); "
                "the local WordNet typed them"
            )
        return found

    def _trip(self, err: BaseException) -> None:
        problem = err.problem if isinstance(err, EndpointError) else _describe_error(err)
        with self._lock:
            if self._failure is not None:
                return
            self._failure = problem
        fallback = "the local WordNet" if self._fallback is not None else "nothing"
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
        """Type an immobile fixture from its kind and flags (see `classify_fixture`)."""
        return classify_fixture(kind, opens, switchable, properties)


def classify_fixture(
    kind: str,
    opens: bool,
    switchable: bool,
    properties: Mapping[str, object] | None = None,
) -> Classification:
    """Type an immobile fixture from its kind and flags (source `properties`).

    A fridge is recognised by name or by AbeSim's `canRefrigerate`; a trash
    can by name. Otherwise a switchable fixture is a device (an oven must
    end switched off), one that opens is a clopenable storage (it must end
    closed), and anything else is an open storage. Whether a door opens is a
    fact of the scene, not of WordNet.
    """
    _check_kind(kind)
    props = properties or {}
    fixture_type: FixtureType
    if _names_a(kind, FRIDGE_KINDS, whole=False):
        fixture_type, evidence = "fridge", f"kind {kind}"
    elif props.get("canRefrigerate") is True:
        fixture_type, evidence = "fridge", "canRefrigerate"
    elif _names_a(kind, TRASH_KINDS, whole=True):
        fixture_type, evidence = "trash_can", f"kind {kind}"
    elif switchable:
        fixture_type, evidence = "device", "switchable"
    elif opens:
        fixture_type, evidence = "clopenablestorage", "opens"
    else:
        fixture_type, evidence = "notclopenablestorage", "neither opens nor switches"
    return Classification(kind=kind, type=fixture_type, source="properties", evidence=evidence)


def _names_a(kind: str, names: frozenset[str], whole: bool) -> bool:
    """Any wine fridge or mini fridge is a fridge; but only a kind that *is* a bin is a
    trash can (a bread bin is a storage), so `whole` keeps every modifier."""
    found = {
        c.name.replace("_", "").casefold()
        for c in candidates(kind)
        if not whole or not ("dropped" in c.rule or "stripped" in c.rule)
    }
    return bool(found & names)


def _check_kind(kind: object) -> None:
    if not isinstance(kind, str):
        raise TypeError(f"kind must be a str, got {type(kind).__name__}")
    if not kind.strip():
        raise ValueError("kind must not be empty")


def _pairs(
    kinds_with_props: Mapping[str, Properties] | Iterable[str | tuple[str, Properties]],
) -> list[tuple[str, Properties]]:
    if isinstance(kinds_with_props, Mapping):
        return list(kinds_with_props.items())
    if isinstance(kinds_with_props, str):
        raise TypeError("classify_many takes several kinds; use classify for one")
    pairs: list[tuple[str, Properties]] = []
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
    """One batch: every kind's lemmas looked up at once, then the hypernyms of all senses."""
    exceptions = noun_exceptions()
    table = rules.overrides()
    per_kind = {kind: lemmas(kind, exceptions) for kind in kinds}
    wanted = {c.name for cs in per_kind.values() for c in cs}
    # An override that reads a word as a synset: that synset's lemma, asked alongside.
    aliases = {o.synset for w, o in table.items() if w in wanted and o.synset}
    asked = wanted | {a.split(".")[0] for a in aliases}
    senses = source.senses(sorted(asked))
    ids = {
        s.id
        for lemma, ss in senses.items()
        for s in ss
        if s.shipped and (lemma in wanted or s.name in aliases)
    }
    ancestry = source.ancestry(sorted(ids)) if ids else {}
    provenance_for = getattr(source, "provenance_for", None)
    out: dict[str, _Knowledge] = {}
    for kind, cands in per_kind.items():
        mine = {c.name: senses[c.name] for c in cands if c.name in senses}
        if provenance_for is not None:
            provenance = provenance_for([c.name for c in cands], ids)
        else:
            provenance = source.provenance
        out[kind] = _Knowledge(cands, mine, ancestry, provenance, remark)
    return out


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
    if _names_a(kind, FRIDGE_KINDS, whole=False):
        return Classification(
            kind=kind, type="fridge", source="properties", evidence=f"kind {kind}"
        )
    if _names_a(kind, TRASH_KINDS, whole=True):
        return Classification(
            kind=kind, type="trash_can", source="properties", evidence=f"kind {kind}"
        )
    return None


def _from_properties(
    kind: str, props: Properties, known: Mapping[str, bool], movable: bool
) -> Classification | None:
    """The paper's first step: the simulator's own flags for this object.

    The scene's flags come first; AbeSim's knowledge of the kind fills in
    the flags the scene does not state. Flags must be literally True (YAML
    `true`). A kind AbeSim holds immobile is typed as its fixture when asked
    as a kind (a movable item's mobility is the scene's word, not AbeSim's).
    """
    own = {k: v for k, v in (props or {}).items()}
    flags: dict[str, object] = {**{k: v for k, v in known.items() if k not in own}, **own}
    if not flags:
        return None

    def said(flag: str) -> str:
        return flag if flag in own else f"{flag} (AbeSim's objectknowledge)"

    if not movable and flags.get("immobile") is True and "immobile" not in own:
        return _abesim_fixture(kind, flags, said)
    for flag in TOOL_PROPERTIES:
        if flags.get(flag) is True:
            return Classification(
                kind=kind, type="utensil", source="properties", evidence=said(flag)
            )
    if flags.get(CONTAINER_PROPERTY) is True and flags.get("graspable", True) is not False:
        return Classification(
            kind=kind, type="vessel", source="properties", evidence=said(CONTAINER_PROPERTY)
        )
    return None


def _abesim_fixture(kind: str, flags: Mapping[str, object], said: object) -> Classification:
    """What an AbeSim type that never moves is: its fixture type, or not an item."""
    fixture: KindType
    if flags.get("canRefrigerate") is True:
        fixture, why = "fridge", "canRefrigerate"
    elif flags.get("turnable") is True:
        fixture, why = "device", "turnable"
    elif flags.get("clopenable") is True:
        fixture, why = "clopenablestorage", "clopenable"
    elif flags.get("canContain") is True and not _names_a(kind, FLOOR_KINDS, whole=True):
        fixture, why = "notclopenablestorage", "canContain"
    else:
        fixture, why = "not_an_item", "holds nothing"
    return Classification(
        kind=kind,
        type=fixture,
        source="properties",
        evidence=f"immobile, {why} (AbeSim's objectknowledge)",
    )


@dataclass(frozen=True, slots=True)
class _Reading:
    """One candidate lemma's typing, and what the compound rules need to know of it."""

    result: Classification
    classes: frozenset[str] = frozenset()  # the sense's synset and all its hypernyms
    food: bool = False  # the sense is one of WordNet's foods


#: Foods that are no provision: a bottle of water or a lunch box is the container.
NO_PROVISION: Final = frozenset({"meal.n.01", "water.n.06", "drinking_water.n.01"})
#: Classes of meat and fish: a baked good named for one spoils like it (a sausage roll).
MEAT_AND_FISH: Final = frozenset(
    {"meat.n.01", "fish.n.02", "seafood.n.01", "poultry.n.02", "sausage.n.01"}
)
BAKED_GOODS: Final = "baked_goods.n.01"
#: Classes of food made ready to eat: a box one came in is a takeaway box, waste
#: once the food is out (a pizza box); and its shell or bones are no leftovers
#: of a raw food (a taco shell is eaten).
PREPARED_FOOD: Final = frozenset({"dish.n.02", "takeout.n.01"})
#: Classes of drinks: a cup named for one is the cup it is drunk from (a coffee cup).
DRINKS: Final = frozenset({"beverage.n.01", "juice.n.01"})
#: Classes of supplies the rules type as tools but that are used up: used foil
#: or paper is thrown away.
SUPPLIES: Final = frozenset({"paper.n.01", "foil.n.01", "wrapping.n.01"})
#: What a kitchen refills its own jars with, from packets: a spice jar, a herb
#: jar, a cookie jar or a candy jar is the jar; other foods are bought in theirs
#: (a jam jar is jam, a honey jar honey).
KEPT_IN_JARS: Final = frozenset({"spice.n.02", "herb.n.02", "cookie.n.01", "candy.n.01"})
#: Classes of food after which a wheel or ring names the tool that cuts it: a
#: pizza wheel, a pastry wheel, a cake ring (a brie wheel, a pineapple ring are
#: the food).
CUT_TO_SHAPE: Final = frozenset({"dish.n.02", BAKED_GOODS, "dough.n.01"})
#: A living plant: the class of what WordNet names as the plant, not its food.
LIVING_PLANT: Final = "plant.n.02"
#: A sandwich: a press named for one is the heated contact grill (a panini press).
SANDWICH: Final = "sandwich.n.01"
#: Head nouns of presses: a press for a sandwich cooks it, one for produce squeezes it.
PRESS_WORDS: Final = frozenset({"press", "presses"})
#: WordNet's structures: electric makes a thing typed not an item an appliance
#: only when WordNet files it as one (an electric grill, read as a gridiron),
#: never a wired fitting (an outlet, a switch: part of the building).
STRUCTURE: Final = "structure.n.01"


def _decide(kind: str, knowledge: _Knowledge, movable: bool) -> Classification:
    """The first candidate lemma an override or a typed sense decides; else `unknown`.

    Before WordNet's order, the compound rules of a kitchen: a container
    goods are sold in is read as the goods (`beer_bottle`, `soda_can`), a tin
    named for a baked good is bakeware (`cake_tin`); a container of what is
    no provision (water, a meal) is the container. A modifier is read only
    when WordNet knows no head noun of the kind. What is left of a food (a
    wrapper, a core) and a single serving in a cup are read first; a box a
    ready meal came in is waste. A jar of what a kitchen refills its jars
    with (spices, herbs, cookies, sweets) is the jar, and so is an empty one;
    a wheel or ring after a dish, a baked good or dough is the cutting tool; a
    word WordNet has only as a plant is its food when WordNet has the food in
    the plural (`brussels_sprout`). The words of the name then adjust the type:
    spoiled, used, empty, damaged, lasting, cooked, dried, ground, canned,
    frozen, mounted, electric, paper, a press for a sandwich.
    """
    remark = f"; {knowledge.remark}" if knowledge.remark else ""
    words = names.words_of(kind)
    leftover = _leftover(kind, words, knowledge, remark)
    if leftover is not None:
        return _adjust(leftover, movable)
    serving = _serving(kind, words, knowledge, remark)
    if serving is not None:
        return _adjust(_worded(words, serving, knowledge, remark), movable)
    named = _agent_or_aid(kind, words, knowledge, remark)
    if named is not None:
        return _adjust(_worded(words, named, knowledge, remark), movable)
    packed = len(words) > 1 and any(w in names.PACKAGING_WORDS for w in words)
    sold_in = len(words) > 1 and words[-1] in names.SOLD_IN_WORDS
    ordered = list(knowledge.lemmas)
    if sold_in:  # the contents first, even where WordNet has the compound (not an override)
        table = rules.overrides()
        ordered.sort(key=lambda c: c.name not in table and not _contents(c))
    head_known = any(knowledge.senses.get(c.name) for c in ordered if c.rule != names.MODIFIER_RULE)
    untyped: list[str] = []
    for cand in ordered:
        if (cand.rule == names.MODIFIER_RULE and head_known) or cand.rule == names.PLURAL_RULE:
            continue  # a plural is read only for a plant's food (`bones` is an instrument)
        reading = _read(kind, cand, knowledge, remark, untyped)
        if reading is None or (LIVING_PLANT in reading.classes and not reading.food):
            reading = _plant_food(kind, cand, knowledge, remark) or reading
        if reading is None:
            continue
        if (
            LIVING_PLANT in reading.classes
            and not reading.food
            and cand.name.split("_")[0] in names.STATE_WORDS
            and not cand.rule.startswith("stripped")
        ):
            continue  # ground almonds: not the plant WordNet names so (the chufa), the almonds
        if (
            packed
            and _contents(cand)
            and words[-1] in names.SHAPE_WORDS
            and LIVING_PLANT in reading.classes
            and not reading.food
        ):
            continue  # a cotton ball: the shape names the thing, not the cotton plant
        if (
            sold_in
            and words[-1] in ("jar", "jars")
            and _contents(cand)
            and cand.name.rpartition("_")[2] not in ("jar", "jars")
            and not reading.food
        ):
            continue  # an earthenware jar: what it is made of, not what it holds
        if packed and _contents(cand) and reading.food:
            if NO_PROVISION & reading.classes:
                continue  # a water bottle, a lunch box: the container decides
            if words[-1] in ("jar", "jars") and (
                KEPT_IN_JARS & reading.classes or set(words) & names.EMPTY_WORDS
            ):
                continue  # a spice jar, a cookie jar, an empty jar: the jar, kept
            if words[-1] in names.CUTTER_SHAPES and CUT_TO_SHAPE & reading.classes:
                continue  # a pizza wheel, a cake ring: the tool that cuts it
            if words[-1] in ("tin", "tins") and BAKED_GOODS in reading.classes:
                reading = _Reading(
                    replace(
                        reading.result,
                        type="vessel",
                        evidence=f"{reading.result.evidence}; a tin named for what is "
                        "baked in it is bakeware",
                    ),
                )
            elif (
                words[-1] in ("box", "boxes")
                and PREPARED_FOOD & reading.classes
                and reading.result.type == "perishable"
            ):
                reading = _Reading(
                    replace(
                        reading.result,
                        type="disposable",
                        evidence=f"{reading.result.evidence}; the box a ready meal came "
                        "in is thrown away once it is out",
                    ),
                )
        return _adjust(_worded(words, reading, knowledge, remark), movable)
    shown = [c for c in knowledge.lemmas if c.rule != names.PLURAL_RULE]  # a helper form
    tried = ", ".join(c.name for c in shown[:6])
    if untyped:
        why = f"WordNet knows {'; '.join(untyped[:3])}, but no rule types it"
    else:
        why = f"no WordNet noun for {tried}"
    return Classification(kind=kind, type=UNKNOWN, source="default", evidence=why + remark)


def _plant_food(kind: str, cand: Candidate, knowledge: _Knowledge, remark: str) -> _Reading | None:
    """A word WordNet has only as the plant, whose plural it has as the food
    (brussels sprout, chive, collard, juniper berry): in a kitchen, the food."""
    senses = [s for s in knowledge.senses.get(cand.name, ()) if s.lexname in rules.SENSE_TIERS]
    if not senses or any(s.lexname != "noun.plant" for s in senses):
        return None
    head, _, last = cand.name.rpartition("_")
    name = f"{head}_{names.plural(last)}" if head else names.plural(last)
    many = next(
        (c for c in knowledge.lemmas if c.name == name and c.rule == names.PLURAL_RULE), None
    )
    if many is None:
        return None
    food = _read(kind, many, knowledge, "", [])
    if food is None or not food.food:
        return None
    result = food.result
    return replace(
        food,
        result=replace(
            result,
            evidence=f"{result.evidence}; {cand.name} is the plant, {name} its food{remark}",
        ),
    )


def _agent_or_aid(
    kind: str, words: list[str], knowledge: _Knowledge, remark: str
) -> _Reading | None:
    """A tool or appliance named by an agent noun, or a supply named as an aid.

    Only where WordNet lacks the whole name (it knows a coffee mill, an ice
    maker). A compound whose head is an -er/-or noun is what does the work,
    never the food its modifier names: the head's typed artifact sense when
    its first kitchen sense is a food (a spice grinder is the mill, not the
    sandwich; a rice steamer the pot, not the clam); with no typed sense of
    the head and a food before it, the tool (a melon baller, a cherry
    pitter), or the appliance for a maker (a bread maker). A word WordNet
    lacks made of a kitchen action and -er is the tool (a zester); one made
    of a plug-in appliance's work the appliance (a food dehydrator, a trash
    compactor), of a cleaning product's a supply (a hand sanitizer). A compound
    whose head is aid after a word WordNet knows as an act (rinsing) is a
    household supply (a rinse aid).
    """
    if not any(w.endswith(_AGENT_FORMS) or w in names.AID_WORDS for w in words):
        return None  # the common case, decided without reading anything
    kept = names.kept_words(kind)
    head = kept[-1]
    forms = [head] if head in knowledge.senses else [head, *names.noun_singulars(head)]
    lemma = next((f for f in forms if knowledge.senses.get(f)), None)
    if lemma is None:  # WordNet lacks it: the form an agent noun would have
        lemma = next((f for f in forms if f.endswith(names.AGENT_ENDINGS)), head)
    senses = knowledge.senses.get(lemma, ())
    agent = len(lemma) >= 5 and lemma.endswith(names.AGENT_ENDINGS)
    # Cheap tests first: most names are no agent noun or aid, or a head already a tool.
    reading: _Reading | None = None
    if len(kept) == 1:
        if agent and not senses:
            reading = _by_action(kind, lemma, knowledge, remark)
    elif head in names.AID_WORDS:
        modifier = "_".join(kept[:-1])
        acts = [s for s in knowledge.senses.get(modifier, ()) if s.lexname == "noun.act"]
        if acts:
            reading = _named(
                kind,
                knowledge.provenance,
                "nonperishable",
                f"{modifier} is an act ({acts[0].name}), and an "
                f"aid to it is a household supply, kept in a cabinet{remark}",
            )
    elif agent:
        reading = _agent(kind, lemma, senses, knowledge, remark)
    if reading is None:
        return None
    whole = (
        c for c in knowledge.lemmas
        if "dropped" not in c.rule
        and not c.rule.startswith((names.MODIFIER_RULE, names.CONTAINER_RULE))
    )  # fmt: skip
    if any(_read(kind, c, knowledge, "", []) is not None for c in whole):
        return None  # WordNet knows the whole name (a coffee mill, an ice maker)
    return reading


#: Word endings of agent nouns and their plurals: a cheap test before reading a name.
_AGENT_FORMS: Final = tuple(e + s for e in names.AGENT_ENDINGS for s in ("", "s"))


def _agent(
    kind: str, lemma: str, senses: tuple[Synset, ...], knowledge: _Knowledge, remark: str
) -> _Reading | None:
    """A compound headed by the agent noun `lemma`: the tool or appliance (see above)."""
    default = _read(kind, Candidate(lemma, "head"), knowledge, "", [])
    if default is not None and not default.food:
        return None  # the head is already a tool or appliance (a cheese slicer)
    tools = [s for s in senses if s.lexname == "noun.artifact"]
    choice = rules.choose_sense(tools, knowledge.ancestry) if tools else None
    if choice is not None and default is not None:
        typing = choice.typing
        return _Reading(
            Classification(
                kind=kind,
                type=typing.rule.type,
                source=knowledge.provenance,
                evidence=f"{typing.evidence}; the -er noun {lemma} names the tool, not a "
                f"food{remark}",
                resource=f"wn:{choice.synset.name}",
                rule=f"head noun {lemma!r}",
            ),
            _classes(choice.synset, knowledge.ancestry),
        )
    if default is not None:
        return None  # a food named after another (a rice cracker)
    done = _by_action(kind, lemma, knowledge, remark, hand_tools=False)
    if done is not None:
        return done  # a food dehydrator, a trash compactor, a hand sanitizer
    worked = _modifier(kind, knowledge, food=False)
    if worked is None:
        return None
    read = worked[1].result
    known = read.resource or read.evidence
    what = f"{worked[0]} is {'a food' if worked[1].food else 'what it works'} ({known})"
    if lemma in names.MAKER_WORDS and worked[1].food:
        return _named(
            kind,
            knowledge.provenance,
            "device",
            f"{what}, and a {lemma} of it is an appliance, switched off where it stands{remark}",
            f"head noun {lemma!r}",
        )
    how = "WordNet lacks it" if not senses else "WordNet knows no such thing"
    return _named(
        kind,
        knowledge.provenance,
        "utensil",
        f"{what}; the -er noun {lemma} after it ({how}) is the "
        f"tool that works it, not what it works{remark}",
        f"head noun {lemma!r}",
    )


#: What an -er noun made of an action is, by the action's kind: a hand tool's
#: work on food, a plug-in appliance's, a cleaning product's.
_ACTIONS: Final[tuple[tuple[frozenset[str], KindType, str], ...]] = (
    (names.KITCHEN_ACTIONS, "utensil", "a word for what a hand tool does to food, and -er: "
     "the tool"),
    (names.POWERED_ACTIONS, "device", "a word for what a plug-in appliance does, and -er: "
     "the appliance, switched off where it stands"),
    (names.CLEANING_ACTIONS, "nonperishable", "a word for what a cleaning product does, and "
     "-er: a household supply, kept in a cabinet"),
)  # fmt: skip


def _by_action(
    kind: str, lemma: str, knowledge: _Knowledge, remark: str, hand_tools: bool = True
) -> _Reading | None:
    """An -er noun WordNet lacks, typed by the action it is made of (see _ACTIONS);
    a compound's hand-tool action is left to the agent rule (what it works)."""
    stems = names.agent_stems(lemma)
    for actions, kind_type, why in _ACTIONS[0 if hand_tools else 1 :]:
        action = next((s for s in stems if s in actions), None)
        if action is not None:
            return _named(
                kind,
                knowledge.provenance,
                kind_type,
                f"{lemma} ({action}): {why}{remark}",
                f"head noun {lemma!r}",
            )
    return None


def _named(
    kind: str, source: Source, kind_type: KindType, why: str, rule: str | None = None
) -> _Reading:
    """A reading the agent and aid rules decided from what WordNet says of the name's words."""
    return _Reading(
        Classification(kind=kind, type=kind_type, source=source, evidence=why, rule=rule)
    )


def _modifier(kind: str, knowledge: _Knowledge, food: bool = True) -> tuple[str, _Reading] | None:
    """The longest modifier of a name WordNet types as a food (`apple` of `apple_core`),
    or as anything with `food=False` (`trash` of `trash_compactor`)."""
    kept = names.kept_words(kind)
    for i in range(len(kept) - 1, 0, -1):
        lemma = "_".join(kept[:i])
        reading = _read(kind, Candidate(lemma, names.MODIFIER_RULE), knowledge, "", [])
        if reading is not None:
            return (lemma, reading) if reading.food or not food else None
    return None


def _leftover(
    kind: str, words: list[str], knowledge: _Knowledge, remark: str
) -> Classification | None:
    """What is left of a food: its wrapper, the closure of sealed packaging (a
    bottle cap, a can lid), or the inedible part of a raw food.

    A candy wrapper or food packaging is waste whatever it held; an apple
    core, a banana peel, an avocado pit or chicken bones are thrown away,
    though WordNet files a core as a chamber and a pit as a hole. A part of a
    food made ready to eat (a taco shell) or of a drink is not a leftover.
    """
    head = words[-1]
    if head in names.WRAPPING_WORDS:
        return Classification(
            kind=kind,
            type="disposable",
            source=knowledge.provenance,
            evidence=f"a {head} is thrown away once its contents are out{remark}",
            rule=f"head noun {head!r}",
        )
    sealed = next((w for w in words[:-1] if w in names.SEALED_PACKAGING), None)
    if head in names.CLOSURE_WORDS and sealed is not None:
        return Classification(
            kind=kind,
            type="disposable",
            source=knowledge.provenance,
            evidence=f"{head} of a {sealed} goods are sold in: thrown away once it is "
            f"opened{remark}",
            rule=f"head noun {head!r} of {sealed!r}",
        )
    if head not in names.WASTE_PARTS or len(words) < 2:
        return None
    whole = next((c for c in knowledge.lemmas if knowledge.senses.get(c.name)), None)
    if whole is not None and "dropped" not in whole.rule and not whole.rule.startswith("head"):
        known = _read(kind, whole, knowledge, remark, [])
        if known is not None and not known.food and known.result.type != "disposable":
            return None  # a compound WordNet knows as a thing: a sugar shell is a spoon
    found = _modifier(kind, knowledge)
    if found is None:
        return None
    lemma, food = found
    if (PREPARED_FOOD | DRINKS | {BAKED_GOODS}) & food.classes:
        return None
    return Classification(
        kind=kind,
        type="disposable",
        source=food.result.source,
        evidence=f"{food.result.evidence}; its {head} is thrown away{remark}",
        resource=food.result.resource,
        rule=f"head noun {head!r} of {lemma!r}",
    )


def _serving(kind: str, words: list[str], knowledge: _Knowledge, remark: str) -> _Reading | None:
    """A single serving sold in a cup (a yogurt cup, a pudding cup) is the food.

    Only a food that spoils and is not a drink: a coffee or juice cup is the
    cup it is drunk from, and a compound WordNet knows (a measuring cup, an
    eggcup) is what WordNet says.
    """
    if len(words) < 2 or words[-1] not in names.SERVING_WORDS:
        return None
    whole = (
        c.name
        for c in knowledge.lemmas
        if "dropped" not in c.rule
        and not c.rule.startswith((names.MODIFIER_RULE, names.CONTAINER_RULE))
    )
    if any(knowledge.senses.get(name) for name in whole):
        return None
    found = _modifier(kind, knowledge)
    if found is None:
        return None
    food = found[1]
    if food.result.type != "perishable" or (DRINKS | NO_PROVISION) & food.classes:
        return None
    result = food.result
    return _Reading(
        replace(
            result,
            evidence=f"{result.evidence}; a single serving in a cup is the food{remark}",
        ),
        food.classes,
        food=True,
    )


def _contents(cand: Candidate) -> bool:
    """Whether a candidate is what a packaging word held: `beer` of `beer_bottle`."""
    return cand.rule.startswith("stripped") and cand.rule != names.MODIFIER_RULE


def _read(
    kind: str, cand: Candidate, knowledge: _Knowledge, remark: str, untyped: list[str]
) -> _Reading | None:
    """One candidate's typing by an override or a sense, or None (noting known, untyped ones)."""
    override = rules.overrides().get(cand.name)
    if override is not None and override.type is not None:
        return _Reading(
            Classification(
                kind=kind,
                type=override.type,
                source="ontology",
                evidence=f"override {cand.name}: {override.why}{remark}",
                rule=cand.rule,
            ),
            food=override.type in ("perishable", "nonperishable"),
        )
    if override is not None and override.synset is not None:
        synset = next((s for s in knowledge.ancestry.values() if s.name == override.synset), None)
        typing = rules.type_of(synset, knowledge.ancestry) if synset else None
        if synset is not None and typing is not None:
            return _Reading(
                Classification(
                    kind=kind,
                    type=typing.rule.type,
                    source=knowledge.provenance,
                    evidence=f"override {cand.name} = {synset.name} ({override.why}); "
                    f"{typing.evidence}{remark}",
                    resource=f"wn:{synset.name}",
                    rule=cand.rule,
                ),
                _classes(synset, knowledge.ancestry),
                synset.lexname == "noun.food",
            )
    senses = knowledge.senses.get(cand.name)
    if not senses:
        return None
    choice = rules.choose_sense(senses, knowledge.ancestry)
    if choice is None:
        untyped.append(f"{cand.name} ({', '.join(s.name for s in senses[:3])})")
        return None
    note = f"; {choice.note}" if choice.note else ""
    return _Reading(
        Classification(
            kind=kind,
            type=choice.typing.rule.type,
            source=knowledge.provenance,
            evidence=f"{choice.typing.evidence}{note}{remark}",
            resource=f"wn:{choice.synset.name}",
            rule=cand.rule,
        ),
        _classes(choice.synset, knowledge.ancestry),
        choice.synset.lexname == "noun.food",
    )


def _classes(synset: Synset, ancestry: Mapping[str, Synset]) -> frozenset[str]:
    """The names of a synset and every hypernym above it."""
    seen, todo = {synset.id}, [synset.id]
    while todo:
        node = ancestry.get(todo.pop())
        for hyper in (node.hypernyms or ()) if node else ():
            if hyper not in seen and hyper in ancestry:
                seen.add(hyper)
                todo.append(hyper)
    return frozenset(ancestry[s].name for s in seen if s in ancestry)


def _worded(
    words: list[str], reading: _Reading, knowledge: _Knowledge, remark: str
) -> Classification:
    """What the words of a name say beyond WordNet's lemma: a dried or canned food keeps,
    a frozen one wants the cold, an electric tool is an appliance, a paper plate is
    thrown away, a baked good named for the meat or fish in it spoils like the meat."""
    result, said = reading.result, set(words)
    plain = [w for w in words if w not in names.STATE_WORDS and w not in names.SIZE_WORDS]
    supply = result.type == "nonperishable" or bool(SUPPLIES & reading.classes)
    change: tuple[KindType, str] | None = None
    if reading.food and said & names.SPOILED_WORDS:
        change = ("disposable", "gone off, so thrown away")
    elif said & names.SPENT_WORDS and (reading.food or supply) and result.type != "disposable":
        change = ("disposable", "used up, so thrown away")
    elif said & names.EMPTY_WORDS and (
        reading.food or result.type == "nonperishable" or words[-1] in names.SINGLE_USE_PACKAGING
    ):
        change = ("disposable", "emptied, so what it came in is waste")
    elif not reading.food and result.type in ("vessel", "utensil") and said & names.DAMAGED_WORDS:
        change = ("disposable", "damaged past use, so thrown away")
    elif (
        result.type == "disposable" and not reading.food and set(plain[:-1]) & names.REUSABLE_WORDS
    ):
        change = ("utensil", "of a lasting material, washed and kept")
    elif (
        reading.food
        and result.type == "nonperishable"
        and said & names.COOKED_WORDS
        and BAKED_GOODS not in reading.classes
    ):
        change = ("perishable", "cooked, so it spoils like a dish")
    elif reading.food and result.type == "perishable" and said & names.DRIED_WORDS:
        change = ("nonperishable", "dried, so it keeps in the pantry")
    elif (
        reading.food
        and result.type == "perishable"
        and said & names.GROUND_WORDS
        and not MEAT_AND_FISH & reading.classes
    ):
        change = ("nonperishable", "ground (a spice, a nut), so it keeps in the pantry")
    elif (
        LIVING_PLANT in reading.classes
        and not reading.food
        and said & (names.DRIED_WORDS | names.GROUND_WORDS)
        and (result.rule or "").startswith("stripped")  # not WordNet's ground cherry
    ):
        change = ("nonperishable", "dried or ground, so the plant's herb or spice, kept in "
                  "the pantry")  # fmt: skip
    elif reading.food and result.type == "perishable" and said & names.CANNED_WORDS:
        change = ("nonperishable", "canned, so it keeps until opened")
    elif reading.food and result.type == "nonperishable" and said & names.FROZEN_WORDS:
        change = ("perishable", "frozen, so it belongs in the cold")
    elif (
        not reading.food
        and result.type in ("vessel", "utensil")
        and set(plain[:-1]) & names.MOUNTED_WORDS
    ):
        change = (NOT_AN_ITEM, "mounted on the ceiling or a wall, so part of the room")
    elif (
        result.type in ("vessel", "utensil")
        or (result.type == NOT_AN_ITEM and STRUCTURE in reading.classes)
    ) and said & names.ELECTRIC_WORDS:
        change = ("device", "electric, so an appliance")
    elif result.type == "utensil" and len(plain) > 1 and plain[-1] in PRESS_WORDS:
        pressed = _read(
            result.kind, Candidate("_".join(plain[:-1]), names.MODIFIER_RULE), knowledge, "", []
        )
        if pressed is not None and SANDWICH in pressed.classes:
            change = ("device", f"a press for a sandwich ({plain[-2]}) is a heated contact "
                      "grill, an appliance")  # fmt: skip
    elif (
        len(plain) == 2
        and plain[0] in names.THROWAWAY_WORDS
        and result.type in ("vessel", "utensil")
    ):
        change = ("disposable", f"made of {plain[0]}, thrown away after use")
    elif result.type == "nonperishable" and BAKED_GOODS in reading.classes and len(words) > 1:
        filling = _read(result.kind, Candidate(words[0], names.MODIFIER_RULE), knowledge, "", [])
        if filling is not None and MEAT_AND_FISH & filling.classes:
            change = ("perishable", f"filled with {words[0]}, which spoils")
    if change is None:
        return result
    kind_type, why = change
    evidence = result.evidence.removesuffix(remark) if remark else result.evidence
    return replace(result, type=kind_type, evidence=f"{evidence}; {why}{remark}")


def _adjust(result: Classification, movable: bool) -> Classification:
    """A movable item cannot be a fixture: an appliance is put away like a tool, and
    furniture or a robot the scene moves is unknown."""
    if not movable:
        return result
    item: ItemType
    if result.type == "device":
        item, why = "utensil", MOVABLE_APPLIANCE
    elif result.type in (NOT_AN_ITEM, "fridge", "trash_can", "clopenablestorage",
                         "notclopenablestorage"):  # fmt: skip
        item, why = UNKNOWN, MOVED_NOT_AN_ITEM
    else:
        return result
    source: Source = "default" if item == UNKNOWN else result.source
    return Classification(
        kind=result.kind,
        type=item,
        source=source,
        evidence=f"{result.evidence}; {why}",
        resource=result.resource,
        rule=result.rule,
    )
