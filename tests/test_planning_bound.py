"""The lower bound on a cleanup's cost (planning.bound): never above the optimum,
and an anytime search holding a plan that meets it stops at once."""

from __future__ import annotations

import pytest

from benchmarks.generated_scenes import generated_scene
from benchmarks.plan_quality import optimal
from planning import fast_downward
from planning.bound import lower_bound
from planning.domain import DOMAIN_PATH
from planning.mapper import map_world
from planning.safety import unmet


def _problem(n: int, seed: int):
    """benchmarks/plan_quality.py's kitchen `gen-{seed}` (seed = 100 n + k)."""
    k = seed % 100
    scene = generated_scene(n, seed=seed, held=k % 3, open_doors=0.3, oven_on=k == 2,
                            fridge_capacity=2 if k == 1 else None)
    return map_world(scene.world, scene.types, scene.scope)


def _bound(problem) -> int:
    return lower_bound(problem, {v.atom[1] for v in unmet(problem) if len(v.atom) > 1})


@pytest.mark.parametrize(("n", "seed"), [(1, 100), (1, 101), (1, 102), (2, 202), (3, 301)])
def test_the_bound_is_never_above_the_optimal_cost(n, seed):
    problem = _problem(n, seed)
    _, best, _ = optimal(problem, 60)
    assert best is not None
    assert 0 < _bound(problem) <= best


@pytest.mark.parametrize("use_worker", [True, False])
def test_an_anytime_search_stops_at_a_plan_that_meets_the_bound(use_worker):
    problem = _problem(1, 101)  # one item, the robot beside it: the first plan is optimal
    bound = _bound(problem)
    result = fast_downward.plan(DOMAIN_PATH, problem.text, 60, alias="seq-sat-lama-2011",
                                improve_s=30.0, use_worker=use_worker, bound=bound)
    assert result.solved and result.cost == bound
    assert result.stopped == "bound"
