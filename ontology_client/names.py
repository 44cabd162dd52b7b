"""From a scene's `kind` to the DBpedia resource names that might denote it.

Scenes name kinds three ways: AbeSim CamelCase with the object's state,
packaging and size folded in (`PeeledRedOnion`, `SugarBag`, `MediumBowl`),
snake_case (`frying_pan`), or DBpedia resource names (`Frying_pan`,
`Chef's_knife`). DBpedia knows the thing, not its state: a peeled red onion
is a red onion, which is an onion. So each kind yields an ordered list of
candidate names, most specific first, each with the rule that produced it;
the classifier takes the first candidate the graph can classify, so the
report can say *why* `GratedMozzarellaBag` was typed as Mozzarella.

English compounds put the head noun last (a *red onion* is an onion, an
*onion peel* is a peel), so a candidate is shortened by dropping leading
modifiers, never the head.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Final, Protocol

#: Words for how an item is prepared or kept; DBpedia names the thing without them.
STATE_WORDS: Final = frozenset(
    {
        "peeled", "unpeeled", "grated", "chopped", "sliced", "diced", "cubed", "minced",
        "mashed", "cut", "halved", "quartered", "shredded", "crushed", "ground", "whole",
        "fresh", "raw", "cooked", "boiled", "fried", "baked", "roasted", "grilled",
        "steamed", "toasted", "frozen", "thawed", "melted", "softened", "ripe", "unripe",
        "washed", "clean", "dirty", "used", "empty", "full", "open", "opened", "closed",
        "sealed", "beaten", "whipped", "seeded", "pitted", "skinned", "trimmed", "dried",
        "unopened", "leftover", "spare", "organic", "canned", "tinned", "bottled", "jarred",
        "packaged", "bagged", "smoked", "salted", "unsalted", "pickled", "marinated",
        "hot", "cold", "warm", "chilled", "iced", "rinsed", "drained", "zested", "juiced",
        "blanched", "poached", "scrambled", "hardboiled", "softboiled", "uncooked", "prepped",
    }
)  # fmt: skip
#: Words for what an item comes in, or a portion or cut of it: a sugar bag is
#: sugar, a chicken breast is chicken. Stripped only after the whole name was
#: tried, so `Bay_leaf`, `Sunflower_seed` or `Pork_chop` are found first.
PACKAGING_WORDS: Final = frozenset(
    {
        "bag", "bags", "jar", "jars", "bottle", "bottles", "box", "boxes", "carton",
        "can", "cans", "tin", "tins", "pack", "packet", "package", "sack", "tub", "tube",
        "pouch", "wrapper", "bunch", "head", "clove", "cloves", "piece", "pieces",
        "slice", "slices", "stick", "sticks", "sprig", "sprigs", "wedge", "wedges",
        "portion", "block", "sachet", "punnet", "crate", "loaf", "bulb", "cube", "cubes",
        "bar", "bars", "leaf", "leaves", "stalk", "stalks", "handful", "pinch", "container",
        "fillet", "fillets", "breast", "breasts", "thigh", "thighs", "drumstick", "drumsticks",
        "wing", "wings", "loin", "chop", "chops", "rasher", "rashers", "strip", "strips",
        "florets", "floret", "kernels", "grains", "seeds",
    }
)  # fmt: skip
#: Words for size; a medium bowl is a bowl.
SIZE_WORDS: Final = frozenset(
    {"small", "medium", "large", "big", "little", "mini", "tiny", "huge", "jumbo", "extra"}
)
#: Glue words in "bag of sugar", dropped with the packaging word before them.
_OF_WORDS: Final = frozenset({"of"})

_CAMEL_WORD = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|[0-9]+")
_NOT_A_NAME = re.compile(r"[\s<>\"{}|^`\\]")


@dataclass(frozen=True)
class Candidate:
    """A DBpedia-style resource name to try, and the rule that produced it."""

    name: str
    rule: str


def candidates(kind: str) -> tuple[Candidate, ...]:
    """Every name worth trying for `kind`, most specific first, without duplicates.

    Order: the kind itself (as written, or re-cased from CamelCase or
    snake_case); the same with state, packaging, size words and numbers
    stripped; then shorter and shorter tails of that (dropped modifiers),
    down to the head noun. After each, its singular if the last word looks
    plural (`Strawberries` -> `Strawberry`).
    """
    if not isinstance(kind, str):
        raise TypeError(f"kind must be a str, got {type(kind).__name__}")
    kind = kind.strip()
    if not kind:
        raise ValueError("kind must not be empty")

    out: dict[str, Candidate] = {}

    def add(name: str, rule: str) -> None:
        for form, why in ((name, rule), *((s, f"{rule}; singular") for s in _singulars(name))):
            if form and form not in out and not _NOT_A_NAME.search(form):
                out[form] = Candidate(form, why)

    words, style = _split(kind)
    add(kind if style == "as given" else _join(words), style)

    kept, stripped = _strip(words)
    steps = [f"stripped {_quoted(stripped)}"] if stripped else []
    if steps:
        add(_join(kept), steps[0])
    for i in range(1, len(kept)):
        add(_join(kept[i:]), "; ".join([*steps, f"dropped {_quoted(kept[:i])}"]))
    return tuple(out.values())


def _quoted(words: Iterable[str]) -> str:
    return ", ".join(repr(w) for w in words)


def _split(kind: str) -> tuple[list[str], str]:
    """Lower-case words of a kind, and the rule its first candidate is named by.

    `as given` means the kind already reads as a resource name (`Frying_pan`,
    `Onion`, `Parmigiano-Reggiano`) and is tried verbatim.
    """
    if " " in kind:
        return [w.lower() for w in kind.split()], "words"
    if "_" in kind:
        words = [w.lower() for w in kind.split("_") if w]
        return words, "as given" if kind[0].isupper() else "snake_case"
    camel = _CAMEL_WORD.findall(kind)
    if len(camel) > 1 and "".join(camel) == kind:
        return [w.lower() for w in camel], "CamelCase"
    return [kind.lower()], "as given" if kind[0].isupper() else "snake_case"


def _join(words: Iterable[str]) -> str:
    """DBpedia spelling: first letter upper-case, words joined by underscores."""
    name = "_".join(words)
    return name[:1].upper() + name[1:]


def _strip(words: list[str]) -> tuple[list[str], list[str]]:
    """Drop state, size and packaging words and numbers, never every word.

    A packaging word alone is the thing itself (a `Jar` is a jar), so it is
    only stripped when something else is left; "bag of sugar" loses "of" too.
    """
    kept: list[str] = []
    stripped: list[str] = []
    for i, word in enumerate(words):
        modifier = word in STATE_WORDS or word in SIZE_WORDS or word.isdigit()
        glue = word in _OF_WORDS and i > 0 and words[i - 1] in PACKAGING_WORDS
        (stripped if modifier or glue else kept).append(word)
    nouns = [w for w in kept if w not in PACKAGING_WORDS]
    if nouns and len(nouns) < len(kept):
        stripped.extend(w for w in kept if w in PACKAGING_WORDS)
        kept = nouns
    if not kept:  # "Fresh", "Medium": nothing but modifiers, keep the word itself
        return words, []
    order = {w: i for i, w in enumerate(words)}
    return kept, sorted(stripped, key=lambda w: order[w])


def _singulars(name: str) -> list[str]:
    """Singular spellings of a name whose last word looks plural."""
    if not name:
        return []
    head, _, last = name.rpartition("_")
    prefix = f"{head}_" if head else ""
    forms: list[str] = []
    low = last.lower()
    if len(low) <= 3 or low.endswith(("ss", "us", "is")) or not low.endswith("s"):
        return forms
    if low.endswith("ies"):
        forms.append(last[:-3] + "y")
    elif low.endswith("ves"):
        forms += [last[:-3] + "f", last[:-3] + "fe"]
    elif low.endswith(("ches", "shes", "xes", "oes", "sses")):
        forms.append(last[:-2])
    else:
        forms.append(last[:-1])
    return [prefix + f for f in forms]


class NameLookup(Protocol):
    """Anything that can say which resource a name denotes (a knowledge source)."""

    def resolve(self, names: Iterable[str]) -> Mapping[str, _LookupLike]: ...


class _LookupLike(Protocol):
    @property
    def resource(self) -> str: ...

    @property
    def via(self) -> str: ...


@dataclass(frozen=True)
class Resolution:
    """A kind resolved to a graph resource: which candidate hit, by which rule and path."""

    kind: str
    candidate: Candidate
    resource: str
    via: str

    @property
    def rule(self) -> str:
        """The naming rule, plus the redirect or label step when one was needed."""
        extra = self.via.removeprefix("resource").lstrip(", ")
        return f"{self.candidate.rule}; {extra}" if extra else self.candidate.rule


def resolve_all(kind: str, lookup: NameLookup) -> list[Resolution]:
    """Every candidate of `kind` the graph knows, most specific first."""
    return resolve_batch([kind], lookup)[kind]


def resolve_batch(kinds: Iterable[str], lookup: NameLookup) -> dict[str, list[Resolution]]:
    """`resolve_all` for many kinds with one `lookup.resolve` call (one round trip remotely)."""
    cands = {kind: candidates(kind) for kind in dict.fromkeys(kinds)}
    found = lookup.resolve(list(dict.fromkeys(c.name for cs in cands.values() for c in cs)))
    return {
        kind: [
            Resolution(kind, c, found[c.name].resource, found[c.name].via)
            for c in cs
            if c.name in found
        ]
        for kind, cs in cands.items()
    }


def resolve(kind: str, lookup: NameLookup) -> Resolution | None:
    """The most specific candidate of `kind` the graph knows, or None."""
    hits = resolve_all(kind, lookup)
    return hits[0] if hits else None
