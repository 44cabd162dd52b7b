"""The kitchen domain's problems written straight to Fast Downward's SAS format.

Fast Downward's translator is general: it parses, normalises, grounds through a
Datalog program, looks for invariants and filters, for any PDDL domain. On a
cleanup batch that is 60-110 ms of Python (three quarters of the planner
call; `benchmarks/planner_timeline.py`), repeated for each of a whole
kitchen's 50 batches. This module knows the one domain it is written for
(`pddl/kitchen.pddl` as the planner sees it, `planning/fd_domain.py`), so it
grounds each schema directly from the problem's static facts and writes the
same task: the same operators, axioms and goal, with the at/holding facts of
an item and the robot's position as multi-valued variables, as the
translator's invariants make them.

It is the same task in meaning, not byte for byte: the translator keeps
derived atoms that are always true as axioms with an empty body, this module
folds them away, and variables come in another order.
`tests/test_sas_writer.py` checks, on paper, generated and batch problems,
that in every state along random walks both tasks agree on which operators
apply, what they lead to, and whether the goal holds.

`write_sas` declines (returns why) whatever it is not written for: another
domain text (`DOMAIN_DIGEST`, checked by the tests against the current
domain), a predicate or goal it does not know, an undefined travel cost. The
caller then runs the translator. Standard library only: the warm worker
(`planning/_worker_server.py`) loads this file by path.
"""

from __future__ import annotations

import dataclasses
import hashlib
import re
from collections import defaultdict
from collections.abc import Iterable

__all__ = ["DOMAIN_DIGEST", "Declined", "SasParts", "domain_digest", "format_sas", "sas_parts",
           "sas_text"]

# The digest of the planner's view of the domain this module mirrors (whitespace
# and comments aside). Editing pddl/kitchen.pddl changes it: then write_sas
# declines and tests/test_sas_writer.py says this module needs the same edit.
DOMAIN_DIGEST = "3b507d38c24f"

_MIRRORED: set[str] = set()  # domain texts whose digest matched
_TOKEN = re.compile(r"[()]|[^\s()]+")
_COMMENT = re.compile(r";[^\n]*")

_PARENT = {
    "locatable": "object", "level": "object",
    "container": "locatable", "utensil": "locatable", "food": "locatable",
    "disposable": "locatable", "unknown": "locatable",
    "vessel": "container", "fixture": "container", "floor": "container",
    "storage": "fixture", "trash_can": "fixture",
    "clopenable": "storage", "notclopenablestorage": "storage",
    "device": "clopenable", "fridge": "clopenable", "clopenablestorage": "clopenable",
    "perishable": "food", "nonperishable": "food",
}
FLUENTS = frozenset({"at", "holding-left", "holding-right", "left-free", "right-free",
                     "opened", "ajar", "turned-on", "robot-at", "filled"})
STATICS = frozenset({"immobile", "in-scope", "next", "first-level", "top-level", "cap-level",
                     "uncapped", "dropped-near", "role-fridge", "role-drawer", "role-cabinet",
                     "role-pantry", "role-counter", "role-trash", "cookware", "store-in",
                     "rank0", "rank1", "rank2", "rank3", "hot", "bakes"})
_SAFE_TYPES = {"safe-perishable": "perishable", "safe-nonperishable": "nonperishable",
               "safe-vessel": "vessel", "safe-utensil": "utensil",
               "safe-disposable": "disposable", "safe-unknown": "unknown",
               "safe-clopenable": "clopenable", "safe-device": "device"}
GOALS = frozenset({*_SAFE_TYPES, "hands-empty"})

Atom = tuple[str, ...]
Lit = tuple[Atom, bool]
TRUE: Atom = ("<true>",)


class Declined(Exception):
    """The problem is not one this module is written for (the translator is)."""


def domain_digest(domain_text: str) -> str:
    """A short digest of a domain's text, blind to comments and whitespace."""
    tokens = _TOKEN.findall(_COMMENT.sub("", domain_text.lower()))
    return hashlib.sha256(" ".join(tokens).encode()).hexdigest()[:12]


# ---------------------------------------------------------------- the problem


def _parse(text: str) -> list:
    tokens = _TOKEN.findall(_COMMENT.sub("", text.lower()))
    stack: list[list] = [[]]
    for tok in tokens:
        if tok == "(":
            stack.append([])
        elif tok == ")":
            if len(stack) < 2:
                raise Declined("unbalanced parentheses")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    if len(stack) != 1 or len(stack[0]) != 1:
        raise Declined("not one problem form")
    return stack[0][0]


