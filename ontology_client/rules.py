"""From WordNet classes to the kitchen domain's types: the rule table and the sense choice.

A kind's type is the rule nearest to its synset up the hypernym graph:
`saucepan.n.01 > pan.n.01` meets the `pan.n.01` rule (vessel) before
`cooking_utensil.n.01` (utensil), so a saucepan is a vessel. Ties at one
distance go to the rule listed first. The table names mid-level classes on
purpose: WordNet's leaves are too many to list and its top classes too broad
to say where a thing belongs.

The sense choice prefers what a kitchen meets: among a lemma's senses,
artifacts and foods first, then substances and natural objects, then
plants, each tier in WordNet's order (most frequent first); senses of other
files (people, places, acts) are never chosen. So `masher` is the utensil,
not the womanizer, `tabasco` the sauce, not the Mexican state, `pepper` the
seasoning, not the vine. The first sense in that order that a specific rule
types decides; a sense typed only by a catch-all class (any device, any
food) is taken when no sense meets a specific one, so `plate` is the dish,
not baseball's home plate (equipment), and `scale` the weighing instrument;
a sense typed only as some portable artifact comes after both, so
`canister` is the container, not the case shot. A word that names both a
vessel and a dish cooked in it (`casserole`, `ramekin`) is the vessel: the
dish is named after the vessel, and a kitchen's inventory holds the vessel.
Likewise a word naming a dish and the dry staple it is cooked from
(`couscous`) is the staple, unless WordNet files it among its pasta dishes
(`lasagna`): a kitchen stocks the packet, and a cooked one is named so.

`data/overrides.toml` holds what WordNet gets wrong for a kitchen, each with
why: classes it files wrongly (a rule before the table's, so the class's
hyponyms follow) and words it does not know or reads in the wrong sense (a
type, or the synset to read the word as, consulted before WordNet).
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources as importlib_resources
from pathlib import Path
from typing import Final

from ontology_client.vocabulary import KIND_TYPES, KindType
from ontology_client.wordnet import Synset


@dataclass(frozen=True, slots=True)
class Rule:
    synset: str  # a WordNet synset name, "kitchen_utensil.n.01"
    type: KindType
    why: str
    general: bool = False  # a catch-all class: a sense typed only so is chosen last
    broadest: bool = False  # the broadest catch-all: says least, so chosen after `general`


def _rules(kind: KindType, why: str, *synsets: str) -> list[Rule]:
    return [Rule(s, kind, why) for s in synsets]


def _general(kind: KindType, why: str, *synsets: str) -> list[Rule]:
    return [Rule(s, kind, why, general=True) for s in synsets]


def _broadest(kind: KindType, why: str, *synsets: str) -> list[Rule]:
    return [Rule(s, kind, why, general=True, broadest=True) for s in synsets]


#: The rule table, most specific groups first (the order breaks ties only).
RULES: Final[tuple[Rule, ...]] = tuple(
    [
        # Sauces, dips, dressings and condiments want the fridge once opened;
        # those kept by vinegar, salt or heat (hot sauces, soy and Worcester
        # sauce, steak sauce, mustard, vinegar) keep in the pantry.
        *_rules("nonperishable", "keeps at room temperature", "hot_sauce.n.01",
                "soy_sauce.n.01", "worcester_sauce.n.01", "steak_sauce.n.01",
                "mustard.n.02", "vinegar.n.01"),
        *_rules("perishable", "spoils once opened", "sauce.n.01", "dip.n.04",
                "dressing.n.01", "catsup.n.01", "spread.n.05", "relish.n.02",
                "condiment.n.01"),
        # Fresh produce, dairy, eggs, meat and fish, dishes and doughs spoil
        # (zest is the peel grated for cooking: a food, not a peel thrown away).
        *_rules("perishable", "fresh food, spoils outside the fridge",
                "produce.n.01", "edible_fruit.n.01", "vegetable.n.01", "herb.n.02",
                "garlic.n.02", "fruit_juice.n.01", "fruit_drink.n.01",
                "pea.n.01", "fresh_bean.n.01",
                "dairy_product.n.01", "egg.n.02", "meat.n.01", "fish.n.02",
                "seafood.n.01", "poultry.n.02", "dish.n.02", "dough.n.01",
                "juice.n.01", "butter.n.01", "cream.n.02", "frozen_dessert.n.01",
                "bean_curd.n.01", "batter.n.02", "pie.n.01", "custard.n.01",
                "lemon_zest.n.01", "orange_zest.n.01"),
        # Dried, preserved and pantry goods keep at room temperature (peas and
        # fresh beans above are the legumes sold fresh or frozen; packaged
        # chips are the snack foods that keep, unlike sandwiches).
        *_rules("nonperishable", "a pantry good, keeps at room temperature",
                "chip.n.04", "corn_chip.n.01", "starch.n.01",
                "dried_fruit.n.01", "raisin.n.01", "edible_nut.n.01", "nut.n.01",
                "legume.n.03", "grain.n.02", "cereal.n.03", "flour.n.01", "meal.n.03",
                "pasta.n.02", "baked_goods.n.01", "bread.n.01", "cracker.n.01",
                "cookie.n.01", "candy.n.01", "chocolate.n.02", "sweetening.n.01",
                "syrup.n.01", "honey.n.01", "spice.n.02", "flavorer.n.01",
                "salt.n.02", "leaven.n.01",
                "vegetable_oil.n.01", "cooking_oil.n.01", "beverage.n.01",
                "drinking_water.n.01", "water.n.06", "coffee.n.01", "tea.n.01",
                "mix.n.01", "peanut_butter.n.01", "oatmeal.n.01", "coconut.n.01"),
        # Dry tea leaves (loose or in bags) keep like coffee; WordNet files tea
        # leaves beside the fresh herbs. Breadcrumbs are dry; WordNet files a
        # crumb as a small quantity, not a food class.
        *_rules("nonperishable", "dry tea leaves keep in the pantry", "tea.n.05"),
        *_rules("nonperishable", "dry breadcrumbs keep in the pantry", "breadcrumb.n.01"),
        # Edible seeds (cumin, sunflower and pumpkin seeds) are sold dry; WordNet
        # files them as plant parts, beside the fresh fruit, not as a food class.
        *_rules("nonperishable", "dry seeds keep in the pantry", "edible_seed.n.01"),
        # A cereal grass met in a kitchen (spelt) is its grain, not a plant.
        *_rules("nonperishable", "a cereal crop in a kitchen is its dry grain", "cereal.n.01"),
        # Any other food: the fridge, where a food WordNet cannot place cannot spoil.
        *_general("perishable", "a food; the fridge is safe for any food", "food.n.02",
                  "food.n.01", "foodstuff.n.02", "nutriment.n.01"),
        # Household chemicals and supplies go to the cabinet with pantry goods.
        *_rules("nonperishable", "a household supply, kept in a cabinet",
                "cleansing_agent.n.01", "detergent.n.01", "soap.n.01", "wax.n.01",
                "bleaching_agent.n.01", "disinfectant.n.01", "polish.n.03", "softener.n.01",
                "remover.n.01"),
        *_rules("nonperishable", "an air freshener or insect repellent is a household "
                "supply, kept in a cabinet", "freshener.n.01", "repellent.n.02"),
        # Waste and things made to be thrown away.
        *_rules("disposable", "waste, or made to be thrown away", "garbage.n.01",
                "waste.n.01", "paper_towel.n.01", "bin_liner.n.01", "tissue.n.02"),
        # The inedible covering of a food, and what is left once it was used:
        # peels and rinds, egg and nut shells, husks, coffee grounds.
        *_rules("disposable", "the inedible part of a food, thrown away", "rind.n.01",
                "shell.n.05", "shell.n.06", "husk.n.02", "dregs.n.01"),
        # What keeps food cold is a fridge, whatever WordNet files it under.
        *_rules("fridge", "keeps food cold", "refrigerator.n.01"),
        # Appliances must end switched off (a device; see the classifier for movable ones).
        *_rules("device", "an appliance, switched off where it stands",
                "home_appliance.n.01", "kitchen_appliance.n.01", "white_goods.n.01",
                "coffee_maker.n.01", "espresso_maker.n.01", "blender.n.01",
                "food_processor.n.01", "toaster.n.02", "stove.n.01", "stove.n.02",
                "electric_mixer.n.01", "dishwasher.n.01", "microwave.n.02", "oven.n.01"),
        # Heating: a radiator, convector or water heater is plumbed or fixed to
        # the wall (structure); any other heater is an appliance (a space heater).
        *_rules("not_an_item", "a heating fixture, fixed to the wall or plumbed in",
                "radiator.n.02", "convector.n.01", "water_heater.n.01"),
        *_rules("device", "a heater is an appliance, switched off where it stands",
                "heater.n.01"),
        # A kitchen or bathroom scale is electronic; WordNet files it with the
        # measuring instruments, beside the rulers and thermometers.
        *_rules("device", "a weighing scale is an electronic appliance, switched off where "
                "it stands", "scale.n.07"),
        *_general("device", "a machine, switched off where it stands", "machine.n.01"),
        # Things that hold things: put away with what they contain.
        *_rules("vessel", "holds things", "pan.n.01", "pot.n.01", "pot.n.04", "dish.n.01",
                "crockery.n.01", "bowl.n.01", "bowl.n.03", "plate.n.04", "platter.n.01",
                "tray.n.01", "cup.n.01", "mug.n.04", "glass.n.02", "drinking_vessel.n.01",
                "bottle.n.01", "jar.n.01", "jug.n.01", "pitcher.n.02", "carafe.n.01",
                "teapot.n.01", "vase.n.01", "bucket.n.01", "colander.n.01",
                "cookie_sheet.n.01", "casserole.n.02", "vessel.n.03", "box.n.01",
                "can.n.01", "bag.n.01",
                "measuring_cup.n.01", "shaker.n.03", "flatware.n.01"),
        *_general("vessel", "holds things", "container.n.01"),
        # Tools and gadgets: put away in a drawer or cabinet.
        *_rules("utensil", "a tool, put away in a drawer", "kitchen_utensil.n.01",
                "cooking_utensil.n.01", "cutlery.n.02", "cutter.n.06", "knife.n.01",
                "spoon.n.01", "fork.n.01", "chopstick.n.01", "utensil.n.01",
                "implement.n.01", "tool.n.01", "board.n.03", "chopping_board.n.01",
                "rack.n.05", "strainer.n.01", "sieve.n.01", "grater.n.01",
                "opener.n.03", "lid.n.02", "top.n.09", "paper.n.01", "foil.n.01",
                "wrapping.n.01", "mill.n.04"),
        # A stopper (a cork, a sink plug): WordNet files it as an obstruction,
        # beside the barriers of a building.
        *_rules("utensil", "a stopper, put away with what it closes", "plug.n.01"),
        *_general("utensil", "a gadget, put away in a drawer", "device.n.01",
                  "equipment.n.01"),
        # Kitchen linen, mats and mitts go to a drawer too.
        *_rules("utensil", "kitchen linen, put away in a drawer", "table_linen.n.01",
                "towel.n.01", "napkin.n.01", "mat.n.01", "place_mat.n.01", "mitten.n.01",
                "potholder.n.01", "sponge.n.01"),
        *_general("utensil", "cloth, put away in a drawer", "fabric.n.01"),
        # Not items: what the robot never carries.
        *_rules("not_an_item", "furniture, fixtures and structure stay where they are",
                "furniture.n.01", "plumbing_fixture.n.01", "fixture.n.01",
                "structure.n.01", "surface.n.01", "countertop.n.01", "door.n.01",
                "building.n.01", "room.n.01"),
        # Parts of the building WordNet files as devices or coverings: structural
        # members (a sill, a beam, a post) and the exhaust hood over a range.
        *_rules("not_an_item", "a part of the building stays where it is",
                "structural_member.n.01", "hood.n.06"),
        # Fittings of the building WordNet files as parts, openings, devices or
        # coverings: electric outlets and sockets, vents and ducts, moldings
        # (baseboards), detectors and alarms, window blinds and shutters.
        *_rules("not_an_item", "an electric outlet or socket is wired into the wall",
                "wall_socket.n.01", "socket.n.03", "outlet_box.n.01"),
        *_rules("not_an_item", "a vent or duct is part of the building", "hole.n.02",
                "duct.n.03"),
        *_rules("not_an_item", "a molding (a baseboard, a cornice) is trim fixed to the wall",
                "molding.n.02"),
        *_rules("not_an_item", "a detector or alarm is mounted on the ceiling or a wall",
                "detector.n.01", "alarm.n.02"),
        *_rules("not_an_item", "a window blind or shutter is fixed to the window",
                "blind.n.02", "blind.n.03"),
        *_rules("not_an_item", "furnishings (curtains, rugs) stay where they are",
                "furnishing.n.02"),
        *_rules("not_an_item", "a zone of a room (a kitchen island) is part of the room",
                "zone.n.01"),
        # A control (a switch, a tap, a thermostat) is part of what it controls;
        # a catch-all, so a kitchen timer is the timepiece, not the regulator.
        *_general("not_an_item", "a control (a switch, a tap, a thermostat) stays on what "
                  "it controls", "control.n.09"),
        *_rules("not_an_item", "a living plant stays where it is", "plant.n.02",
                "pot_plant.n.01", "houseplant.n.01"),
        *_rules("not_an_item", "a robot is not an item", "automaton.n.02"),
        # A shop, an office or a factory is no thing a kitchen holds: a word's
        # other senses say what it is (an outlet is the wall socket, a mill the
        # grinder), so these are the broadest catch-all.
        *_broadest("not_an_item", "a place of business or a factory stays where it is",
                   "establishment.n.04", "building_complex.n.01"),
        # The broad class of portable artifacts last: put away like a tool.
        *_broadest("utensil", "a portable artifact, put away like a tool",
                   "instrumentality.n.03", "commodity.n.01"),
    ]
)  # fmt: skip


@cache
def rule_table() -> tuple[Rule, ...]:
    """The override file's class rules (first: they correct WordNet), then RULES."""
    return (*class_overrides(), *RULES)


