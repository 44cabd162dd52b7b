# A salad: bowl out, onion cut, knife away, onion into the bowl, the bowl
# into the fridge until dinner.
name: onion-salad
scene: default
steps:
  - fetch: {object: medium_bowl3, to: kitchen_counter}
  - cut:   {object: onion, with: cooking_knife}
  - put:   {object: cooking_knife, to: drawer}
  - move:  {object: onion, to: medium_bowl3}
  - move:  {object: medium_bowl3, to: fridge}