class _Problem:
    """The problem's objects, static facts, initial fluents, costs and goal."""

    def __init__(self, text: str) -> None:
        form = _parse(text)
        if not form or form[0] != "define":
            raise Declined("not a define form")
        self.types: dict[str, str] = {}
        self.init: set[Atom] = set()
        self.cost: dict[tuple[str, str], int] = {}
        self.goal: list[Atom] = []
        metric = False
        for part in form[1:]:
            if not isinstance(part, list) or not part:
                continue
            head = part[0]
            if head == ":domain" and part[1:] != ["kitchen"]:
                raise Declined(f"domain {part[1:]}")
            if head == ":objects":
                self._objects(part[1:])
            elif head == ":init":
                self._init(part[1:])
            elif head == ":goal":
                self._goal(part[1])
            elif head == ":metric":
                metric = part[1:] == ["minimize", ["total-cost"]]
                if not metric:
                    raise Declined("a metric other than minimize total-cost")
            elif head not in ("problem", ":domain"):
                raise Declined(f"problem section {head}")
        if not metric:
            raise Declined("no total-cost metric")
        for atom in (*self.init, *self.goal):
            for name in atom[1:]:
                if name not in self.types:
                    raise Declined(f"undefined object {name}")  # (the translator says where)
        for pair in self.cost:
            if pair[0] not in self.types or pair[1] not in self.types:
                raise Declined(f"undefined object in travel-cost {pair}")

    def _objects(self, items: list) -> None:
        pending: list[str] = []
        i = 0
        while i < len(items):
            tok = items[i]
            if tok == "-":
                kind = items[i + 1]
                if kind not in _PARENT:
                    raise Declined(f"type {kind}")
                for name in pending:
                    self.types[name] = kind
                pending = []
                i += 2
                continue
            if isinstance(tok, list):
                raise Declined("a list among the objects")
            pending.append(tok)
            i += 1
        if pending:
            raise Declined("an untyped object")

    def _init(self, facts: list) -> None:
        for fact in facts:
            if not isinstance(fact, list) or not fact:
                raise Declined("an init entry that is not a fact")
            if fact[0] == "=":
                term, value = fact[1], fact[2]
                if term == ["total-cost"]:
                    continue
                if not (isinstance(term, list) and term[0] == "travel-cost" and len(term) == 3):
                    raise Declined(f"function {term}")
                self.cost[(term[1], term[2])] = int(float(value))
                continue
            if fact[0] == "not":
                continue  # (closed world: a negative initial fact says nothing)
            if any(isinstance(x, list) for x in fact):
                raise Declined("a nested initial fact")
            if fact[0] not in FLUENTS and fact[0] not in STATICS:
                raise Declined(f"predicate {fact[0]}")
            self.init.add(tuple(fact))

    def _goal(self, form: list) -> None:
        atoms = form[1:] if form and form[0] == "and" else [form]
        for atom in atoms:
            if not isinstance(atom, list) or not atom or atom[0] not in GOALS:
                raise Declined(f"goal {atom}")
            if any(isinstance(x, list) for x in atom):
                raise Declined("a nested goal")
            self.goal.append(tuple(atom))

    def is_a(self, name: str, kind: str) -> bool:
        t = self.types.get(name)
        while t is not None:
            if t == kind:
                return True
            t = _PARENT.get(t)
        return False

    def of(self, kind: str) -> list[str]:
        return sorted(n for n in self.types if self.is_a(n, kind))


# ---------------------------------------------------------------- grounding


class _Op:
    __slots__ = ("cost", "effects", "name", "pre")

    def __init__(self, name: str, cost: int, pre: list[Lit],
                 effects: list[tuple[list[Lit], Atom, bool]]) -> None:
        self.name, self.cost, self.pre, self.effects = name, cost, pre, effects


