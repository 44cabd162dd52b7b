"""The compound rules a kitchen reads from a name's words, beyond WordNet's lemma."""

from __future__ import annotations

import pytest

from ontology_client import Classifier


@pytest.fixture(scope="module")
def classifier() -> Classifier:
    return Classifier()


@pytest.mark.parametrize(
    ("kind", "expected", "said"),
    [
        # A container goods are sold in is the goods, even where WordNet has the compound.
        ("beer_bottle", "nonperishable", "beer"),
        ("soda_can", "nonperishable", "soft_drink"),
        ("milk_carton", "perishable", "milk"),
        ("tea_bags", "nonperishable", "tea"),
        ("cereal_box", "nonperishable", "cereal"),
        # ... unless what it holds is no provision: then the container.
        ("water_bottle", "vessel", "bottle"),
        ("water_jug", "vessel", "jug"),
        ("lunch_box", "vessel", "box"),
        # Kept jars and kitchen containers stay containers.
        ("cookie_jar", "vessel", "jar"),
        ("storage_container", "vessel", "container"),
        # A tin named for a baked good is bakeware.
        ("pie_tin", "vessel", "bakeware"),
        ("tin_of_tomatoes", "nonperishable", "canned"),
        # The words of the name: dried, canned, frozen, electric, paper.
        ("dried_basil", "nonperishable", "dried"),
        ("onion_powder", "nonperishable", "dried"),
        ("chili_flakes", "nonperishable", "dried"),
        ("canned_tuna", "nonperishable", "canned"),
        ("frozen_bagels", "perishable", "frozen"),
        ("electric_kettle", "device", "electric"),
        ("kettle_non_electric", "vessel", "kettle"),
        ("paper_plate", "disposable", "paper"),
        ("sausage_roll", "perishable", "filled with sausage"),
        # What is left of a food or of goods is waste: wrappers, inedible parts,
        # and what was used up, emptied, damaged or has gone off.
        ("burger_wrapper", "disposable", "wrapper"),
        ("avocado_pit", "disposable", "its pit"),
        ("chicken_bones", "disposable", "its bones"),
        ("cheese_rind", "disposable", "its rind"),
        ("taco_shell", "nonperishable", "taco"),  # the shell is the food
        ("sugar_shell", "utensil", "spoon"),  # WordNet's compound: a spoon
        ("used_foil", "disposable", "used up"),
        ("used_plate", "vessel", "plate"),  # only dirty: washed and put away
        ("empty_milk_carton", "disposable", "emptied"),
        ("empty_jar", "vessel", "jar"),
        ("torn_bag", "disposable", "damaged"),
        ("dirty_plate", "vessel", "plate"),
        ("moldy_bread", "disposable", "gone off"),
        ("leftover_rice", "perishable", "cooked"),
        # A takeaway box is waste; a cup named for a food that spoils is the food.
        ("takeout_box", "disposable", "ready meal"),
        ("cereal_box", "nonperishable", "cereal"),
        ("pudding_cup", "perishable", "single serving"),
        ("espresso_cup", "vessel", "cup"),
        ("measuring_cup", "vessel", "measuring_cup"),
        # A roll or sheet of a paper good is the good; a lasting material is kept.
        ("toilet_paper_roll", "disposable", "toilet_tissue"),
        ("foil_roll", "utensil", "foil"),
        ("metal_straw", "utensil", "lasting"),
    ],
)
def test_compound_rules(classifier: Classifier, kind: str, expected: str, said: str) -> None:
    result = classifier.classify(kind)
    assert result.type == expected, result.evidence
    assert said in result.evidence, result.evidence


@pytest.mark.parametrize(
    ("kind", "synset"),
    [
        ("canister", "canister.n.02"),  # a container, not only some artifact (case shot)
        ("casserole", "casserole.n.02"),  # the vessel the dish is named after
        ("ramekin", "ramekin.n.02"),
    ],
)
def test_sense_choice_prefers_what_says_more(
    classifier: Classifier, kind: str, synset: str
) -> None:
    result = classifier.classify(kind)
    assert result.resource == f"wn:{synset}", result.evidence
    assert result.type == "vessel"


