# A salad: the large bowl out, the onion into it and cut there, knife away, the
# bowl into the fridge until dinner (AbeSim's onion is too wide for its medium
# bowls, and its pieces fill the large one: they are cut where they are to stay).
name: onion-salad
scene: default
steps:
  - fetch: {object: largeBowl, to: kitchenCounter}
  - move:  {object: onion, to: largeBowl}
  - cut:   {object: onion, with: cookingKnife}
  - put:   {object: cookingKnife, to: kitchenCabinet}
  - move:  {object: largeBowl, to: fridge}