class _Grounding:
    """The ground operators and axiom rules of one problem, from its static facts
    and an over-approximation of where each item can be, then pruned by relaxed
    reachability (negative conditions assumed satisfiable, as the translator does)."""

    def __init__(self, p: _Problem) -> None:
        self.p = p
        st = defaultdict(set)
        for atom in p.init:
            if atom[0] in STATICS:
                st[atom[0]].add(atom[1:])
        self.st = st
        self.fixtures = p.of("fixture")
        self.containers = set(p.of("container"))
        self.levels = p.of("level")
        # counted places and their capacity levels (the slot facts of planning/mapper.py)
        self.cap_levels: dict[str, list[str]] = {}
        for c, k in sorted(st["cap-level"]):
            self.cap_levels.setdefault(c, []).append(k)
        self.rules: list[tuple[Atom, list[Lit]]] = []
        self.ops: list[_Op] = []
        self._at_candidates()
        self._axioms()
        self._operators()

    def has(self, pred: str, *args: str) -> bool:
        return args in self.st[pred]

    def _at_candidates(self) -> None:
        p, st = self.p, self.st
        self.at: dict[str, set[str]] = defaultdict(set)
        for atom in p.init:
            if atom[0] == "at" and len(atom) == 3:
                self.at[atom[1]].add(atom[2])
        for atom in p.init:
            if atom[0] in ("holding-left", "holding-right"):
                self.at.setdefault(atom[1], set())
        self.movable = {x for x in self.at if (x,) in st["in-scope"] and (x,) not in st["immobile"]
                        and p.is_a(x, "locatable")}
        self.targets: dict[str, list[str]] = {}
        for x in sorted(self.movable):
            to = [f for f in self.fixtures if self._acceptable_may(x, f) and self._room_may(f)]
            self.targets[x] = to
            self.at[x].update(to)

    def _acceptable_may(self, x: str, f: str) -> bool:
        if any(self.has(f"rank{r}", x, f) for r in range(4)):
            return True
        return self._cold_vessel_may(x, f)

    def _cold_vessel_may(self, x: str, f: str) -> bool:
        return (self.p.is_a(x, "vessel") and not self.has("hot", x) and self.has("role-fridge", f)
                and self.p.is_a(f, "fixture"))

    def _room_may(self, c: str) -> bool:
        return self.has("uncapped", c) or c in self.cap_levels

    def rule(self, head: Atom, body: list[Lit]) -> None:
        self.rules.append((head, body))

    def _axioms(self) -> None:
        p, has = self.p, self.has
        at = self.at
        self.rule(("robot-can-grasp",), [(("left-free",), True)])
        self.rule(("robot-can-grasp",), [(("right-free",), True)])
        self.rule(("hands-empty",), [(("left-free",), True), (("right-free",), True)])
        # transitive-at over the places an item may be, closed
        reach: dict[str, set[str]] = {}

        def closure(x: str, seen: frozenset[str] = frozenset()) -> set[str]:
            if x in reach:
                return reach[x]
            out: set[str] = set()
            for c in at.get(x, ()):
                if c in self.containers:
                    out.add(c)
                    if c not in seen:
                        out |= closure(c, seen | {x})
            if not seen:
                reach[x] = out
            return out

        floors = p.of("floor")
        for x in sorted(at):
            if not p.is_a(x, "locatable"):
                continue
            for c in sorted(at[x]):
                if c not in self.containers:
                    continue
                self.rule(("transitive-at", x, c), [(("at", x, c), True)])
                for target in sorted(closure(c)):
                    self.rule(("transitive-at", x, target),
                              [(("at", x, c), True), (("transitive-at", c, target), True)])
        self.trans = {x: closure(x) for x in at}
        for c in sorted(self.containers):
            if p.is_a(c, "fixture"):
                self.rule(("near", c), [(("robot-at", c), True)])
            for m in sorted(at.get(c, ())):
                if m in self.containers:
                    self.rule(("near", c), [(("at", c, m), True), (("near", m), True)])
            self._dropped(("near", c), c, floors)
            self.rule(("near", c), [(("holding-left", c), True)])
            self.rule(("near", c), [(("holding-right", c), True)])
            self._reachable_rules("reachable", c)
            if p.is_a(c, "fixture"):
                self._reachable_rules("placeable", c)
            if p.is_a(c, "clopenable"):
                self.rule(("safe-clopenable", c), [(("opened", c), False), (("ajar", c), False)])
            if p.is_a(c, "device"):
                self.rule(("powered", c), [(("turned-on", c), True)])
                self.rule(("safe-device", c), [(("turned-on", c), False), (("opened", c), False),
                                               (("ajar", c), False)])
            if has("uncapped", c):
                self.rule(("room", c), [])
            for k in self.cap_levels.get(c, ()):
                self.rule(("room", c), [(("filled", c, k), False)])
        for x in sorted(at):
            if not p.is_a(x, "locatable"):
                continue
            for c in sorted(at[x]):
                if c in self.containers:
                    self.rule(("within-reach", x), [(("at", x, c), True), (("near", c), True)])
            self._dropped(("within-reach", x), x, floors)
        perishables = [x for x in sorted(at) if p.is_a(x, "perishable")]
        vessels = [x for x in p.of("vessel")]
        for v in vessels:
            for x in perishables:
                if v in self.trans.get(x, ()):
                    self.rule(("holds-perishable", v), [(("transitive-at", x, v), True)])
        for x in sorted(p.types):
            if not p.is_a(x, "locatable"):
                continue
            self._item_rules(x, vessels)

    def _dropped(self, head: Atom, x: str, floors: list[str]) -> None:
        for fl in floors:
            if fl in self.at.get(x, ()):
                for f in self.fixtures:
                    if self.has("dropped-near", x, f):
                        self.rule(head, [(("at", x, fl), True), (("robot-at", f), True)])

    def _reachable_rules(self, pred: str, c: str) -> None:
        p = self.p
        if p.is_a(c, "clopenablestorage") or p.is_a(c, "fridge"):
            self.rule((pred, c), [(("opened", c), True)])
        if p.is_a(c, "device"):
            self.rule((pred, c), [(("opened", c), True), (("turned-on", c), False)])
        kinds = ("notclopenablestorage", "trash_can") + (("floor",) if pred == "reachable" else ())
        if any(p.is_a(c, k) for k in kinds):
            self.rule((pred, c), [])
        if pred == "reachable":
            self.rule((pred, c), [(("holding-left", c), True)])
            self.rule((pred, c), [(("holding-right", c), True)])
            for m in sorted(self.at.get(c, ())):
                if m in self.containers:
                    self.rule((pred, c), [(("at", c, m), True), (("reachable", m), True)])

    def _item_rules(self, x: str, vessels: list[str]) -> None:
        p, has = self.p, self.has
        trans = self.trans.get(x, set())
        fixtures = self.fixtures
        for f in fixtures:
            if self._cold_vessel_may(x, f):
                self.rule(("cold-vessel", x, f), [(("holds-perishable", x), True)])
        if has("cookware", x):
            for f in fixtures:
                if has("bakes", f) and f in trans:
                    self.rule(("in-its-oven", x), [(("transitive-at", x, f), True)])
        if has("hot", x):
            for v in vessels:
                if v in trans:
                    self.rule(("cooling-in-oven", x), [(("in-its-oven", v), True),
                                                       (("transitive-at", x, v), True)])
        for f in fixtures:
            if any(has(f"rank{r}", x, f) for r in range(4)):
                self.rule(("acceptable", x, f), [])
            if self._cold_vessel_may(x, f):
                self.rule(("acceptable", x, f), [(("cold-vessel", x, f), True)])
            for r in range(3):
                if has(f"rank{r}", x, f):
                    self.rule((f"free{r}", x), [(("room", f), True)])
            for r in range(4):
                if has(f"rank{r}", x, f) and f in trans:
                    self.rule(("stowed", x), [((f"free{j}", x), False) for j in range(r)]
                              + [(("transitive-at", x, f), True)])
            if self._cold_vessel_may(x, f) and f in trans:
                self.rule(("stowed", x), [(("cold-vessel", x, f), True),
                                          (("transitive-at", x, f), True)])
        self.rule(("stowed", x), [(("in-its-oven", x), True)])
        self.rule(("stowed", x), [(("cooling-in-oven", x), True)])
        for pred, kind in _SAFE_TYPES.items():
            if kind in ("clopenable", "device") or not p.is_a(x, kind):
                continue
            self.rule((pred, x), [(("stowed", x), True)])
            if pred == "safe-nonperishable":
                for v in vessels:
                    if v not in trans:
                        continue
                    for f in fixtures:
                        if self._cold_vessel_may(v, f) and f in self.trans.get(v, ()):
                            self.rule((pred, x), [(("transitive-at", x, v), True),
                                                  (("cold-vessel", v, f), True),
                                                  (("transitive-at", v, f), True)])

    def _operators(self) -> None:
        p = self.p
        fixtures = self.fixtures
        for a in fixtures:
            for b in fixtures:
                if a == b:
                    continue
                if (a, b) not in p.cost:
                    raise Declined(f"no travel-cost {a} {b}")
                self.ops.append(_Op(f"navigate {a} {b}", p.cost[(a, b)],
                                    [(("robot-at", a), True)],
                                    [([], ("robot-at", a), False), ([], ("robot-at", b), True)]))
        grasp = (("robot-can-grasp",), True)
        for c in p.of("clopenable"):
            here = (("robot-at", c), True)
            self.ops.append(_Op(f"open {c}", 5, [here, grasp, (("opened", c), False),
                                                 (("powered", c), False)],
                                [([], ("opened", c), True), ([], ("ajar", c), False)]))
            for why in ("opened", "ajar"):
                self.ops.append(_Op(f"close {c}", 5, [here, grasp, ((why, c), True)],
                                    [([], ("opened", c), False), ([], ("ajar", c), False)]))
        for d in p.of("device"):
            self.ops.append(_Op(f"turn-off {d}", 3, [(("robot-at", d), True), grasp,
                                                     (("turned-on", d), True)],
                                [([], ("turned-on", d), False)]))
        # Slot levels only where they are counted: an uncapped place has room
        # whatever its levels say, so nothing reads them (the translator's
        # relevance analysis drops them too, after grounding them).
        for x in sorted(self.movable):
            for side in ("left", "right"):
                free, hold = (f"{side}-free",), (f"holding-{side}", x)
                for c in sorted(self.at[x]):
                    if c not in self.containers:
                        continue
                    effects = [([], hold, True), ([], free, False), ([], ("at", x, c), False)]
                    effects += [([(("last-slot", c, k), True)], ("filled", c, k), False)
                                for k in self.levels if c in self.cap_levels]
                    self.ops.append(_Op(f"pick-{side} {x} {c}", 4,
                                        [(free, True), (("at", x, c), True),
                                         (("reachable", c), True), (("within-reach", x), True)],
                                        effects))
                for f in self.targets[x]:
                    effects = [([], hold, False), ([], free, True), ([], ("at", x, f), True)]
                    effects += [([(("next-slot", f, k), True)], ("filled", f, k), True)
                                for k in self.levels if f in self.cap_levels]
                    self.ops.append(_Op(f"put-{side} {x} {f}", 4,
                                        [(hold, True), (("robot-at", f), True),
                                         (("placeable", f), True), (("acceptable", x, f), True),
                                         (("room", f), True)], effects))
        # the slot rules the operators' effect conditions read
        wanted = {a for op in self.ops for conds, _, _ in op.effects for a, _ in conds}
        first = {k for (k,) in self.st["first-level"]}
        top = {k for (k,) in self.st["top-level"]}
        nxt = sorted(self.st["next"])
        for atom in sorted(wanted):
            pred, c, k = atom
            if pred == "next-slot":
                if k in first:
                    self.rule(atom, [(("filled", c, k), False)])
                for (j, kk) in nxt:
                    if kk == k:
                        self.rule(atom, [(("filled", c, k), False), (("filled", c, j), True)])
            else:
                if k in top:
                    self.rule(atom, [(("filled", c, k), True)])
                for (kk, j) in nxt:
                    if kk == k:
                        self.rule(atom, [(("filled", c, k), True), (("filled", c, j), False)])