def test_a_modifier_is_read_only_when_no_head_is_known(classifier: Classifier) -> None:
    assert classifier.classify("PeeledRedOnion").rule == "stripped 'peeled'"
    result = classifier.classify("almond_zorblax")
    assert result.rule == "head unknown; modifier", result.evidence
    assert result.type == "nonperishable"


@pytest.mark.parametrize(
    ("kind", "expected", "said"),
    [
        # Furnishings, controls and the zones of a room are not items.
        ("rug", "not_an_item", "furnishing"),
        ("faucet", "not_an_item", "control"),
        ("wall_switch", "not_an_item", "control"),
        ("kitchen_island", "not_an_item", "zone"),
        ("kitchen_timer", "utensil", "timepiece"),  # a control only as a catch-all
        # Waste parts of foods WordNet knows, and household chemicals.
        ("eggshell", "disposable", "inedible part"),
        ("coffee_grounds", "disposable", "inedible part"),
        ("lemon_zest", "perishable", "lemon_zest"),  # grated for cooking
        ("bleach", "nonperishable", "household supply"),
    ],
)
def test_wordnet_classes_of_waste_and_fixtures(
    classifier: Classifier, kind: str, expected: str, said: str
) -> None:
    result = classifier.classify(kind)
    assert result.type == expected, result.evidence
    assert said in result.evidence, result.evidence


@pytest.mark.parametrize(
    ("kind", "expected", "said"),
    [
        # An agent noun is the tool or appliance, never the food its modifier names.
        ("melon_baller", "utensil", "tool that works it"),
        ("cherry_pitters", "utensil", "tool that works it"),
        ("trash_compactor", "device", "plug-in appliance"),  # not the trash, nor a hand tool
        ("spice_grinder", "utensil", "names the tool"),  # the mill, not the sandwich
        ("rice_steamer", "utensil", "names the tool"),  # the pot, not the clam
        ("bread_maker", "device", "appliance"),
        ("zester", "utensil", "hand tool"),
        ("rice_cracker", "nonperishable", "cracker"),  # a food named after a food
        ("almond_butter", "perishable", "butter"),
        ("ice_maker", "device", "ice_maker"),  # WordNet's compound first
        # An aid to an act is a household supply; so are polishes and removers.
        ("rinse_aid", "nonperishable", "household supply"),
        ("stain_remover", "nonperishable", "household supply"),
        # Building parts and heating fixtures are not items; a heater is an appliance.
        ("window_sill", "not_an_item", "part of the building"),
        ("range_hood", "not_an_item", "part of the building"),
        ("radiator", "not_an_item", "heating fixture"),
        ("space_heater", "device", "heater"),
        # Tableware: the saucer under a cup, not the satellite dish.
        ("saucer", "vessel", "flatware"),
        # Dry tea, breadcrumbs, a cereal crop's grain, a dish named for its staple.
        ("green_tea_bags", "nonperishable", "tea leaves"),
        ("panko_breadcrumbs", "nonperishable", "breadcrumbs"),
        ("spelt", "nonperishable", "grain"),
        ("couscous", "nonperishable", "pasta.n.02"),
        ("cooked_couscous", "perishable", "cooked"),
        ("lasagna", "perishable", "pasta.n.01"),  # one of WordNet's pasta dishes
        # Common foods WordNet 3.0 lacks (the override file's list).
        ("kefir", "perishable", "WordNet 3.0 has no kefir"),
        ("quinoa", "nonperishable", "WordNet 3.0 has no quinoa"),
        ("arugula", "perishable", "salad_green"),
    ],
)
def test_agent_nouns_building_parts_and_kitchen_senses(
    classifier: Classifier, kind: str, expected: str, said: str
) -> None:
    result = classifier.classify(kind)
    assert result.type == expected, result.evidence
    assert said in result.evidence, result.evidence