@cache
def _ranks() -> Mapping[str, int]:
    table = rule_table()
    return {rule.synset: i for i, rule in reversed(list(enumerate(table)))}


#: Lexicographer files by preference tier (lower first); others are never chosen.
SENSE_TIERS: Final[Mapping[str, int]] = {
    "noun.artifact": 0,
    "noun.food": 0,
    "noun.substance": 1,
    "noun.object": 1,
    "noun.plant": 2,
}


@dataclass(frozen=True, slots=True)
class Typing:
    """What decided a sense's type: the rule and the chain up to its class."""

    rule: Rule
    chain: tuple[str, ...]  # synset names from the sense to the rule's class

    @property
    def evidence(self) -> str:
        return " > ".join(self.chain) + f" ({self.rule.why})"


def type_of(synset: Synset, ancestry: Mapping[str, Synset]) -> Typing | None:
    """The nearest rule above `synset` (breadth first), or None if no rule applies."""
    ranks, table = _ranks(), rule_table()
    layer: list[tuple[str, tuple[str, ...]]] = [(synset.id, (synset.name,))]
    seen = {synset.id}
    while layer:
        hits = [
            (ranks[ancestry[sid].name], chain)
            for sid, chain in layer
            if sid in ancestry and ancestry[sid].name in ranks
        ]
        if hits:
            rank, chain = min(hits)
            return Typing(table[rank], chain)
        following: list[tuple[str, tuple[str, ...]]] = []
        for sid, chain in layer:
            node = ancestry.get(sid)
            for hyper in sorted(node.hypernyms or ()) if node else ():  # any source's order
                if hyper not in seen and hyper in ancestry:
                    seen.add(hyper)
                    following.append((hyper, (*chain, ancestry[hyper].name)))
        layer = following
    return None


