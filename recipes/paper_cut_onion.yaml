# The paper's second scenario: cut the onion; abort once the knife is picked
# up, on the way to the onion.
name: paper-cut-onion
scene: default
steps: [{cut: {object: onion, with: cookingKnife}}]
abort: {in_step: 1, phase: carry}