@pytest.mark.parametrize(
    ("kind", "expected", "said"),
    [
        # A food named with a shape WordNet reads as a tool is the food; a shape
        # after a dish, a baked good or dough is the tool that cuts it.
        ("cheese_wheel", "perishable", "cheese"),
        ("broccoli_spears", "perishable", "broccoli"),
        ("sausage_links", "perishable", "sausage"),
        ("goat_cheese_log", "perishable", "goat_cheese"),
        ("pineapple_rings", "perishable", "pineapple"),
        ("pizza_wheel", "utensil", "wheel.n.01"),
        ("cotton_ball", "utensil", "ball.n.01"),  # the shape, not the cotton plant
        # Dry seeds keep; a ground spice or nut keeps, ground meat spoils; a plant
        # named dried or ground is its herb or spice.
        ("cumin", "nonperishable", "edible_seed"),
        ("pumpkin_seeds", "nonperishable", "edible_seed"),
        ("ground_cloves", "nonperishable", "ground"),
        ("ground_turkey", "perishable", "poultry"),
        ("ground_almonds", "nonperishable", "almond.n.02"),  # not the chufa sedge
        ("dried_chamomile", "nonperishable", "the plant's herb or spice"),
        ("bay_leaves", "nonperishable", "sold and kept dried"),
        # Produce WordNet names as food only in the plural.
        ("chive", "perishable", "chive is the plant, chives its food"),
        ("juniper_berry", "nonperishable", "juniper_berries"),
        ("sweet_pea", "not_an_item", "plant"),  # a flower: no food of that name
        # -er nouns WordNet lacks: a plug-in appliance's or a cleaning product's work.
        ("dehumidifier", "device", "plug-in appliance"),
        ("vacuum_sealer", "device", "plug-in appliance"),
        ("degreaser", "nonperishable", "cleaning product"),
        ("surface_sanitizer", "nonperishable", "cleaning product"),
        ("air_freshener", "nonperishable", "household supply"),
        # Presses: the press, not the wardrobe; a press for a sandwich is a grill.
        ("tortilla_press", "utensil", "press.n.07"),
        ("sandwich_press", "device", "contact grill"),
        ("bathroom_scale", "device", "weighing scale"),
        # Building fittings, and what the name says is mounted on the building.
        ("power_outlet", "not_an_item", "wall_socket.n.01"),  # not the shop
        ("electric_socket", "not_an_item", "wired into the wall"),  # electric: still wired in
        ("heating_vent", "not_an_item", "vent"),
        ("crown_molding", "not_an_item", "molding"),
        ("carbon_monoxide_detector", "not_an_item", "mounted"),
        ("smoke_alarm", "not_an_item", "mounted"),
        ("venetian_blind", "not_an_item", "window blind"),
        ("recessed_light", "not_an_item", "mounted on the ceiling"),
        ("wall_clock", "not_an_item", "mounted on the ceiling or a wall"),
        ("wall_oven", "device", "oven"),  # an appliance stays an appliance
        ("grain_mill", "utensil", "mill.n.04"),  # the grinder, not the factory
        # Jars: a jar of goods is the goods; a jar a kitchen refills is the jar.
        ("jam_jar", "perishable", "jam"),
        ("herb_jar", "vessel", "jar"),
        ("empty_jam_jar", "vessel", "jar"),
        ("earthenware_jar", "vessel", "jar"),
        # Closures: of sold-in packaging, thrown away; of a kept vessel, kept.
        ("soda_bottle_cap", "disposable", "thrown away once it is opened"),
        ("can_lid", "disposable", "thrown away once it is opened"),
        ("jar_lid", "utensil", "lid.n.02"),
        ("wine_cork", "utensil", "stopper"),
    ],
)
def test_round_five_rules(classifier: Classifier, kind: str, expected: str, said: str) -> None:
    result = classifier.classify(kind)
    assert result.type == expected, result.evidence
    assert said in result.evidence, result.evidence


def test_a_plural_is_read_only_for_a_plants_food(classifier: Classifier) -> None:
    # `bones` is a percussion instrument in WordNet: never the reading of a bone.
    bone = classifier.classify("bone")
    assert bone.rule != "plural" and not (bone.resource or "").startswith("wn:bones"), bone
    assert classifier.classify("Zorblax").evidence == "no WordNet noun for zorblax"
