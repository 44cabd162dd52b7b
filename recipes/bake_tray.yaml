# Warm the baking tray in the oven and bring it back to the counter.
name: bake-tray
scene: default
steps:
  - fetch: {object: baking_tray, to: kitchen_counter}
  - bake:  {object: baking_tray, seconds: 3}
  - fetch: {object: baking_tray, to: kitchen_counter}
  - wait:  {seconds: 1}
