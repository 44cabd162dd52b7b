# Put the onion where it keeps, check the oven, put the whisk back on its shelf.
name: tidy-up
scene: default
steps:
  - move:  {object: onion, to: fridge}
  - open:  {object: oven}
  - close: {object: oven}
  - pick:  {object: whisk}
  - put:   {object: whisk, to: kitchenCabinet}