@dataclass(frozen=True, slots=True)
class SenseChoice:
    synset: Synset
    typing: Typing
    position: int  # 1-based sense number of the lemma
    count: int
    passed: tuple[Synset, ...]  # senses before it in WordNet's order, not chosen

    @property
    def note(self) -> str:
        """`sense 2 of 2; not wolf.n.04 (noun.person)`, or "" for an only sense."""
        if self.count == 1:
            return ""
        text = f"sense {self.position} of {self.count}"
        if self.passed:
            shown = ", ".join(f"{s.name} ({s.lexname})" for s in self.passed[:3])
            text += f"; not {shown}" + (", ..." if len(self.passed) > 3 else "")
        return text


def choose_sense(senses: Sequence[Synset], ancestry: Mapping[str, Synset]) -> SenseChoice | None:
    """The kitchen's sense of a lemma (see the module doc), or None if no sense is typed."""
    order = sorted(
        (i for i, s in enumerate(senses) if s.lexname in SENSE_TIERS and s.shipped),
        key=lambda i: (SENSE_TIERS[senses[i].lexname], i),
    )
    typed = [(i, t) for i in order if (t := type_of(senses[i], ancestry)) is not None]
    typed.sort(key=lambda it: _generality(it[1].rule))  # stable: tiers kept
    if typed and PREPARED_DISH in typed[0][1].chain:
        # A dish named after the vessel it is cooked or served in (casserole,
        # ramekin): the kitchen's object is the vessel.
        typed.sort(key=lambda it: it[1].rule.type != "vessel" or _generality(it[1].rule) > 0)
    if typed and PREPARED_DISH in typed[0][1].chain and PASTA_DISH not in typed[0][1].chain:
        # A dish named after the dry staple it is cooked from (couscous): the
        # kitchen's stock is the packet; a cooked one is named so
        # (`cooked_couscous` spoils). Not one WordNet files among its pasta
        # dishes (lasagna, cannelloni): that word is the baked or sauced dish.
        typed.sort(key=lambda it: not DRY_STAPLES.intersection(it[1].chain))
    for i, typing in typed:
        return SenseChoice(senses[i], typing, i + 1, len(senses), tuple(senses[:i]))
    return None