def _relaxed_reachable(g: _Grounding, init: set[Atom]) -> set[Atom]:
    """Atoms true in some state of the relaxed task (negative conditions ignored)."""
    reached = set(init)
    waiting: dict[Atom, list[int]] = defaultdict(list)
    # jobs: (positive conditions, atoms made true)
    jobs: list[tuple[list[Atom], list[Atom]]] = []
    for head, body in g.rules:
        jobs.append(([a for a, pos in body if pos], [head]))
    for op in g.ops:
        pre = [a for a, pos in op.pre if pos]
        plain = [a for conds, a, pos in op.effects if pos and not conds]
        jobs.append((pre, plain))
        for conds, a, pos in op.effects:
            if pos and conds:
                jobs.append((pre + [c for c, cp in conds if cp], [a]))
    missing = []
    queue: list[Atom] = []
    for i, (conds, adds) in enumerate(jobs):
        need = {a for a in conds if a not in reached}
        missing.append(len(need))
        for a in need:
            waiting[a].append(i)
        if not need:
            for a in adds:
                if a not in reached:
                    reached.add(a)
                    queue.append(a)
    while queue:
        atom = queue.pop()
        for i in waiting.pop(atom, ()):
            missing[i] -= 1
            if missing[i] == 0:
                for a in jobs[i][1]:
                    if a not in reached:
                        reached.add(a)
                        queue.append(a)
    return reached


