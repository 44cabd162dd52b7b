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
- `places`: fixture roles from kinds, capacities, cookware (facts for the placement rules).
- `check`: `check_plan(problem, actions) -> (ok, reason)` before a plan is executed;
  `plan_cost`.
- `cleanup`: `plan_cleanup(problem, deadline_s)`: the planner's fallback ladder.
- `explain`: one line per plan action, naming the rule it serves.
- `safe_stop`: the rule-based last rung, checked step by step against the domain.

Nothing here imports pybullet or py_trees, and nothing blocks on a global: every
call can run on a worker thread.
"""

from __future__ import annotations

from typing import Any

__all__ = ["check_plan", "plan_cost"]


def __getattr__(name: str) -> Any:
    """`check_plan` and `plan_cost`, imported when first asked for: importing one
    light module (`planning.worker`, at process start) must not load the domain
    parser and the evaluator first (0.3 s of run start, measured)."""
    if name in __all__:
        from planning import check

        return getattr(check, name)
    raise AttributeError(f"module 'planning' has no attribute {name!r}")
