"""Tree assembly, kept apart from main() so any recipe's tree can be built
and drawn without a simulation.

    kitchen executive                (Sequence, no memory: ticks all three)
    ├── script: abort ...            (only with a scripted trigger)
    ├── abort requests               drains the queue onto the blackboard
    ├── stop watch                   confirms a stop once the robot is at rest
    └── task, or clean up            (Selector, no memory)
        ├── abort handler            preempts the recipe when an abort lands
        │   └── recipe NAME          (Sequence with memory: one child per step)
        └── cleanup                  restarts on a nested abort, stops on a drop
            └── clean up, or the last resort  (Selector with memory)
                ├── retry            (replan from what is seen, bounded)
                │   └── wait until stopped, replan, execute, verify
                └── last resort      (when every attempt failed: the safe stop
                    from where things are, then the verdict)
"""

from __future__ import annotations

from typing import Any

import py_trees

from behaviours.abort import (
    AbortHandler,
    DrainAbortRequests,
    RestartOnNestedAbort,
    ScriptedAbort,
    WaitUntilStopped,
    WatchStops,
)
from behaviours.cleanup import retract_from_storage
from behaviours.replan import Replan
from behaviours.steps import build_step
from behaviours.verify import Verify
from executive.inputs.recipe import Recipe


def build_tree(recipe: Recipe, inbox: Any, max_cleanup_attempts: int = 3
               ) -> py_trees.behaviour.Behaviour:
    task = py_trees.composites.Sequence(
        name=f"recipe {recipe.name}", memory=True,
        children=[build_step(step) for step in recipe.steps])
    execute = py_trees.composites.Sequence(name="execute cleanup", memory=True, children=[])
    attempt = py_trees.composites.Sequence(
        name="replan, execute, verify", memory=True,
        children=[WaitUntilStopped(), retract_from_storage(), Replan(execute), execute, Verify()])
    retry = py_trees.decorators.Retry(name="cleanup", child=attempt,
                                      num_failures=max_cleanup_attempts)
    # An attempt fails when a motion fails or a mendable violation is left; when all
    # have, the robot must still not stand there holding things with doors open.
    final = py_trees.composites.Sequence(name="execute last resort", memory=True, children=[])
    last = py_trees.composites.Sequence(
        name="last resort", memory=True,
        children=[WaitUntilStopped(), retract_from_storage(), Replan(final, last_resort=True),
                  final, Verify()])
    cleanup = RestartOnNestedAbort(py_trees.composites.Selector(
        name="clean up, or the last resort", memory=True, children=[retry, last]))
    choose = py_trees.composites.Selector(
        name="task, or clean up", memory=False, children=[AbortHandler(task), cleanup])
    top: list[py_trees.behaviour.Behaviour] = [ScriptedAbort(t, inbox) for t in recipe.triggers]
    top += [DrainAbortRequests(), WatchStops(), choose]
    return py_trees.composites.Sequence(name="kitchen executive", memory=False, children=top)