# ---------------------------------------------------------------- the SAS task


def sas_parts(domain_text: str, problem_text: str) -> SasParts:
    """The SAS task of a kitchen problem; raises Declined for anything else."""
    if domain_text not in _MIRRORED:
        if domain_digest(domain_text) != DOMAIN_DIGEST:
            raise Declined("the domain is not the one this module mirrors")
        _MIRRORED.add(domain_text)  # (every batch names the same view: tokenized once)
    p = _Problem(problem_text)
    g = _Grounding(p)
    init_fluents = {a for a in p.init if a[0] in FLUENTS}
    reached = _relaxed_reachable(g, init_fluents)

    # Fluents no reachable operator changes are constant; so are derived atoms
    # whose rules all fold away (false) or one of which folds to nothing (true).
    ops = [op for op in g.ops if all(a in reached for a, pos in op.pre if pos)]
    added, deleted = set(), set()
    for op in ops:
        for conds, a, pos in op.effects:
            if a in reached and all(c in reached for c, cp in conds if cp):
                (added if pos else deleted).add(a)
    changed = {a for a in added if a not in init_fluents} | deleted
    const: dict[Atom, bool] = {}

    def fold(lits: Iterable[Lit]) -> list[Lit] | None:
        """The literals that vary; None when one of them never holds."""
        out = []
        for a, pos in lits:
            if a in const:
                if const[a] != pos:
                    return None
                continue
            if a not in reached:
                if pos:
                    return None
                continue
            if a[0] in FLUENTS and a not in changed:
                if pos == (a in init_fluents):
                    continue
                return None
            out.append((a, pos))
        return out

    rules = [(h, b) for h, b in g.rules if h in reached]
    while True:
        kept_rules = []
        true_heads = set()
        for head, body in rules:
            if head in const:
                continue
            lits = fold(body)
            if lits is None:
                continue
            if not lits:
                true_heads.add(head)
            kept_rules.append((head, lits))
        live = {h for h, _ in kept_rules}
        false_heads = {h for h, _ in rules if h not in const and h not in live}
        if not true_heads and not false_heads:
            rules = kept_rules
            break
        for h in true_heads:
            const[h] = True
        for h in false_heads:
            const[h] = False
        rules = [(h, b) for h, b in kept_rules if h not in const]
    live_heads = {h for h, _ in rules}
    for atom in {head for head, _ in g.rules}:
        if atom not in const and atom not in live_heads:
            const[atom] = False

    goal = fold((a, True) for a in p.goal)
    if goal is None:
        raise Declined("the goal cannot hold (left to the translator)")
    ground_ops: list[tuple[_Op, list[Lit], list[tuple[list[Lit], Atom, bool]]]] = []
    for op in ops:
        pre = fold(op.pre)
        if pre is None:
            continue
        effects = []
        for conds, atom, pos in op.effects:
            if atom not in changed:
                continue  # (a fact it cannot change)
            c = fold(conds)
            if c is None:
                continue
            effects.append((c, atom, pos))
        ground_ops.append((op, pre, effects))

    # Relevance: what the goal depends on, through preconditions, effect
    # conditions and axiom bodies.
    needed: set[Atom] = {a for a, _ in goal}
    by_head: dict[Atom, list[list[Lit]]] = defaultdict(list)
    for head, body in rules:
        by_head[head].append(body)
    writers: dict[Atom, list[tuple[list[Lit], list[Lit]]]] = defaultdict(list)
    for _op, pre, effects in ground_ops:
        for conds, atom, _ in effects:
            writers[atom].append((pre, conds))
    group_of = _groups(g, changed, init_fluents)
    stack = list(needed)
    while stack:
        atom = stack.pop()
        family = group_of.get(atom, [atom])
        for member in family:
            if member not in needed:
                needed.add(member)
                stack.append(member)
        for body in by_head.get(atom, ()):
            for a, _ in body:
                if a not in needed:
                    needed.add(a)
                    stack.append(a)
        for pre, conds in writers.get(atom, ()):
            for a, _ in (*pre, *conds):
                if a not in needed:
                    needed.add(a)
                    stack.append(a)

    return _parts(g, rules, ground_ops, goal, needed, group_of, init_fluents)


