"""The kitchen domain file and the paper's two reference problems, checked with
the three independent readers: the `pddl` library, Fast Downward and VAL."""

from __future__ import annotations

import re
from pathlib import Path

import pddl
import pytest
from pddl.parser.domain import DomainParser

from planning.domain import (
    DOMAIN_PATH,
    GOAL_PREDICATES,
    PAPER_DOMAIN_PATH,
    PROBLEMS_DIR,
    load_domain,
)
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
    domain = load_domain()
    assert domain.name == "kitchen"
    assert {str(a.name) for a in domain.actions} == {
        "navigate",
        "open",
        "close",
        "turn-off",
        "pick-left",
        "pick-right",
        "put-left",
        "put-right",
    }


def test_paper_domain_is_kept_for_comparison():
    domain = load_domain(PAPER_DOMAIN_PATH)
    assert {str(a.name) for a in domain.actions} == {
        "open", "close", "turn-off", "move", "put-left", "put-right",
    }  # fmt: skip


def test_type_hierarchy_is_the_papers_plus_fixture_floor_level_and_unknown():
    assert load_domain().types == {
        "locatable": None,
        "level": None,
        "container": "locatable",
        "utensil": "locatable",
        "food": "locatable",
        "disposable": "locatable",
        "unknown": "locatable",
        "vessel": "container",
        "fixture": "container",
        "storage": "fixture",
        "trash_can": "fixture",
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


def test_the_disk_cache_gives_the_parsed_domain_and_survives_a_corrupt_file(
        tmp_path, monkeypatch):
    from planning import domain as domain_module

    monkeypatch.setenv(domain_module.CACHE_ENV, str(tmp_path))
    text = _library_text(DOMAIN_PATH.read_text())
    parsed = domain_module._cached_parse(text)
    (cached,) = tmp_path.iterdir()
    assert domain_module._cached_parse(text) == parsed == DomainParser()(text)
    cached.write_bytes(b"not a pickle")
    assert domain_module._cached_parse(text) == parsed  # a miss, parsed and written again
    assert cached.read_bytes() != b"not a pickle"
    edited = text.replace("(:predicates", "(:predicates (spare-predicate)", 1)
    assert domain_module._cached_parse(edited) != parsed  # another text, another entry
    assert len(list(tmp_path.iterdir())) == 2


def _library_text(text: str) -> str:
    return text.replace(":action-costs)", ":action-costs :numeric-fluents)", 1)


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
    with pytest.raises(Exception, match=r"Missing PDDL requirement|requirement is not specified"):
        DomainParser()(_library_text(stripped))
    DomainParser()(_library_text(text))


def test_fast_downward_reads_the_file_as_it_is():
    # No :numeric-fluents in the file (Fast Downward rejects it); the library gets it added.
    assert ":numeric-fluents" not in DOMAIN_PATH.read_text().split("(define", 1)[1]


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
    mapped = problem_from_pddl(path.read_text())
    assert mapped.roles["fridge"] == "fridge" and mapped.functions
    assert mapped.name.startswith("paper")


@pytest.fixture(scope="module")
def reference_plans():
    """Each reference problem solved once with the costed anytime configuration."""
    out = {}
    for path in REFERENCE_PROBLEMS:
        mapped = problem_from_pddl(path.read_text())
        result = plan(DOMAIN_PATH, mapped.text, timeout_s=30, alias="seq-sat-lama-2011",
                      improve_s=1.0)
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


def test_fetch_bowl_plan_puts_the_bowl_into_the_cabinet(reference_plans):
    _mapped, result = reference_plans["paper_fetch_bowl"]
    steps = [str(a) for a in result.actions]
    assert steps == [
        "(navigate kitchen_counter kitchen_cabinet)",
        "(open kitchen_cabinet)",
        "(put-right medium_bowl3 kitchen_cabinet)",
        "(close kitchen_cabinet)",
    ]
    assert result.cost == 92 + 5 + 4 + 5  # 9 m walked, open, put, close


def test_cut_onion_plan_stores_knife_and_fridges_onion(reference_plans):
    _mapped, result = reference_plans["paper_cut_onion"]
    steps = [str(a) for a in result.actions]
    assert "(put-right cooking_knife drawer)" in steps
    put = steps.index("(put-left onion fridge)")
    assert steps.index("(open fridge)") < put < steps.index("(close fridge)")
    assert steps.index("(open drawer)") < steps.index("(put-right cooking_knife drawer)")
    assert result.cost == 144


def _reference(stem: str, *edits: tuple[str, str]) -> str:
    text = (PROBLEMS_DIR / f"{stem}.pddl").read_text()
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new)
    return text


