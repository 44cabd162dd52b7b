"""The kitchen domain: where the file is, its parsed form, and which goal
predicate makes an object of each type safe.

The domain file is the single statement of what "safe" means; this module only
says which of its derived predicates is the goal for which type, so the mapper
(goals) and the verifier (messages) agree on it without restating the rules.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import pickle
import re
import sys
import tempfile
from pathlib import Path

from pddl.__version__ import __version__ as PDDL_VERSION
from pddl.core import Domain

from planning.cache_home import cache_home

DOMAIN_PATH: Path = Path(__file__).resolve().parent.parent / "pddl" / "kitchen.pddl"
# The paper's domain: unit costs, any storage will do, no capacity, no robot
# position (the domain as it was before placement and costs were added). Kept
# for comparison (benchmarks/plan_quality.py) and as its problems' domain.
PAPER_DOMAIN_PATH: Path = DOMAIN_PATH.parent / "kitchen_paper.pddl"
PROBLEMS_DIR: Path = DOMAIN_PATH.parent / "problems"

# The goal atom that says an object of this type (or of a subtype) is safe.
# Looked up through the type hierarchy: `fridge` and `clopenablestorage` get
# safe-clopenable from `clopenable`; `device` has its own, stricter one.
GOAL_PREDICATES: dict[str, str] = {
    "perishable": "safe-perishable",
    "nonperishable": "safe-nonperishable",
    "utensil": "safe-utensil",
    "vessel": "safe-vessel",
    "disposable": "safe-disposable",
    "unknown": "safe-unknown",
    "device": "safe-device",
    "clopenable": "safe-clopenable",
}
HANDS_EMPTY: tuple[str, ...] = ("hands-empty",)

# The concrete types an item or a fixture may have (or a subtype of one). The
# abstract ones (`food`, `storage`, `clopenable`, ...) are rejected by the
# mapper: the domain's rules say nothing definite about them.
ITEM_TYPES: tuple[str, ...] = (
    "perishable",
    "nonperishable",
    "utensil",
    "vessel",
    "disposable",
    "unknown",
)
FIXTURE_TYPES: tuple[str, ...] = (
    "notclopenablestorage",
    "clopenablestorage",
    "fridge",
    "device",
    "trash_can",
)
FLOOR = "floor"  # the object (and type) every dropped item is `at`
LEVEL_TYPE = "level"  # the type of the count objects (capacity)
LEVEL_PREFIX = "lvl-"  # count objects are lvl-0, lvl-1, ...


def level_name(n: int) -> str:
    """The object that stands for the number `n` in count facts."""
    return f"{LEVEL_PREFIX}{n}"


def level_number(name: str) -> int:
    """The number a count object (`level_name`) stands for."""
    return int(name.removeprefix(LEVEL_PREFIX))


# Fast Downward rejects the :numeric-fluents requirement and the `pddl` library
# insists on it for cost functions other than total-cost (IPC's :action-costs
# allows them): the library is given the requirement, Fast Downward and VAL
# read the file as it is.
_ACTION_COSTS = re.compile(r"(\(:requirements[^)]*:action-costs)")


CACHE_ENV = "KITCHEN_DOMAIN_CACHE"  # where parsed domains are kept between runs


def cache_dir() -> Path:
    """`$KITCHEN_DOMAIN_CACHE`, else the XDG cache home's `kitchen-executive/domains`."""
    return cache_home("domains", CACHE_ENV)


@functools.lru_cache(maxsize=8)
def _parse(path: str, mtime_ns: int) -> Domain:
    # mtime in the key: an edited domain file is parsed again, an unchanged one never.
    # (DomainParser rather than `import pddl`: ruff counts the data folder pddl/ as first-party.)
    text = Path(path).read_text()
    return _cached_parse(_ACTION_COSTS.sub(r"\1 :numeric-fluents", text, count=1))


def _cached_parse(text: str) -> Domain:
    """The library's parse costs ~0.3 s, a third of a run's start: it is kept on disk,
    keyed by the text and the library's and Python's versions. A file that cannot be
    read or written is a miss, never an error."""
    key = hashlib.sha256(f"{PDDL_VERSION}|{sys.version}|{text}".encode()).hexdigest()[:32]
    path = cache_dir() / f"{key}.pickle"
    with contextlib.suppress(Exception):
        found = pickle.loads(path.read_bytes())
        if isinstance(found, Domain):
            return found
    # (imported here: its grammar costs ~50 ms to load, and a run whose domain is in
    # the cache never parses)
    from pddl.parser.domain import DomainParser

    domain = DomainParser()(text)
    with contextlib.suppress(OSError, pickle.PicklingError):
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, delete=False) as out:
            out.write(pickle.dumps(domain, protocol=pickle.HIGHEST_PROTOCOL))
        os.replace(out.name, path)
    return domain


def load_domain(path: Path | str = DOMAIN_PATH) -> Domain:
    """The parsed domain (the `pddl` library's `Domain`), parsed once per file version."""
    resolved = Path(path).resolve()
    return _parse(str(resolved), resolved.stat().st_mtime_ns)


def type_parents(domain: Domain | None = None) -> dict[str, str]:
    """Each declared type's parent; `object` is the implicit root."""
    domain = domain or load_domain()
    return {str(t): str(p) if p is not None else "object" for t, p in domain.types.items()}


def type_ancestors(type_name: str, domain: Domain | None = None) -> list[str]:
    """`type_name` and its supertypes, nearest first, ending in `object`.

    Raises KeyError for a type the domain does not declare.
    """
    domain = domain or load_domain()
    kept = _ANCESTORS.get(id(domain))
    if kept is None or kept[0] is not domain:
        kept = _ANCESTORS[id(domain)] = (domain, {})
    chain = kept[1].get(type_name)
    if chain is None:
        parents = type_parents(domain)
        if type_name != "object" and type_name not in parents:
            raise KeyError(type_name)
        chain = [type_name]
        while chain[-1] != "object":
            chain.append(parents[chain[-1]])
        kept[1][type_name] = chain
    return list(chain)


# Each domain's type chains, worked out once (the mapper asks thousands of times
# a mapping of a 400-item kitchen, measured 30 ms); the domain is kept with them,
# so its id is not reused while they are.
_ANCESTORS: dict[int, tuple[Domain, dict[str, list[str]]]] = {}


def goal_predicate(type_name: str, domain: Domain | None = None) -> str | None:
    """The safe-* predicate for objects of `type_name`, or None (counters, floor)."""
    for t in type_ancestors(type_name, domain):
        if t in GOAL_PREDICATES:
            return GOAL_PREDICATES[t]
    return None