def _groups(g: _Grounding, changed: set[Atom], init: set[Atom]) -> dict[Atom, list[Atom]]:
    """Exactly-one groups: where each movable item is (a place or a hand), and
    where the robot is. Each becomes one multi-valued variable."""
    out: dict[Atom, list[Atom]] = {}
    candidates: list[list[Atom]] = []
    for x in sorted(g.movable):
        atoms = [("at", x, c) for c in sorted(g.at[x])]
        candidates.append([*atoms, ("holding-left", x), ("holding-right", x)])
    candidates.append([("robot-at", f) for f in g.fixtures])
    for atoms in candidates:
        live = [a for a in atoms if a in changed]
        if len(live) < 2 or sum(a in init for a in live) != 1:
            continue
        if any(a in init for a in atoms if a not in changed):
            continue  # (one of them true for good: the others never are)
        live = sorted(live, key=_name)
        for a in live:
            out[a] = live
    return out


def _name(atom: Atom) -> str:
    return f"{atom[0]}({', '.join(atom[1:])})"


@dataclasses.dataclass
class SasParts:
    """A SAS task's parts, in the shapes of the translator's `sas_tasks` classes
    (the warm worker builds those from them, to order the variables as the
    translator does; `format_sas` writes them as they are)."""

    ranges: list[int]
    layers: list[int]
    value_names: list[list[str]]
    mutexes: list[list[tuple[int, int]]]
    init: list[int]
    goal: list[tuple[int, int]]
    # (name, prevail, pre_post as (var, pre, post, conditions), cost)
    operators: list[tuple[str, list[tuple[int, int]],
                          list[tuple[int, int, int, list[tuple[int, int]]]], int]]
    axioms: list[tuple[list[tuple[int, int]], tuple[int, int]]]  # (condition, (var, value))


