"""Planning side of the executive: world state to PDDL, Fast Downward, safety.

One job per module:

- `domain`: where the kitchen domain lives, its parsed form, goal predicates per type.
- `problem`: the `MappedProblem` value (PDDL text plus its facts) and its rendering.
- `mapper`: a `WorldState` snapshot to a `MappedProblem` for a cleanup scope.
- `plan`: `PlanAction` and plan-file text (what Fast Downward writes and VAL reads).
- `fast_downward`: the planner adapter (subprocess, hard deadline, result enum).
- `evaluator`: the domain's own derived predicates and actions, evaluated in Python.
- `safety`: which goal atoms a state violates, in words; plan simulation.
- `val`: VAL's `Validate`, an independent plan checker.
- `errors`: the package's exceptions (`PlanningError` and below).

Nothing here imports pybullet or py_trees, and nothing blocks on a global: every
call can run on a worker thread.
"""
