"""An item nothing could classify: the cleanup sets it down on a counter with
both hands empty, and the verdict never calls the kitchen safe while it is
there (a standing violation that names it, which no replan can mend)."""

from __future__ import annotations

import pytest
from test_planning_worlds import DEFAULT_TYPES, FLOOR, kitchen_world

from ontology_client import Classifier
from planning.cleanup import plan_cleanup
from planning.mapper import map_world
from planning.safety import apply_plan, unmet, violations
from world.state import WorldState

TYPES = {**DEFAULT_TYPES, "zorblax": "unknown"}


def test_the_classifier_types_an_unknown_kind_unknown_for_the_mapper() -> None:
    decided = Classifier().classify_items({"zorblax": ("Zorblax", None)})["zorblax"]
    assert (decided.type, decided.source) == ("unknown", "default")
    assert "zorblax" in decided.evidence


TIDY = {"apple": "fridge", "onion": "fridge"}


@pytest.mark.parametrize(
    "world",
    [
        kitchen_world(extra_items={"zorblax": None}, right="zorblax", at=TIDY),
        kitchen_world(extra_items={"zorblax": "drawer"}, at={**TIDY, "zorblax": FLOOR}),
    ],
    ids=["held", "on the floor"],
)
def test_an_unknown_item_is_set_down_on_a_counter_and_named_by_the_verdict(
    world: WorldState,
) -> None:
    problem = map_world(world, TYPES, ["zorblax"])
    assert ("safe-unknown", "zorblax") in problem.goal
    result = plan_cleanup(problem, deadline_s=20, use_val=True)
    assert result.solved, result.attempts
    final = apply_plan(problem, result.actions)
    assert ("at", "zorblax", "kitchen_counter") in final
    assert ("left-free",) in final and ("right-free",) in final
    assert unmet(problem, final) == []  # the plan did all a plan can do
    found = violations(problem, final)
    assert [v.message for v in found] == ["zorblax: could not classify; left kitchen_counter"]
    assert found[0].standing
    assert violations(problem, final)


def test_an_unknown_item_already_on_the_counter_needs_no_plan_but_is_not_safe() -> None:
    world = kitchen_world(extra_items={"zorblax": "kitchen_counter"}, at=TIDY)
    problem = map_world(world, TYPES, None)
    assert unmet(problem) == []
    assert [v.message for v in violations(problem)] == [
        "zorblax: could not classify; left kitchen_counter"
    ]


def test_an_unknown_item_in_the_fridge_is_moved_to_the_counter() -> None:
    world = kitchen_world(extra_items={"zorblax": "fridge"}, at=TIDY)
    problem = map_world(world, TYPES, ["zorblax"])
    assert [v.message for v in unmet(problem)] == [
        "zorblax: could not classify; not set down on a counter"
    ]
    result = plan_cleanup(problem, deadline_s=20)
    assert result.solved
    assert ("at", "zorblax", "kitchen_counter") in apply_plan(problem, result.actions)
