"""The kitchen domain file and the paper's two reference problems, checked with
the three independent readers: the `pddl` library, Fast Downward and VAL."""

from __future__ import annotations

import re
from pathlib import Path

import pddl
import pytest
from pddl.parser.domain import DomainParser

from planning.domain import DOMAIN_PATH, GOAL_PREDICATES, PROBLEMS_DIR, load_domain
from planning.errors import PlanExecutionError
from planning.fast_downward import PlanAction, PlanStatus, plan
from planning.problem import problem_from_pddl
from planning.safety import apply_plan, violations
from planning.val import validate

REPO = Path(__file__).resolve().parent.parent
REFERENCE_PROBLEMS = sorted(PROBLEMS_DIR.glob("*.pddl"))


def test_import_pddl_is_the_library_not_the_data_folder():
    assert hasattr(pddl, "parse_domain")
    assert pddl.__file__ is not None
    assert not Path(pddl.__file__).resolve().is_relative_to(REPO / "pddl")
    assert not (REPO / "pddl" / "__init__.py").exists()


def test_domain_parses_with_the_library():
    domain = pddl.parse_domain(DOMAIN_PATH)
    assert domain.name == "kitchen"
    assert {str(a.name) for a in domain.actions} == {
        "open",
        "close",
        "turn-off",
        "move",
        "put-left",
        "put-right",
    }


def test_type_hierarchy_is_the_papers_plus_floor():
    assert load_domain().types == {
        "locatable": None,
        "container": "locatable",
        "utensil": "locatable",
        "food": "locatable",
        "disposable": "locatable",
        "vessel": "container",
        "storage": "container",
        "trash_can": "container",
        "floor": "container",
        "clopenable": "storage",
        "notclopenablestorage": "storage",
        "device": "clopenable",
        "fridge": "clopenable",
        "clopenablestorage": "clopenable",
        "perishable": "food",
        "nonperishable": "food",
    }


def test_domain_round_trips_through_the_library_formatter():
    domain = load_domain()
    assert DomainParser()(str(domain)) == domain


@pytest.mark.parametrize(
    "requirement",
    [":typing", ":disjunctive-preconditions", ":equality", ":existential-preconditions"],
)
def test_each_strict_requirement_is_needed(requirement):
    text = DOMAIN_PATH.read_text()
    block = re.search(r"\(:requirements[^)]*\)", text)
    assert block is not None and requirement in block.group(0).split()
    stripped_block = re.sub(rf"{re.escape(requirement)}(?=[\s)])", "", block.group(0))
    stripped = text.replace(block.group(0), stripped_block)
    with pytest.raises(Exception, match="Missing PDDL requirement"):
        DomainParser()(stripped)
    DomainParser()(text)


def test_goal_predicates_are_derived_predicates_of_the_right_type():
    derived = {str(dp.predicate.name): dp.predicate for dp in load_domain().derived_predicates}
    for typ, name in GOAL_PREDICATES.items():
        assert name in derived, name
        (term,) = derived[name].terms
        assert set(map(str, term.type_tags)) == {typ}
    assert "hands-empty" in derived
    assert "transitive-at" in derived and "robot-can-grasp" in derived


@pytest.mark.parametrize("path", REFERENCE_PROBLEMS, ids=lambda p: p.stem)
def test_reference_problem_parses_and_fits_the_domain(path):
    problem = pddl.parse_problem(path)
    problem.domain = load_domain()  # runs the library's type checks against the domain
    assert problem.domain_name == "kitchen"


@pytest.fixture(scope="module")
def reference_plans():
    """Each reference problem solved once with lama-first."""
    out = {}
    for path in REFERENCE_PROBLEMS:
        mapped = problem_from_pddl(path.read_text())
        result = plan(DOMAIN_PATH, mapped.text, timeout_s=30)
        out[path.stem] = (mapped, result)
    return out


@pytest.mark.parametrize("name", [p.stem for p in REFERENCE_PROBLEMS])
def test_reference_problem_solves_and_val_accepts(reference_plans, name):
    mapped, result = reference_plans[name]
    assert result.status is PlanStatus.SOLVED, result.stdout_tail
    assert violations(mapped), "the reference state should need a cleanup"
    check = validate(DOMAIN_PATH, mapped.text, result.actions)
    assert check.ok, check.output
    assert violations(mapped, apply_plan(mapped, result.actions)) == []


def test_fetch_bowl_plan_is_a_single_put_of_the_bowl(reference_plans):
    mapped, result = reference_plans["paper_fetch_bowl"]
    (action,) = result.actions
    assert action.name == "put-right"
    assert action.args[0] == "medium_bowl3"
    assert mapped.objects[action.args[1]] in {"notclopenablestorage", "clopenablestorage"}
    assert result.cost == 1


def test_cut_onion_plan_stores_knife_and_fridges_onion(reference_plans):
    mapped, result = reference_plans["paper_cut_onion"]
    steps = [str(a) for a in result.actions]
    (put,) = [a for a in result.actions if a.name == "put-right"]
    assert put.args[0] == "cooking_knife"
    assert mapped.objects[put.args[1]] in {"notclopenablestorage", "clopenablestorage"}
    move = steps.index("(move onion kitchen_counter fridge)")
    assert steps.index("(open fridge)") < move < steps.index("(close fridge)")


