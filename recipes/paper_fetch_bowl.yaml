# The paper's first scenario: fetch the bowl; abort while it is being carried.
name: paper-fetch-bowl
scene: default
steps: [{fetch: {object: mediumBowl3, to: kitchenCounter}}]
abort: {in_step: 1, phase: carry}
