"""Shared test helpers: the report schema check and a quiet way to run recipes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest

ROOT = Path(__file__).resolve().parent.parent
REPORT_SCHEMA = ROOT / "docs" / "schema" / "run-report.schema.json"


def report_schema() -> dict[str, Any]:
    """The run report's schema, as docs/CONTRACT.md links it."""
    return json.loads(REPORT_SCHEMA.read_text(encoding="utf-8"))


def assert_valid_report(report: dict[str, Any]) -> None:
    validator = jsonschema.Draft202012Validator(report_schema())
    errors = [
        f"{'/'.join(map(str, e.path)) or '(top)'}: {e.message}"
        for e in validator.iter_errors(report)
    ]
    assert not errors, errors
    # every end carries a code of the enum, the deciding one first
    from executive.outcome import ReasonCode

    codes = [r["code"] for r in report["reasons"]]
    assert report["reason"]["code"] == codes[0] and set(codes) <= set(ReasonCode)
    assert (codes[0] == "completed") == (report["outcome"] == "completed")


@pytest.fixture
def root_dir() -> Path:
    return ROOT


def assert_plan_valid(report: dict[str, Any]) -> None:
    """Every plan the planner produced is checked by VAL against its own problem."""
    from planning.domain import DOMAIN_PATH
    from planning.fast_downward import PlanAction
    from planning.val import validate

    if report.get("plan_source") != "fast-downward":
        return
    actions = [PlanAction(name, tuple(args)) for name, args in report["plan"]]
    result = validate(DOMAIN_PATH, report["problem_pddl"], actions)
    assert result.ok, result.output