def _parts(g: _Grounding, rules, ground_ops, goal, needed, group_of,
           init: set[Atom]) -> SasParts:
    var_of: dict[Atom, tuple[int, int]] = {}
    variables: list[tuple[int, list[str]]] = []  # (axiom layer, value names)
    derived = {h for h, _ in rules} & needed
    layer = _layers(rules, derived)
    seen_groups: set[int] = set()
    fluent_atoms = sorted((a for a in needed if a not in derived and a[0] in FLUENTS), key=_name)
    for atom in fluent_atoms:
        if atom in var_of:
            continue
        if atom in group_of:
            members = group_of[atom]
            if id(members) in seen_groups:
                continue
            seen_groups.add(id(members))
            index = len(variables)
            variables.append((-1, [f"Atom {_name(a)}" for a in members]))
            for i, a in enumerate(members):
                var_of[a] = (index, i)
            continue
        index = len(variables)
        variables.append((-1, [f"Atom {_name(atom)}", f"NegatedAtom {_name(atom)}"]))
        var_of[atom] = (index, 0)
    for atom in sorted(derived, key=_name):
        index = len(variables)
        variables.append((layer[atom], [f"Atom {_name(atom)}", f"NegatedAtom {_name(atom)}"]))
        var_of[atom] = (index, 0)

    def lit(a: Atom, pos: bool) -> tuple[int, int] | None:
        """(variable, value) for a literal; None for a negative group literal."""
        var, val = var_of[a]
        if pos:
            return var, val
        if a in group_of:
            return None
        return var, 1

    mutexes = []
    for side in ("left", "right"):
        facts = [(f"{side}-free",)] + [(f"holding-{side}", x) for x in sorted(g.movable)]
        pairs = sorted(var_of[a] for a in facts if a in var_of)
        if len(pairs) > 1:
            mutexes.append(pairs)
    state = [len(names) - 1 if lay >= 0 else None for lay, names in variables]
    for atom, (var, val) in var_of.items():
        if atom in derived:
            continue
        if atom in group_of:
            if atom in init:
                state[var] = val
        else:
            state[var] = 0 if atom in init else 1
    if None in state:
        raise Declined("a multi-valued variable none of whose facts holds")
    goal_pairs = sorted({pair for a, pos in goal if (pair := lit(a, pos)) is not None})
    operators = []
    for op, pre, effects in ground_ops:
        written = _operator(op, pre, effects, var_of, group_of, lit, needed)
        if written is not None:
            operators.append(written)
    operators.sort(key=lambda o: o[0])
    axioms = []
    for head, body in rules:
        if head not in derived:
            continue
        pairs = {lit(a, pos) for a, pos in body}
        if None in pairs:
            raise Declined(f"{_name(head)}: a negative condition on a multi-valued fact")
        axioms.append((sorted(pairs), (var_of[head][0], 0)))
    return SasParts([len(n) for _, n in variables], [lay for lay, _ in variables],
                    [n for _, n in variables], mutexes, state, goal_pairs, operators, axioms)


