# Warm the baking tray in the oven and bring it back to the counter.
name: bake-tray
scene: default
steps:
  - fetch: {object: bakingTray, to: kitchenCounter}
  - bake:  {object: bakingTray, seconds: 3}
  - fetch: {object: bakingTray, to: kitchenCounter}
  - wait:  {seconds: 1}