_SCOPE_MORE = ("(in-scope onion)", "(in-scope onion) (in-scope butter) (in-scope apple)")
_AT_FRIDGE = ("(robot-at kitchen_counter)", "(robot-at fridge)")
_AT_DRAWER = ("(robot-at kitchen_counter)", "(robot-at drawer)")

# Plans a planner must never produce: VAL and the Python replay both reject
# them, at the last step. (problem, edits to it, plan)
BROKEN_PLANS: dict[str, tuple[str, tuple[tuple[str, str], ...], list[str]]] = {
    "take from a closed fridge": (
        "paper_cut_onion", (_SCOPE_MORE, _AT_FRIDGE), ["(pick-left butter fridge)"],
    ),
    "put into a closed drawer": (
        "paper_cut_onion", (_AT_DRAWER,), ["(put-right cooking_knife drawer)"],
    ),
    "pick an out-of-scope item": (
        "paper_cut_onion", (("(robot-at kitchen_counter)", "(robot-at kitchen_cabinet)"),),
        ["(open kitchen_cabinet)", "(pick-left sugar_bag kitchen_cabinet)"],
    ),
    "apple in a bowl in a closed cabinet": (
        "paper_cut_onion", (_SCOPE_MORE,),
        ["(navigate kitchen_counter kitchen_cabinet)", "(pick-left apple medium_bowl2)"],
    ),
    "pick from afar": ("paper_cut_onion", (_AT_FRIDGE,), ["(pick-left onion kitchen_counter)"]),
    "put onto the floor": ("paper_cut_onion", (), ["(put-right cooking_knife floor)"]),
    "knife into the fridge": (
        "paper_cut_onion", (_AT_FRIDGE,), ["(open fridge)", "(put-right cooking_knife fridge)"],
    ),
    "open with both hands full": (
        "paper_cut_onion",
        (
            ("(holding-right cooking_knife)", "(holding-right cooking_knife) (holding-left whisk)"),
            ("(left-free)", ""),
            ("(at whisk drawer)", ""),
            _AT_FRIDGE,
        ),
        ["(open fridge)"],
    ),
    "pick with a full hand": (
        "paper_cut_onion", (), ["(pick-right onion kitchen_counter)"],
    ),
    "knife is not a fixture": ("paper_cut_onion", (), ["(put-right cooking_knife onion)"]),
}


# The unmet precondition both checkers must name (VAL's "Plan Repair Advice").
BROKEN_REASONS = {
    "take from a closed fridge": "(reachable fridge)",
    "put into a closed drawer": "(placeable drawer)",
    "pick an out-of-scope item": "(in-scope sugar_bag)",
    "apple in a bowl in a closed cabinet": "(reachable medium_bowl2)",
    "pick from afar": "(within-reach onion)",
    "knife into the fridge": "(acceptable cooking_knife fridge)",
    "open with both hands full": "(robot-can-grasp)",
    "pick with a full hand": "(right-free)",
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
            "(navigate kitchen_counter kitchen_cabinet)",
            "(open kitchen_cabinet)",
            "(pick-left apple medium_bowl2)",
        )
    ]
    assert validate(DOMAIN_PATH, mapped.text, actions).executed
    final = apply_plan(mapped, actions)
    assert ("holding-left", "apple") in final and ("left-free",) not in final
    # Both hands full now: the cabinet cannot be closed until one is free.
    close = [*actions, PlanAction("close", ("kitchen_cabinet",))]
    assert not validate(DOMAIN_PATH, mapped.text, close).executed
    with pytest.raises(PlanExecutionError, match="robot-can-grasp"):
        apply_plan(mapped, close)


def test_nothing_is_taken_from_an_oven_that_is_on():
    hot = (
        "(at baking_tray kitchen_cabinet)",
        "(at baking_tray oven) (opened oven) (turned-on oven) (in-scope baking_tray)",
    )
    mapped = problem_from_pddl(_reference("paper_cut_onion", hot,
                                          ("(robot-at kitchen_counter)", "(robot-at oven)")))
    from_hot = [PlanAction("pick-left", ("baking_tray", "oven"))]
    assert not validate(DOMAIN_PATH, mapped.text, from_hot).executed
    with pytest.raises(PlanExecutionError, match="reachable oven"):
        apply_plan(mapped, from_hot)
    after_off = [PlanAction("turn-off", ("oven",)), *from_hot]
    assert validate(DOMAIN_PATH, mapped.text, after_off).executed
    assert ("holding-left", "baking_tray") in apply_plan(mapped, after_off)