def format_sas(parts: SasParts) -> str:
    """The parts as an `output.sas` text, variables in the parts' order."""
    out = ["begin_version", "3", "end_version", "begin_metric", "1", "end_metric",
           str(len(parts.ranges))]
    for i, (lay, names) in enumerate(zip(parts.layers, parts.value_names, strict=True)):
        out += ["begin_variable", f"var{i}", str(lay), str(len(names)), *names, "end_variable"]
    out.append(str(len(parts.mutexes)))
    for pairs in parts.mutexes:
        out += ["begin_mutex_group", str(len(pairs)), *(f"{v} {val}" for v, val in pairs),
                "end_mutex_group"]
    out += ["begin_state", *map(str, parts.init), "end_state"]
    out += ["begin_goal", str(len(parts.goal)), *(f"{v} {val}" for v, val in parts.goal),
            "end_goal", str(len(parts.operators))]
    for name, prevail, pre_post, cost in parts.operators:
        out += ["begin_operator", name, str(len(prevail)), *(f"{v} {x}" for v, x in prevail),
                str(len(pre_post))]
        for var, pre, post, conds in pre_post:
            out.append(" ".join([str(len(conds)), *(f"{v} {x}" for v, x in conds),
                                 str(var), str(pre), str(post)]))
        out += [str(cost), "end_operator"]
    out.append(str(len(parts.axioms)))
    for conds, (var, val) in parts.axioms:
        out += ["begin_rule", str(len(conds)), *(f"{v} {x}" for v, x in conds),
                f"{var} {1 - val} {val}", "end_rule"]
    return "\n".join(out) + "\n"


def _operator(op: _Op, pre: list[Lit], effects, var_of, group_of, lit, needed):
    """(name, prevail, pre_post, cost), or None when it changes nothing needed or
    can never apply."""
    if not any(atom in needed for _, atom, _ in effects):
        return None  # (changes nothing the goal depends on)
    prevail: dict[int, int] = {}
    for a, pos in pre:
        pair = lit(a, pos)
        if pair is None:
            raise Declined(f"{op.name}: a negative precondition on a multi-valued fact")
        var, val = pair
        if prevail.get(var, val) != val:
            return None  # (two values at once: never applicable)
        prevail[var] = val
    posts: dict[tuple[tuple[tuple[int, int], ...], int], int] = {}
    order: list[tuple[tuple[tuple[int, int], ...], int]] = []
    deletes: list[tuple[tuple[tuple[int, int], ...], Atom]] = []
    for conds, atom, pos in effects:
        if atom not in var_of or atom not in needed:
            continue
        cond_pairs = []
        for c, cp in conds:
            pair = lit(c, cp)
            if pair is None:
                raise Declined(f"{op.name}: a negative condition on a multi-valued fact")
            cond_pairs.append(pair)
        key_conds = tuple(sorted(cond_pairs))
        if not pos and atom in group_of:
            deletes.append((key_conds, atom))
            continue
        var, val = var_of[atom] if pos else (var_of[atom][0], 1)
        key = (key_conds, var)
        if key in posts and posts[key] != val:
            if pos:
                posts[key] = val  # (add after delete: the add wins, as in PDDL)
            continue
        if key not in posts:
            order.append(key)
        posts[key] = val
    for key_conds, atom in deletes:
        var, _ = var_of[atom]
        if (key_conds, var) not in posts:
            # a multi-valued fact deleted without another of its values set: this
            # domain never does it (pick and put move an item, navigate the robot)
            raise Declined(f"{op.name}: deletes {_name(atom)} alone")
    pre_post = []
    touched = set()
    for key in order:
        key_conds, var = key
        val = posts[key]
        before = prevail.get(var, -1)
        if before == val and not key_conds:
            continue  # (sets what it requires)
        touched.add(var)
        pre_post.append((var, before, val, list(key_conds)))
    if not pre_post:
        return None
    prevails = sorted((v, x) for v, x in prevail.items() if v not in touched)
    return op.name, prevails, sorted(pre_post), op.cost


def _layers(rules, derived: set[Atom]) -> dict[Atom, int]:
    """Axiom layers: a rule's head in no lower layer than its positive derived
    conditions, and above its negative ones (the domain is stratified)."""
    layer = dict.fromkeys(derived, 0)
    limit = len(derived) + 1
    changed = True
    while changed:
        changed = False
        for head, body in rules:
            if head not in layer:
                continue
            for a, pos in body:
                if a in layer:
                    want = layer[a] + (0 if pos else 1)
                    if layer[head] < want:
                        layer[head] = want
                        changed = True
                        if want > limit:
                            raise Declined("axioms not stratified")
    return layer


def sas_text(domain_text: str, problem_text: str) -> str:
    """`sas_parts` as a text, variables in this module's order."""
    return format_sas(sas_parts(domain_text, problem_text))
