"""From a scene's `kind` to the WordNet lemmas that might denote it.

Scenes name kinds three ways: AbeSim CamelCase with the object's state,
packaging and size folded in (`PeeledRedOnion`, `SugarBag`, `MediumBowl`),
snake_case as other simulators write categories (`frying_pan`,
`saucepan_with_lid`), or capitalised names (`Frying_pan`). WordNet knows the
thing, not its state: a peeled red onion is a red onion, which is an onion.
So each kind yields an ordered list of candidate lemmas, most specific
first, each with the rule that produced it; the classifier takes the first
candidate WordNet can type, so the report can say *why*
`GratedMozzarellaBag` was typed as mozzarella.

English compounds put the head noun last (a *red onion* is an onion, an
*onion peel* is a peel), so a candidate is shortened by dropping leading
modifiers, never the head.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Final

#: Words for how an item is prepared or kept; WordNet names the thing without them.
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
        "spent", "emptied", "crumpled", "torn", "ripped", "broken", "shattered", "rotten",
        "rotting", "spoiled", "spoilt", "moldy", "mouldy", "expired", "reheated",
    }
)  # fmt: skip
#: Shapes a food comes in whose word WordNet reads first as a tool, a machine
#: part or a fastener: a brie wheel is brie, an asparagus spear asparagus,
#: sausage links sausage, a goat cheese log goat cheese.
SHAPE_WORDS: Final = frozenset(
    {
        "wheel", "wheels", "spear", "spears", "ring", "rings", "ball", "balls", "log", "logs",
        "link", "links", "nugget", "nuggets", "medallion", "medallions", "round", "rounds",
        "segment", "segments", "tender", "tenders", "coin", "coins", "chunk", "chunks",
    }
)  # fmt: skip
#: Shapes that also name the tool cutting a dish, a baked good or dough to
#: them: a pizza wheel, a pastry wheel, a cake ring are the tool.
CUTTER_SHAPES: Final = frozenset({"wheel", "wheels", "ring", "rings"})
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
        "bar", "bars", "leaf", "leaves", "stalk", "stalks", "handful", "pinch", "jug", "jugs",
        "powder", "flakes", "flake", "granules", "pod", "pods",
        "fillet", "fillets", "breast", "breasts", "thigh", "thighs", "drumstick", "drumsticks",
        "wing", "wings", "loin", "chop", "chops", "rasher", "rashers", "strip", "strips",
        "florets", "floret", "kernels", "grains", "seeds", "half", "halves", "quarter",
        "quarters", "roll", "rolls", "sheet", "sheets",
        # Shapes a food is sold or cut in that WordNet reads first as a tool or a
        # machine part (a brie wheel, an asparagus spear, a mozzarella ball).
        *SHAPE_WORDS,
    }
)  # fmt: skip
#: Containers goods are sold in and used up from: a beer bottle, a soda can, a
#: milk carton or a tea bag is, in a kitchen, the goods it holds (even where
#: WordNet has the compound, a bottle for beer; a jam jar is jam), unless what
#: it holds is no provision (a water bottle, a lunch box), or, for a jar, what
#: a kitchen refills its own jars with (the classifier's KEPT_IN_JARS: a
#: spice jar, a cookie jar are the jar).
SOLD_IN_WORDS: Final = frozenset(
    {
        "bottle", "bottles", "can", "cans", "carton", "cartons", "tin", "tins", "packet",
        "packets", "pack", "packs", "pouch", "sachet", "tube", "bag", "bags", "sack", "box",
        "boxes", "jug", "jugs", "pod", "pods", "jar", "jars",
    }
)  # fmt: skip
#: Words saying a food was dried or ground to a powder: it keeps in the pantry
#: whatever the fresh food does (dried basil, onion powder, chili flakes).
DRIED_WORDS: Final = frozenset(
    {"dried", "dehydrated", "dry", "powdered", "powder", "flakes", "flake", "flaked", "granules"}
)
#: Words saying a food was ground: a ground spice or nut keeps in the pantry
#: (ground cloves, ground almonds); ground meat or fish still spoils.
GROUND_WORDS: Final = frozenset({"ground", "milled"})
#: Words saying a food was canned: it keeps unopened (canned tuna, a tin of tomatoes).
CANNED_WORDS: Final = frozenset({"canned", "tinned", "can", "cans", "tin", "tins"})
#: Words saying a food is kept frozen: it belongs in the cold whatever it is.
FROZEN_WORDS: Final = frozenset({"frozen"})
#: Words saying an item is electric: an electric kettle or skillet is an appliance.
ELECTRIC_WORDS: Final = frozenset({"electric", "electrical"})
#: Materials of things made to be thrown away after one use: a paper plate.
THROWAWAY_WORDS: Final = frozenset({"paper", "disposable"})
#: Words saying a food has gone off: it goes to the trash (rotten bananas, moldy bread).
SPOILED_WORDS: Final = frozenset(
    {"rotten", "rotting", "spoiled", "spoilt", "moldy", "mouldy", "expired"}
)
#: Words saying a consumable was used up: a used tea bag, used foil is thrown away
#: (a used plate or knife is only dirty: it is washed and put away).
SPENT_WORDS: Final = frozenset({"used", "spent"})
#: Words saying goods are gone from what they came in: an empty soda can is waste
#: (an empty jar or bowl is still a vessel).
EMPTY_WORDS: Final = frozenset({"empty", "emptied"})
#: Packaging made for one filling: empty, it is waste whatever it held.
SINGLE_USE_PACKAGING: Final = frozenset(
    {"can", "cans", "carton", "cartons", "packet", "packets", "pouch", "sachet", "wrapper",
     "wrappers", "tube", "pod", "pods"}
)  # fmt: skip
#: Words saying a thing is damaged past use: crumpled paper, a broken glass.
DAMAGED_WORDS: Final = frozenset({"crumpled", "torn", "ripped", "broken", "shattered"})
#: Words saying a food was cooked: cooked rice or leftover pasta spoils like a dish.
COOKED_WORDS: Final = frozenset({"cooked", "boiled", "steamed", "leftover", "reheated"})
#: Head nouns for the inedible part of a food left over: an apple core, a peach
#: pit, chicken bones (a taco shell, the food itself, is not waste).
WASTE_PARTS: Final = frozenset(
    {"peel", "peels", "peeling", "peelings", "rind", "rinds", "core", "cores", "shell",
     "shells", "pit", "pits", "stem", "stems", "husk", "husks", "cob", "cobs", "bone",
     "bones", "trimmings", "scraps"}
)  # fmt: skip
#: Head nouns for what a food came wrapped in: waste once the food is out.
WRAPPING_WORDS: Final = frozenset({"wrapper", "wrappers", "packaging"})
#: Head nouns for what closes a container: a bottle cap or a can lid is thrown
#: away once the goods are opened; a pot lid or a jar lid is kept with its vessel.
CLOSURE_WORDS: Final = frozenset(
    {"cap", "caps", "lid", "lids", "top", "tops", "cork", "corks", "seal", "seals"}
)
#: Packaging a closure is thrown away from: sealed once, opened, then emptied.
SEALED_PACKAGING: Final = SINGLE_USE_PACKAGING | {"bottle", "bottles"}
#: Modifiers saying a thing is fixed to the building: a ceiling fan, a pendant
#: light, a recessed light or a wall clock stays where it is.
MOUNTED_WORDS: Final = frozenset(
    {"ceiling", "wall", "pendant", "recessed", "overhead", "track", "mounted"}
)
#: A single serving sold in a cup is the food (a yogurt cup, a pudding cup).
SERVING_WORDS: Final = frozenset({"cup", "cups"})
#: Lasting materials: a metal straw is washed and kept, not thrown away.
REUSABLE_WORDS: Final = frozenset(
    {"reusable", "metal", "steel", "stainless", "glass", "silicone", "bamboo"}
)
#: Words for size; a medium bowl is a bowl.
SIZE_WORDS: Final = frozenset(
    {"small", "medium", "large", "big", "little", "mini", "tiny", "huge", "jumbo", "extra"}
)
#: Endings of agent nouns: a compound whose head is one (a melon baller, a cherry
#: pitter, a spice grinder) is the tool that works the food, never the food.
AGENT_ENDINGS: Final = ("er", "or")
#: Agent heads naming an appliance that makes its modifier (a bread maker).
MAKER_WORDS: Final = frozenset({"maker", "makers"})
#: What a hand tool does to food: a word WordNet lacks made of one and -er
#: (zester, huller, pitter, spiralizer) is that tool.
KITCHEN_ACTIONS: Final = frozenset(
    {
        "zest", "pit", "hull", "core", "stone", "peel", "slice", "dice", "chop", "mince",
        "grate", "shred", "spiral", "ball", "juice", "froth", "infuse", "whisk", "mash",
        "rice", "sift", "skim", "strain", "crush", "press", "grind", "crack", "shuck",
        "scoop", "baste", "separate", "tenderize", "julienne", "devein", "scale",
    }
)  # fmt: skip
#: What a plug-in appliance does: a word WordNet lacks made of one and -er/-or
#: (dehydrator, compactor, humidifier, vacuum sealer) is an appliance.
POWERED_ACTIONS: Final = frozenset(
    {"dehydrate", "compact", "humidify", "dehumidify", "seal", "circulate", "carbonate",
     "ionize"}
)  # fmt: skip
#: What a cleaning product does: a word WordNet lacks made of one and -er
#: (sanitizer, degreaser, descaler, deodorizer) is a household supply.
CLEANING_ACTIONS: Final = frozenset(
    {"sanitize", "sanitise", "disinfect", "degrease", "descale", "deodorize", "deodorise",
     "freshen", "clean", "cleanse", "polish", "bleach", "unclog", "scour"}
)  # fmt: skip
#: Heads of products that help a household task: an aid to an act (a rinse aid)
#: is a supply kept in a cabinet.
AID_WORDS: Final = frozenset({"aid", "aids"})


def agent_stems(word: str) -> list[str]:
    """What an -er noun may be made of: `zester` -> zest, `pitter` -> pit,
    `infuser` -> infuse, `spiralizer` -> spiral; [] for other words."""
    if len(word) < 5 or not word.endswith(AGENT_ENDINGS):
        return []
    base = word[:-2]
    stems = [base, word[:-1]]
    if len(base) > 2 and base[-1] == base[-2]:
        stems.append(base[:-1])
    if word.endswith("izer"):
        stems.append(word[:-4])
    if word.endswith("or"):  # dehydrator -> dehydrate
        stems.append(base + "e")
    if word.endswith("ifier"):  # humidifier -> humidify
        stems.append(word[:-5] + "ify")
    return stems


#: Glue words in "bag of sugar", dropped with the packaging word before them.
_OF_WORDS: Final = frozenset({"of"})

_CAMEL_WORD = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|[0-9]+")
_NOT_A_NAME = re.compile(r"[\s<>\"{}|^`\\]")


@dataclass(frozen=True)
class Candidate:
    """A name to try, and the rule that produced it."""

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
    """Resource-name spelling: first letter upper-case, words joined by underscores."""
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


#: Words after which a snake_case category name qualifies its head instead of
#: naming it: `saucepan_with_lid` is a saucepan, `kettle_non_electric` a kettle.
QUALIFIER_WORDS: Final = frozenset({"with", "without", "non", "for", "in", "on", "from"})
#: Regular English plural endings, WordNet's own morphology rules for nouns.
_NOUN_SUFFIXES: Final = (
    ("ses", "s"), ("xes", "x"), ("zes", "z"), ("ches", "ch"), ("shes", "sh"),
    ("men", "man"), ("ies", "y"), ("s", ""),
)  # fmt: skip


def lemmas(
    kind: str, exceptions: Mapping[str, tuple[str, ...]] | None = None
) -> tuple[Candidate, ...]:
    """WordNet lemmas worth trying for `kind`, most specific first, each with its rule.

    The `candidates` names, lower-cased (`Cider_vinegar` -> `cider_vinegar`),
    each followed by its words run together (`table_spoon` -> `tablespoon`)
    and its singular forms by WordNet's rules (`knives` -> `knife` from
    `exceptions`, `strawberries` -> `strawberry`). A snake_case name is cut
    before a qualifier first (`saucepan_with_lid` -> `saucepan`).
    """
    exceptions = exceptions or {}
    out: dict[str, Candidate] = {}

    def add(lemma: str, rule: str) -> None:
        if lemma and lemma not in out:
            out[lemma] = Candidate(lemma, rule)

    def add_forms(lemma: str, rule: str) -> None:
        add(lemma, rule)
        head, _, last = lemma.rpartition("_")
        prefix = f"{head}_" if head else ""
        for single in _noun_singulars(last, exceptions):
            add(prefix + single, f"{rule}; singular")
        if "_" in lemma:
            joined = lemma.replace("_", "")
            add(joined, f"{rule}; joined")
            for single in _noun_singulars(joined, exceptions):
                add(single, f"{rule}; joined; singular")

    words, _ = _split(kind.strip())
    cut = next((i for i, w in enumerate(words) if i > 0 and w in QUALIFIER_WORDS), None)
    if cut is not None:
        for cand in candidates("_".join(words[:cut])):
            add_forms(cand.name.lower(), f"cut at {words[cut]!r}; {cand.rule}")
    for cand in candidates(kind):
        add_forms(cand.name.lower(), cand.rule)
    # A name WordNet lacks the head of (a brand, a new gadget): its modifiers,
    # longest first, so the classifier can still read what it is made of or for.
    kept, stripped = _strip(words_of(kind))
    held_in = [w for w in stripped if w in PACKAGING_WORDS]
    if held_in:  # what holds it, when what it holds is no provision (a lunch box)
        add_forms(held_in[-1], CONTAINER_RULE)
    for i in range(len(kept) - 1, 0, -1):
        add_forms("_".join(kept[:i]), MODIFIER_RULE)
    # Some produce WordNet names as food only in the plural (brussels sprouts,
    # chives, collards); the singular is the plant.
    if kept and not kept[-1].endswith("s"):
        add("_".join([*kept[:-1], plural(kept[-1])]), PLURAL_RULE)
    return tuple(out.values())


def plural(word: str) -> str:
    """The regular English plural of a noun: `sprout` -> sprouts, `berry` -> berries."""
    if word.endswith(("s", "x", "z", "ch", "sh")):
        return word + "es"
    if len(word) > 1 and word.endswith("y") and word[-2] not in "aeiou":
        return word[:-1] + "ies"
    return word + "s"


def kept_words(kind: str) -> list[str]:
    """The words of a kind that name the thing: no state, size or packaging words."""
    return _strip(words_of(kind))[0]


def words_of(kind: str) -> list[str]:
    """The lower-case words of a kind, cut before a qualifier (`saucepan_with_lid`)."""
    words, _ = _split(kind.strip())
    cut = next((i for i, w in enumerate(words) if i > 0 and w in QUALIFIER_WORDS), None)
    return words[:cut] if cut is not None else words


#: The naming rule of a candidate taken from a compound's modifiers, tried
#: only when WordNet knows no head noun of the kind.
MODIFIER_RULE: Final = "head unknown; modifier"
#: The naming rule of a compound's packaging word, tried after what it holds.
CONTAINER_RULE: Final = "the container"
#: The naming rule of a name's plural, tried last (and for a plant's food).
PLURAL_RULE: Final = "plural"


def noun_singulars(word: str) -> list[str]:
    """Regular singulars of a noun (`pitters` -> `pitter`), without WordNet's exceptions."""
    return _noun_singulars(word, {})


def _noun_singulars(word: str, exceptions: Mapping[str, tuple[str, ...]]) -> list[str]:
    """Possible singulars of a noun, WordNet's exceptions first; none for short words."""
    forms = list(exceptions.get(word, ()))
    if len(word) > 3 and not word.endswith(("ss", "us", "is")):
        forms += [word[: -len(end)] + base for end, base in _NOUN_SUFFIXES if word.endswith(end)]
    return [f for f in dict.fromkeys(forms) if f and f != word]
