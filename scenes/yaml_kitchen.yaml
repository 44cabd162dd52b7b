# Our own YAML kitchen (the format of user kitchens): vessels and utensils put
# away in the cabinet and the drawer, a fridge, a counter, an oven, and an onion
# left on the counter.
name: yaml_kitchen
fixtures:
  - {name: kitchen_counter, kind: KitchenCounter}
  - {name: kitchen_cabinet, kind: KitchenCabinet, opens: true}
  - {name: drawer, kind: Drawer, opens: true}
  - {name: fridge, kind: Fridge, opens: true}
  - {name: oven, kind: Oven, opens: true, switchable: true}
items:
  - {name: medium_bowl1, kind: MediumBowl, at: kitchen_cabinet}
  - {name: medium_bowl2, kind: MediumBowl, at: kitchen_cabinet}
  - {name: medium_bowl3, kind: MediumBowl, at: kitchen_cabinet}
  - {name: baking_tray, kind: BakingTray, at: kitchen_cabinet, properties: {canBake: true}}
  - {name: sugar_bag, kind: SugarBag, at: kitchen_cabinet}
  - {name: cooking_knife, kind: CookingKnife, at: drawer, properties: {canCut: true}}
  - {name: whisk, kind: Whisk, at: drawer}
  - {name: butter, kind: Butter, at: fridge}
  - {name: apple, kind: Apple, at: medium_bowl2}
  - {name: onion, kind: Onion, at: kitchen_counter}
robot: {at: kitchen_counter}
