"""The domain Fast Downward is given (planning.fd_domain): the same task without
the axioms nothing needs."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from planning.domain import DOMAIN_PATH, PROBLEMS_DIR
from planning.fd_domain import goal_predicates, planner_domain, strip_unused_axioms
from planning.fd_paths import driver_path


def _sas(domain: Path, problem: Path, tmp: Path) -> bytes:
    out = tmp / f"{domain.stem}-{problem.stem}.sas"
    subprocess.run([sys.executable, str(driver_path()), "--sas-file", str(out), "--translate",
                    str(domain), str(problem)], cwd=tmp, capture_output=True, check=True)
    return out.read_bytes()


def test_the_translator_makes_the_same_task_from_the_view(tmp_path):
    problem = PROBLEMS_DIR / "paper_cut_onion.pddl"
    view = planner_domain(DOMAIN_PATH, problem.read_text())
    assert view != DOMAIN_PATH.resolve()
    assert _sas(view, problem, tmp_path) == _sas(DOMAIN_PATH, problem, tmp_path)


def test_the_view_keeps_what_actions_and_goals_need_and_drops_the_rest():
    text = planner_domain(DOMAIN_PATH).read_text()
    heads = set(re.findall(r"\(:derived \(([^\s()]+)", text))
    for kept in ("safe-perishable", "stowed", "free0", "transitive-at", "reachable", "powered",
                 "next-slot", "hands-empty"):
        assert kept in heads, kept
    for dropped in ("place0", "place1", "place2", "place3", "in-storage", "in-fridge"):
        assert dropped not in heads, dropped
    assert planner_domain(DOMAIN_PATH) == planner_domain(DOMAIN_PATH)  # one file, reused


def test_a_goal_beyond_the_cleanup_goals_gets_the_whole_domain():
    text = (PROBLEMS_DIR / "paper_cut_onion.pddl").read_text()
    asks_more = text.replace("(:goal (and", "(:goal (and (in-fridge onion)")
    assert "in-fridge" in goal_predicates(asks_more)
    assert planner_domain(DOMAIN_PATH, asks_more) == DOMAIN_PATH.resolve()


def test_a_dependency_through_several_axioms_is_kept():
    domain = """(define (domain d) (:predicates (p) (q) (r) (s) (t))
      (:derived (q) (r)) (:derived (r) (and (s) (not (p)))) (:derived (t) (s))
      (:action a :parameters () :precondition (q) :effect (p)))"""
    out = strip_unused_axioms(domain, set())
    assert "(:derived (q)" in out and "(:derived (r)" in out
    assert "(:derived (t)" not in out