def _reference(stem: str, *edits: tuple[str, str]) -> str:
    text = (PROBLEMS_DIR / f"{stem}.pddl").read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new)
    return text


_SCOPE_MORE = ("(in-scope onion))", "(in-scope onion) (in-scope butter) (in-scope apple))")
_KNIFE_DOWN = "(put-right cooking_knife kitchen_counter)"

# Plans a planner must never produce: VAL and the Python replay both reject
# them, at the last step. (problem, edits to it, plan)
BROKEN_PLANS: dict[str, tuple[str, tuple[tuple[str, str], ...], list[str]]] = {
    "take from a closed fridge": (
        "paper_cut_onion",
        (_SCOPE_MORE,),
        [_KNIFE_DOWN, "(open drawer)", "(move butter fridge drawer)"],
    ),
    "put into a closed drawer": ("paper_cut_onion", (), ["(put-right cooking_knife drawer)"]),
    "move an out-of-scope item": (
        "paper_cut_onion",
        (),
        [_KNIFE_DOWN, "(open kitchen_cabinet)", "(move sugar_bag kitchen_cabinet kitchen_counter)"],
    ),
    "apple in a bowl in a closed cabinet": (
        "paper_cut_onion",
        (_SCOPE_MORE,),
        [_KNIFE_DOWN, "(move apple medium_bowl2 kitchen_counter)"],
    ),
    "put onto the floor": ("paper_cut_onion", (), ["(put-right cooking_knife floor)"]),
    "open with both hands full": (
        "paper_cut_onion",
        (
            ("(holding-right cooking_knife)", "(holding-right cooking_knife) (holding-left whisk)"),
            ("(at whisk drawer)", ""),
        ),
        ["(open fridge)"],
    ),
    "bowl into itself": ("paper_fetch_bowl", (), ["(put-right medium_bowl3 medium_bowl3)"]),
    "bowl into a bowl inside it": (
        "paper_fetch_bowl",
        (("(at medium_bowl1 kitchen_cabinet)", "(at medium_bowl1 medium_bowl3)"),),
        ["(put-right medium_bowl3 medium_bowl1)"],
    ),
    "knife is not a container": ("paper_cut_onion", (), ["(put-right cooking_knife onion)"]),
}


# The unmet precondition both checkers must name (VAL's "Plan Repair Advice").
BROKEN_REASONS = {
    "take from a closed fridge": "(reachable fridge)",
    "put into a closed drawer": "(placeable drawer)",
    "move an out-of-scope item": "(in-scope sugar_bag)",
    "apple in a bowl in a closed cabinet": "(reachable medium_bowl2)",
    "put onto the floor": "(placeable floor)",
    "open with both hands full": "(robot-can-grasp)",
    "bowl into itself": "(= medium_bowl3 medium_bowl3)",
    "bowl into a bowl inside it": "(inside medium_bowl1 medium_bowl3)",
}


@pytest.mark.parametrize("case", sorted(BROKEN_PLANS))
def test_broken_plans_are_rejected_by_val_and_by_replay(case):
    stem, edits, steps = BROKEN_PLANS[case]
    mapped = problem_from_pddl(_reference(stem, *edits))
    actions = [PlanAction.parse(s) for s in steps]
    check = validate(DOMAIN_PATH, mapped.text, actions)
    assert not check.ok and not check.executed, check.output
    with pytest.raises(PlanExecutionError) as err:
        apply_plan(mapped, actions)
    assert err.value.step == len(actions)
    if case in BROKEN_REASONS:
        assert BROKEN_REASONS[case] in err.value.reason
        assert BROKEN_REASONS[case] in check.advice.lower()
    # Without the last step the plan is applicable: the rejection is about that step.
    apply_plan(mapped, actions[:-1])


def test_nested_item_is_reachable_once_the_cabinet_is_open():
    mapped = problem_from_pddl(_reference("paper_cut_onion", _SCOPE_MORE))
    actions = [
        PlanAction.parse(s)
        for s in (
            "(put-right cooking_knife kitchen_counter)",
            "(open kitchen_cabinet)",
            "(move apple medium_bowl2 kitchen_counter)",
            "(close kitchen_cabinet)",
        )
    ]
    assert validate(DOMAIN_PATH, mapped.text, actions).executed
    final = apply_plan(mapped, actions)
    assert ("at", "apple", "kitchen_counter") in final


def test_nothing_goes_into_an_oven_that_is_on():
    hot = (
        "(holding-right cooking_knife)",
        "(holding-right cooking_knife) (opened oven) (turned-on oven)",
    )
    mapped = problem_from_pddl(_reference("paper_cut_onion", hot))
    into_hot = [PlanAction("put-right", ("cooking_knife", "oven"))]
    assert not validate(DOMAIN_PATH, mapped.text, into_hot).executed
    with pytest.raises(PlanExecutionError, match="placeable oven"):
        apply_plan(mapped, into_hot)
    after_off = [PlanAction("turn-off", ("oven",)), *into_hot]
    assert validate(DOMAIN_PATH, mapped.text, after_off).executed
    assert ("at", "cooking_knife", "oven") in apply_plan(mapped, after_off)
