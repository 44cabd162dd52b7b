# A salad: the large bowl out, onion cut, knife away, onion into the bowl,
# the bowl into the fridge until dinner (AbeSim's onion is too wide for its
# medium bowls).
name: onion-salad
scene: default
steps:
  - fetch: {object: largeBowl, to: kitchenCounter}
  - cut:   {object: onion, with: cookingKnife}
  - put:   {object: cookingKnife, to: kitchenCabinet}
  - move:  {object: onion, to: largeBowl}
  - move:  {object: largeBowl, to: fridge}
