# The paper's first scenario: fetch the bowl; abort while it is being carried.
name: paper-fetch-bowl
scene: default
steps: [{fetch: {object: medium_bowl3, to: kitchen_counter}}]
abort: {in_step: 1, phase: carry}
