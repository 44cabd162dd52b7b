"""py_trees behaviours of the kitchen executive: recipe steps as multi-tick
skills, the abort decorator, replanning, the cleanup built from a plan and
the final verification."""