#: WordNet's class of prepared dishes, the food sense of words that also name a vessel.
PREPARED_DISH: Final = "dish.n.02"
PASTA_DISH: Final = "pasta.n.01"
#: Dry staples a dish may be named after: pasta, grain, cereal, flour, dried legumes.
DRY_STAPLES: Final = frozenset(
    {"pasta.n.02", "grain.n.02", "cereal.n.03", "flour.n.01", "legume.n.03"}
)


def _generality(rule: Rule) -> int:
    """0 for a specific class, 1 for a catch-all, 2 for the broadest catch-all: a
    canister typed as any container beats its sense typed only as any artifact."""
    return 2 if rule.broadest else 1 if rule.general else 0


@dataclass(frozen=True, slots=True)
class Override:
    """A word WordNet gets wrong for a kitchen: a type, or the synset to read it as."""

    word: str
    why: str
    type: KindType | None = None
    synset: str | None = None


def overrides_path() -> Path:
    return Path(str(importlib_resources.files("ontology_client") / "data" / "overrides.toml"))


@cache
def class_overrides(path: Path | None = None) -> tuple[Rule, ...]:
    """The override file's `[synsets."x.n.01"]` rules: WordNet classes it files wrongly
    for a kitchen (their hyponyms follow: a soup ladle is a ladle)."""
    path = path or overrides_path()
    document = tomllib.loads(path.read_text(encoding="utf-8"))
    out: list[Rule] = []
    for name, entry in document.get("synsets", {}).items():
        kind, why = entry.get("type"), entry.get("why")
        if not why or kind not in KIND_TYPES:
            raise ValueError(
                f'{path}: [synsets."{name}"] needs `why` and a `type` (one of '
                f"{', '.join(KIND_TYPES)})"
            )
        out.append(Rule(name, kind, f"override: {why}"))
    return tuple(out)


@cache
def overrides(path: Path | None = None) -> Mapping[str, Override]:
    """The override file's words (WordNet lemma spelling: lower case, underscores)."""
    path = path or overrides_path()
    document = tomllib.loads(path.read_text(encoding="utf-8"))
    out: dict[str, Override] = {}
    for word, entry in document.get("words", {}).items():
        kind, synset, why = entry.get("type"), entry.get("synset"), entry.get("why")
        if not why or (kind is None) == (synset is None) or (kind and kind not in KIND_TYPES):
            raise ValueError(
                f"{path}: [words.{word}] needs `why` and exactly one of `type` "
                f"(one of {', '.join(KIND_TYPES)}) or `synset`"
            )
        out[word] = Override(word, why, kind, synset)
    return out
