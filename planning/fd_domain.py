"""The domain as Fast Downward is given it: without the derived predicates no
action and no cleanup goal depends on.

The kitchen domain states rules that only our own evaluator reads: the
placement rules place0..place3 (the mapper evaluates them into the static
rank facts), in-storage and in-fridge (explanations). Fast Downward's
translator grounds every axiom of the domain (place1 alone is items x
fixtures) and only then drops the ones that nothing needs, so the output
(`output.sas`) is the same with or without them: byte for byte, checked on
the paper problems and on a 100-item cleanup's batches. Left out, they cost
no grounding: measured 10-15% of the translator's time on a batch.

What is kept: every derived predicate an action mentions (preconditions and
effect conditions) or a cleanup goal names (the safe-* atoms and
hands-empty, planning.domain's goals), and whatever those depend on. A
problem whose goal names anything else is given the whole domain. The view is
written once per domain file version, under a temporary directory of this
process, at a stable path (the warm worker caches a parsed domain by path).

Standard library only: imported by the warm worker's client at run start.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import re
import shutil
import tempfile
import threading
from pathlib import Path

__all__ = ["goal_predicates", "planner_domain", "strip_unused_axioms"]

# The goals a cleanup problem states (planning.domain.GOAL_PREDICATES, HANDS_EMPTY):
# repeated here as a pattern so that this module imports nothing (run start).
_CLEANUP_GOAL = re.compile(r"safe-[a-z-]+|hands-empty")
_COMMENT = re.compile(r";[^\n]*")
_HEAD = re.compile(r"\(\s*([^\s()]+)")
_KEYWORDS = frozenset({"and", "or", "not", "imply", "exists", "forall", "when", "=",
                       "increase", "decrease", "assign", "either"})

_lock = threading.Lock()
_views: dict[tuple[str, int, int], Path] = {}
_dir: Path | None = None


def _forms(text: str, start: int) -> list[tuple[int, int]]:
    """The spans of the parenthesised forms directly inside the form opening at `start`."""
    spans, depth, open_at = [], 0, -1
    for i in range(start, len(text)):
        c = text[i]
        if c == "(":
            depth += 1
            if depth == 2:
                open_at = i
        elif c == ")":
            depth -= 1
            if depth == 1:
                spans.append((open_at, i + 1))
            elif depth == 0:
                return spans
    raise ValueError("unbalanced parentheses in the domain")


def _heads(text: str) -> set[str]:
    return {h for h in _HEAD.findall(text) if not h.startswith(":") and h not in _KEYWORDS}


def strip_unused_axioms(text: str, goals: set[str]) -> str:
    """`text` (a domain) without the :derived forms that neither an action nor the
    goal predicates `goals` depend on (transitively). Comments are dropped."""
    text = _COMMENT.sub("", text)
    define = text.find("(define")
    if define < 0:
        raise ValueError("not a PDDL domain")
    derived: dict[str, list[tuple[tuple[int, int], set[str]]]] = {}
    needed: set[str] = set(goals)
    for a, b in _forms(text, define):
        form = text[a:b]
        if form.startswith("(:derived"):
            inner = _forms(text[a:b], 0)
            if len(inner) < 2:
                raise ValueError("a :derived form without a head and a body")
            head = _HEAD.match(form[inner[0][0]:inner[0][1]])
            if head is None:
                raise ValueError("a :derived form without a predicate")
            body = form[inner[1][0]:]
            derived.setdefault(head.group(1), []).append(((a, b), _heads(body)))
        elif form.startswith("(:action"):
            needed |= _heads(form)
    todo = list(needed)
    while todo:
        for _, uses in derived.get(todo.pop(), ()):
            for p in uses - needed:
                needed.add(p)
                todo.append(p)
    drop = sorted(span for name, rules in derived.items() if name not in needed
                  for span, _ in rules)
    out, at = [], 0
    for a, b in drop:
        out.append(text[at:a])
        at = b
    out.append(text[at:])
    return "".join(out)


def goal_predicates(problem_text: str) -> set[str]:
    """The predicates the problem's :goal names."""
    at = problem_text.find("(:goal")
    if at < 0:
        return set()
    end = problem_text.find("(:metric", at)
    return _heads(problem_text[at + len("(:goal"):end if end > 0 else len(problem_text)])


def planner_domain(domain_path: Path | str, problem_text: str | None = None) -> Path:
    """The domain file to give Fast Downward for `problem_text` (None: a cleanup
    problem): the stripped view for a cleanup's goals, else `domain_path` itself
    (also when the domain cannot be read or parsed here: the planner reports it)."""
    path = Path(domain_path).resolve()
    if problem_text is not None and not all(
            _CLEANUP_GOAL.fullmatch(p) for p in goal_predicates(problem_text)):
        return path
    try:
        st = path.stat()
        key = (str(path), st.st_mtime_ns, st.st_size)
        with _lock:
            if key not in _views or not _views[key].is_file():
                text = path.read_text()
                goals = {h for h in _heads(text) if _CLEANUP_GOAL.fullmatch(h)}
                stripped = strip_unused_axioms(text, goals)
                view = _view_dir() / f"{abs(hash(key))}-{path.name}"
                view.write_text(stripped)
                _views[key] = view
            return _views[key]
    except (OSError, ValueError, UnicodeDecodeError):
        return path


def _view_dir() -> Path:
    global _dir
    if _dir is None or not _dir.is_dir():
        _dir = Path(tempfile.mkdtemp(prefix="kitchen-fd-domain-"))
        atexit.register(_remove, _dir, os.getpid())
    return _dir


def _remove(path: Path, pid: int) -> None:
    if os.getpid() == pid:  # not in a forked child that exits
        with contextlib.suppress(OSError):
            shutil.rmtree(path)
