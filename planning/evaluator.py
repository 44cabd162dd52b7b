"""The domain's own formulas, evaluated in Python.

The verifier must not keep a second copy of the safety rules, so this module
reads the domain with the `pddl` library and evaluates its `:derived`
predicates (and, or, not, imply, exists, forall, =, atoms; typed variables)
to a least fixpoint over a set of ground facts, stratum by stratum, exactly as
a planner would. Action preconditions and effects are evaluated the same way,
so a plan can be replayed step by step.

Evaluation is closed-world: an atom not in the facts is false. Derived
predicates are grouped into strongly connected components of their dependency
graph; a negative dependency inside a component (non-stratifiable negation)
is rejected when the evaluator is built.
"""

from __future__ import annotations

import functools
import itertools
import re
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any, TypeVar

from pddl.action import Action
from pddl.core import Domain
from pddl.logic.base import (
    And,
    ExistsCondition,
    ForallCondition,
    Formula,
    Imply,
    Not,
    Or,
)
from pddl.logic.effects import Forall as ForallEffect
from pddl.logic.effects import When
from pddl.logic.functions import Increase, NumericFunction, NumericValue
from pddl.logic.predicates import EqualTo, Predicate
from pddl.logic.terms import Constant, Term, Variable

from planning.domain import DOMAIN_PATH, load_domain, type_parents
from planning.errors import DomainError
from planning.problem import Atom

Binding = dict[str, str]  # variable name (without "?") -> object name
CostTable = Mapping[tuple[str, ...], int]  # ground function term -> value
_Rule = tuple[tuple[Variable, ...], Formula]
_T = TypeVar("_T")


class _Facts:
    """A set of ground atoms indexed by predicate and by (predicate, position, value)."""

    def __init__(self, atoms: Iterable[Atom] = ()) -> None:
        self.atoms: set[Atom] = set()
        self._by_pred: dict[str, set[tuple[str, ...]]] = {}
        self._by_arg: dict[tuple[str, int, str], list[tuple[str, ...]]] = {}
        for atom in atoms:
            self.add(atom)

    def add(self, atom: Atom) -> bool:
        if atom in self.atoms:
            return False
        self.atoms.add(atom)
        args = atom[1:]
        self._by_pred.setdefault(atom[0], set()).add(args)
        for i, value in enumerate(args):
            self._by_arg.setdefault((atom[0], i, value), []).append(args)
        return True

    def discard(self, atom: Atom) -> None:
        if atom not in self.atoms:
            return
        self.atoms.discard(atom)
        args = atom[1:]
        self._by_pred[atom[0]].discard(args)
        for i, value in enumerate(args):
            self._by_arg[(atom[0], i, value)].remove(args)

    def match(self, pred: str, pattern: tuple[str | None, ...]) -> Iterable[tuple[str, ...]]:
        """Argument tuples of `pred` facts agreeing with the bound (non-None) positions."""
        bound = [(i, v) for i, v in enumerate(pattern) if v is not None]
        if not bound:
            return self._by_pred.get(pred, ())
        i, v = bound[0]
        candidates = self._by_arg.get((pred, i, v), ())
        rest = bound[1:]
        return [c for c in candidates if len(c) == len(pattern) and all(c[j] == w for j, w in rest)]


class _Objects:
    """The objects of one problem, by type (a type includes its subtypes)."""

    def __init__(self, objects: Mapping[str, str], parents: Mapping[str, str]) -> None:
        self._type_of = dict(objects)
        self._ancestors: dict[str, frozenset[str]] = {}
        for typ in set(objects.values()):
            chain = [typ]
            while chain[-1] != "object":
                if chain[-1] not in parents:
                    raise DomainError(f"type {chain[-1]!r} is not declared in the domain")
                chain.append(parents[chain[-1]])
            self._ancestors[typ] = frozenset(chain)
        self._of_type: dict[frozenset[str], tuple[str, ...]] = {}

    def has_type(self, obj: str, tags: frozenset[str]) -> bool:
        typ = self._type_of.get(obj)
        if typ is None:
            return False
        return not tags or bool(tags & self._ancestors[typ])

    def of_type(self, tags: frozenset[str]) -> tuple[str, ...]:
        if tags not in self._of_type:
            self._of_type[tags] = tuple(sorted(o for o in self._type_of if self.has_type(o, tags)))
        return self._of_type[tags]


def _per_object(compute: Callable[[Any], _T]) -> Callable[[Any], _T]:
    """`compute`, answered once per object. What the evaluator reads of a formula
    again and again (its variables' names and types, a conjunction's parts, a
    predicate's name and terms) is kept: the domain's formulas live as long as
    their evaluator, and recomputing these through the `pddl` objects was half
    of judging a 400-item kitchen (measured). Keyed by id (hashing a formula
    walks it), holding the object so that the id stays its own."""
    table: dict[int, tuple[object, _T]] = {}

    @functools.wraps(compute)
    def once(obj: Any) -> _T:
        hit = table.get(id(obj))
        if hit is None:
            hit = table[id(obj)] = (obj, compute(obj))
        return hit[1]

    return once


@_per_object
def _tags(var: Variable) -> frozenset[str]:
    return frozenset(str(t) for t in var.type_tags)


@_per_object
def _name(term: Any) -> str:
    """A variable's or constant's name, as a plain string."""
    return str(term.name)


@_per_object
def _atom_form(f: Predicate) -> tuple[str, tuple[tuple[bool, str], ...]]:
    """A predicate's name and, per term, (is a variable, its name)."""
    return str(f.name), tuple((isinstance(t, Variable), _name(t)) for t in f.terms)


@_per_object
def _sorted_variables(f: Any) -> tuple[Variable, ...]:
    """A quantifier's variables, by name (the order every binding uses)."""
    return tuple(sorted(f.variables, key=_name))


@_per_object
def _flatten_and(formula: Formula) -> list[Formula]:
    """The conjuncts of `formula` (itself when not a conjunction); do not mutate."""
    return _flatten(formula)


def _flatten(formula: Formula) -> list[Formula]:
    if isinstance(formula, And):
        out: list[Formula] = []
        for op in formula.operands:
            out += _flatten(op)
        return out
    return [formula]


@_per_object
def _variables(formula: object) -> frozenset[str]:
    """Names of the variables occurring free or bound in `formula`."""
    return frozenset(_variables_of(formula))


def _variables_of(formula: object) -> set[str]:
    if isinstance(formula, Predicate):
        return {str(t.name) for t in formula.terms if isinstance(t, Variable)}
    if isinstance(formula, EqualTo):
        return {str(t.name) for t in (formula.left, formula.right) if isinstance(t, Variable)}
    if isinstance(formula, Not):
        return _variables(formula.argument)
    if isinstance(formula, And | Or | Imply):
        return set().union(*(_variables(op) for op in formula.operands))
    if isinstance(formula, ExistsCondition | ForallCondition):
        return _variables(formula.condition) | {str(v.name) for v in formula.variables}
    raise DomainError(f"unsupported formula {formula!r}")


_VAR = re.compile(r"\?([A-Za-z][\w-]*)")


def ground_str(formula: object, binding: Binding) -> str:
    """`formula` as PDDL text with its bound variables replaced by their values."""
    return _VAR.sub(lambda m: binding.get(m.group(1), m.group(0)), str(formula))


class _Query:
    """Evaluation of formulas over one set of facts and one problem's objects."""

    def __init__(self, facts: _Facts, objects: _Objects, lazy: _Lazy | None = None) -> None:
        self.facts = facts
        self.objects = objects
        self.lazy = lazy  # derived atoms decided on demand (else: they are in `facts`)

    def value(self, term: Term, b: Binding) -> str:
        if isinstance(term, Constant):
            return _name(term)
        return b[_name(term)]

    def holds(self, f: object, b: Binding) -> bool:
        if isinstance(f, Predicate):
            head, terms = _atom_form(f)
            atom = (head, *(b[n] if var else n for var, n in terms))
            if self.lazy is not None and head in self.lazy.rules:
                return self.lazy.derived(atom)
            return atom in self.facts.atoms
        if isinstance(f, EqualTo):
            return self.value(f.left, b) == self.value(f.right, b)
        if isinstance(f, Not):
            return not self.holds(f.argument, b)
        if isinstance(f, And):
            return all(self.holds(op, b) for op in f.operands)
        if isinstance(f, Or):
            return any(self.holds(op, b) for op in f.operands)
        if isinstance(f, Imply):
            antecedent, consequent = f.operands
            return not self.holds(antecedent, b) or self.holds(consequent, b)
        if isinstance(f, ExistsCondition):
            free = _sorted_variables(f)
            return next(self.solve(free, f.condition, self._unshadow(b, free)), None) is not None
        if isinstance(f, ForallCondition):
            free = _sorted_variables(f)
            outer = self._unshadow(b, free)
            return all(self.holds(f.condition, nb) for nb in self._enumerate(free, outer))
        raise DomainError(f"cannot evaluate {f!r}")

    @staticmethod
    def _unshadow(b: Binding, free: tuple[Variable, ...]) -> Binding:
        names = {_name(v) for v in free}
        if not names.intersection(b):
            return b
        return {k: v for k, v in b.items() if k not in names}

    def _enumerate(self, free: tuple[Variable, ...], b: Binding) -> Iterator[Binding]:
        if not free:
            yield dict(b)
            return
        domains = [self.objects.of_type(_tags(v)) for v in free]
        names = [_name(v) for v in free]
        for values in itertools.product(*domains):
            nb = dict(b)
            nb.update(zip(names, values, strict=True))
            yield nb

    def solve(self, free: tuple[Variable, ...], f: object, b: Binding) -> Iterator[Binding]:
        """Bindings extending `b` to every variable in `free` (typed) under which `f` holds.

        Positive atoms and equalities bind variables from the fact index
        instead of enumerating objects; bindings may repeat (callers dedupe).
        """
        if not free:
            if self.holds(f, b):
                yield b
            return
        if isinstance(f, Or):
            for op in f.operands:
                yield from self.solve(free, op, b)
            return
        if isinstance(f, ExistsCondition):
            inner = _sorted_variables(f)
            free_names = {_name(v) for v in free}
            if any(_name(v) in free_names or _name(v) in b for v in inner):
                yield from self._filter(free, f, b)  # shadowed names: no clever binding
                return
            keep = set(b) | free_names
            seen: set[tuple[tuple[str, str], ...]] = set()
            for sol in self.solve(free + inner, f.condition, b):
                projected = {k: v for k, v in sol.items() if k in keep}
                key = tuple(sorted(projected.items()))
                if key not in seen:
                    seen.add(key)
                    yield projected
            return
        if isinstance(f, Predicate):
            yield from self._solve_atom(free, f, b)
            return
        if isinstance(f, EqualTo):
            yield from self._solve_equal(free, f, b)
            return
        if isinstance(f, And):
            yield from self._solve_and(free, _flatten_and(f), b)
            return
        yield from self._filter(free, f, b)

    def _filter(self, free: tuple[Variable, ...], f: object, b: Binding) -> Iterator[Binding]:
        for nb in self._enumerate(free, b):
            if self.holds(f, nb):
                yield nb

    def _solve_atom(
        self, free: tuple[Variable, ...], f: Predicate, b: Binding
    ) -> Iterator[Binding]:
        free_names = {_name(v): v for v in free}
        head, terms = _atom_form(f)
        mentioned = _variables(f)
        if self.lazy is not None and head in self.lazy.rules:
            # not materialised: enumerate its variables and decide each atom
            mine = tuple(v for n, v in free_names.items() if n in mentioned)
            rest_vars = tuple(v for v in free if v not in mine)
            for nb in self._enumerate(mine, b):
                if self.holds(f, nb):
                    yield from self._enumerate(rest_vars, nb)
            return
        pattern = tuple(None if var and n in free_names else (b[n] if var else n)
                        for var, n in terms)
        # the positions that bind a free variable, with the type it must have
        binds = [(i, n, _tags(free_names[n])) for i, (var, n) in enumerate(terms)
                 if var and n in free_names]
        rest = tuple(v for n, v in free_names.items() if n not in mentioned)
        has_type = self.objects.has_type
        for args in self.facts.match(head, pattern):
            nb = dict(b)
            ok = True
            for i, name, tags in binds:
                value = args[i]
                if nb.get(name, value) != value or not has_type(value, tags):
                    ok = False
                    break
                nb[name] = value
            if ok:
                if rest:
                    yield from self._enumerate(rest, nb)
                else:
                    yield nb

    def _solve_equal(self, free: tuple[Variable, ...], f: EqualTo, b: Binding) -> Iterator[Binding]:
        free_names = {_name(v): v for v in free}
        sides = [f.left, f.right]
        unbound = [t for t in sides if isinstance(t, Variable) and _name(t) in free_names]
        if len(unbound) == 2 and _name(unbound[0]) != _name(unbound[1]):
            # (= ?x ?p), both free: one value for both, of both types (linear, where
            # enumerating the pairs is quadratic in the objects).
            first, second = (free_names[_name(t)] for t in unbound)
            rest = tuple(v for v in free if v is not first and v is not second)
            for value in self.objects.of_type(_tags(first)):
                if self.objects.has_type(value, _tags(second)):
                    nb = dict(b)
                    nb[_name(first)] = value
                    nb[_name(second)] = value
                    yield from self._enumerate(rest, nb)
            return
        if len(unbound) != 1:
            yield from self._filter(free, f, b)
            return
        var = free_names[_name(unbound[0])]
        other = sides[1] if sides[0] is unbound[0] else sides[0]
        value = self.value(other, b)
        if self.objects.has_type(value, _tags(var)):
            nb = dict(b)
            nb[_name(var)] = value
            yield from self._enumerate(tuple(v for v in free if v is not var), nb)

    def _solve_and(
        self, free: tuple[Variable, ...], conjuncts: list[Formula], b: Binding
    ) -> Iterator[Binding]:
        if not free:
            if all(self.holds(c, b) for c in conjuncts):
                yield b
            return
        names = {_name(v) for v in free}
        pick = self._generator(conjuncts, names,
                               self.lazy.rules if self.lazy is not None else None)
        if pick is None:
            # Nothing binds a variable cheaply: enumerate one and go on.
            first, rest_free = free[0], free[1:]
            for nb in self._enumerate((first,), b):
                yield from self._solve_and(rest_free, conjuncts, nb)
            return
        gen = conjuncts[pick]
        others = conjuncts[:pick] + conjuncts[pick + 1 :]
        gen_free = tuple(v for v in free if _name(v) in _variables(gen))
        rest_free = tuple(v for v in free if _name(v) not in _variables(gen))
        for nb in self.solve(gen_free, gen, b):
            yield from self._solve_and(rest_free, others, nb)

    @staticmethod
    def _generator(conjuncts: list[Formula], free: set[str],
                   lazy: Mapping[str, object] | None = None) -> int | None:
        """The conjunct best used to bind free variables: an atom, an equality, then a
        quantifier or disjunction; None when only negative or universal parts mention them.
        A derived atom decided on demand (`lazy`) binds last: it enumerates."""
        ranked: list[tuple[int, int]] = []
        for i, c in enumerate(conjuncts):
            if not (_variables(c) & free):
                continue
            if isinstance(c, Predicate):
                ranked.append((3 if lazy is not None and _atom_form(c)[0] in lazy else 0, i))
            elif isinstance(c, EqualTo):
                ranked.append((1, i))
            elif isinstance(c, ExistsCondition | Or):
                ranked.append((2, i))
        return min(ranked)[1] if ranked else None


class _Cyclic(Exception):
    """A derived atom needed itself (facts with a cycle, e.g. two things each in the
    other): demand-driven evaluation cannot decide it, the fixpoint can."""


class _Lazy:
    """Derived atoms decided one at a time, top-down from the rules, memoised.

    A plan step or a goal needs a few derived atoms about a few objects; closing
    every derived predicate over every object to read them cost most of a plan
    check. Stratified rules without a cycle through the facts give the same
    truth values top-down as the least fixpoint; an atom that needs itself
    raises `_Cyclic`, and the caller falls back to the fixpoint."""

    def __init__(self, rules: Mapping[str, list[_Rule]], facts: _Facts,
                 objects: _Objects) -> None:
        self.rules = rules
        self.objects = objects
        self.query = _Query(facts, objects, self)
        self._memo: dict[Atom, bool] = {}
        self._busy: set[Atom] = set()

    def derived(self, atom: Atom) -> bool:
        hit = self._memo.get(atom)
        if hit is not None:
            return hit
        if atom in self._busy:
            raise _Cyclic(atom)
        self._busy.add(atom)
        try:
            result = any(self._rule_holds(params, body, atom[1:])
                         for params, body in self.rules[atom[0]])
        finally:
            self._busy.discard(atom)
        self._memo[atom] = result
        return result

    def _rule_holds(self, params: tuple[Variable, ...], body: Formula,
                    args: tuple[str, ...]) -> bool:
        if len(params) != len(args):
            return False
        b: Binding = {}
        for p, value in zip(params, args, strict=True):
            if not self.objects.has_type(value, _tags(p)):
                return False  # the fixpoint binds each parameter within its type
            b[_name(p)] = value
        return self.query.holds(body, b)


def _dependencies(f: object, positive: bool, out: set[tuple[str, bool]]) -> None:
    if isinstance(f, Predicate):
        out.add((str(f.name), positive))
    elif isinstance(f, EqualTo):
        return
    elif isinstance(f, Not):
        _dependencies(f.argument, not positive, out)
    elif isinstance(f, Imply):
        antecedent, consequent = f.operands
        _dependencies(antecedent, not positive, out)
        _dependencies(consequent, positive, out)
    elif isinstance(f, And | Or):
        for op in f.operands:
            _dependencies(op, positive, out)
    elif isinstance(f, ExistsCondition | ForallCondition):
        _dependencies(f.condition, positive, out)
    else:
        raise DomainError(f"unsupported formula {f!r}")


def _effect_dependencies(eff: object, out: set[tuple[str, bool]]) -> None:
    """The predicates the conditions of conditional effects mention."""
    if isinstance(eff, And):
        for op in eff.operands:
            _effect_dependencies(op, out)
    elif isinstance(eff, When):
        _dependencies(eff.condition, True, out)
        _effect_dependencies(eff.effect, out)
    elif isinstance(eff, ForallEffect):
        _effect_dependencies(eff.effect, out)


def _components(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components (Tarjan), dependencies before dependents."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(graph[node]):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            comp = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                comp.append(top)
                if top == node:
                    break
            out.append(sorted(comp))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return out


class Evaluator:
    """A domain's derived predicates and actions, ready to evaluate on facts.

    Built once per domain (see `evaluator`); immutable afterwards, so one
    instance serves every thread.
    """

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self._parents = type_parents(domain)
        self.rules: dict[str, list[_Rule]] = {}
        for dp in domain.derived_predicates:
            head = dp.predicate
            params = tuple(t for t in head.terms if isinstance(t, Variable))
            self.rules.setdefault(str(head.name), []).append((params, dp.condition))
        self.actions: dict[str, Action] = {str(a.name): a for a in domain.actions}
        self.constants = {
            str(c.name): sorted(str(t) for t in c.type_tags) for c in domain.constants
        }
        self.components, self._recursive = self._stratify()
        # top-down evaluation reads a head's arguments as its parameters
        self._lazy_ok = all(len(dp.predicate.terms) == len({str(t.name) for t in dp.predicate.terms
                                                               if isinstance(t, Variable)})
                            for dp in domain.derived_predicates)
        self._needed_cache: dict[frozenset[str], frozenset[str]] = {}
        self._derived = frozenset(self.rules)

    @property
    def derived_predicates(self) -> frozenset[str]:
        return self._derived

    def basic_facts(self, facts: Iterable[Atom]) -> frozenset[Atom]:
        """`facts` without derived atoms; `facts` itself when it is a frozenset that
        has none (a mapped init: 34,000 facts at 400 items, copied on every
        judgement before, measured 18 ms a copy)."""
        derived = self._derived
        kept = [a for a in facts if a[0] not in derived]
        if isinstance(facts, frozenset) and len(kept) == len(facts):
            return facts
        return frozenset(kept)

    def _stratify(self) -> tuple[list[list[str]], list[bool]]:
        """Components in evaluation order, and whether each is recursive."""
        deps: dict[str, set[tuple[str, bool]]] = {}
        for head, rules in self.rules.items():
            deps[head] = set()
            for _, body in rules:
                _dependencies(body, True, deps[head])
        graph = {h: {p for p, _ in d if p in self.rules} for h, d in deps.items()}
        self._graph = graph
        components = _components(graph)
        for comp in components:
            members = set(comp)
            for head in comp:
                negative = sorted(p for p, pos in deps[head] if not pos and p in members)
                if negative:
                    raise DomainError(
                        f"derived predicate {head} depends negatively on {negative[0]} "
                        "within its own recursion: not stratifiable"
                    )
        recursive = [len(c) > 1 or c[0] in graph[c[0]] for c in components]
        return components, recursive

    def _objects(self, objects: Mapping[str, str]) -> _Objects:
        merged = dict(objects)
        for name, tags in self.constants.items():
            merged.setdefault(name, tags[0] if tags else "object")
        return _Objects(merged, self._parents)

    def needed(self, predicates: Iterable[str]) -> frozenset[str]:
        """The derived predicates that deciding `predicates` needs (themselves included)."""
        key = frozenset(p for p in predicates if p in self.rules)
        if key not in self._needed_cache:
            seen: set[str] = set()
            todo = list(key)
            while todo:
                head = todo.pop()
                if head not in seen:
                    seen.add(head)
                    todo += self._graph.get(head, ())
            self._needed_cache[key] = frozenset(seen)
        return self._needed_cache[key]

    def _action_needs(self, action: Action) -> frozenset[str]:
        out: set[tuple[str, bool]] = set()
        if action.precondition is not None:
            _dependencies(action.precondition, True, out)
        _effect_dependencies(action.effect, out)
        return self.needed(p for p, _ in out)

    def _close(self, facts: _Facts, objects: _Objects, only: frozenset[str] | None = None) -> None:
        query = _Query(facts, objects)
        for comp, recursive in zip(self.components, self._recursive, strict=True):
            if only is not None and not only.intersection(comp):
                continue
            while True:
                new: list[Atom] = []
                for head in comp:
                    for params, body in self.rules[head]:
                        names = [_name(p) for p in params]
                        for b in query.solve(params, body, {}):
                            atom = (head, *(b[n] for n in names))
                            if atom not in facts.atoms:
                                new.append(atom)
                added = [a for a in new if facts.add(a)]
                if not added or not recursive:
                    break

    def closure(
        self,
        facts: Iterable[Atom],
        objects: Mapping[str, str],
        only: Iterable[str] | None = None,
    ) -> frozenset[Atom]:
        """`facts` (basic atoms; derived ones given are ignored) plus every derived
        atom, or (with `only`) the derived atoms of those predicates and what they need."""
        needed = None if only is None else self.needed(only)
        return frozenset(self._closed(facts, self._objects(objects), needed).atoms)

    def decide(self, atoms: Iterable[Atom], facts: Iterable[Atom],
               objects: Mapping[str, str]) -> frozenset[Atom]:
        """Which of `atoms` (basic or derived, ground) hold in the state `facts`: each
        decided from what it needs only, not from the closure of the whole state."""
        basic = [a for a in facts if a[0] not in self.rules]
        atoms = list(atoms)
        objs = self._objects(objects)
        index = _Facts(basic)
        if self._lazy_ok:
            lazy = _Lazy(self.rules, index, objs)
            try:
                return frozenset(a for a in atoms if (lazy.derived(a) if a[0] in self.rules
                                                      else a in index.atoms))
            except _Cyclic:
                pass
        closed = self._closed(basic, objs, self.needed(a[0] for a in atoms)).atoms
        return frozenset(a for a in atoms if a in closed)

    def holds(self, atom: Atom, facts: Iterable[Atom], objects: Mapping[str, str]) -> bool:
        """Whether a ground atom (basic or derived) holds in the state `facts`."""
        return atom in self.closure(facts, objects)

    def _bind(self, name: str, args: tuple[str, ...], objects: _Objects) -> tuple[Action, Binding]:
        action = self.actions.get(name)
        if action is None:
            raise ValueError(f"unknown action {name!r}")
        params = action.parameters
        if len(params) != len(args):
            raise ValueError(f"{name} takes {len(params)} arguments, got {len(args)}")
        binding: Binding = {}
        for p, value in zip(params, args, strict=True):
            if not objects.has_type(value, _tags(p)):
                wanted = " or ".join(sorted(_tags(p))) or "object"
                raise ValueError(f"argument ?{p.name}={value} is not a {wanted}")
            binding[str(p.name)] = value
        return action, binding

    def _closed(
        self, facts: Iterable[Atom], objects: _Objects, only: frozenset[str] | None = None
    ) -> _Facts:
        state = _Facts(a for a in facts if a[0] not in self.rules)
        self._close(state, objects, only)
        return state

    @staticmethod
    def _unmet(action: Action, binding: Binding, query: _Query) -> list[str]:
        if action.precondition is None:
            return []
        return [
            ground_str(c, binding)
            for c in _flatten_and(action.precondition)
            if not query.holds(c, binding)
        ]

    def unmet_preconditions(
        self, name: str, args: tuple[str, ...], facts: Iterable[Atom], objects: Mapping[str, str]
    ) -> list[str]:
        """The precondition conjuncts of `(name args...)` that do not hold, ground;
        empty when the action is applicable. Raises ValueError for a bad action."""
        objs = self._objects(objects)
        action, binding = self._bind(name, args, objs)
        basic = [a for a in facts if a[0] not in self.rules]
        if self._lazy_ok:
            try:
                return self._unmet(action, binding, _Lazy(self.rules, _Facts(basic), objs).query)
            except _Cyclic:
                pass
        closed = self._closed(basic, objs, self._action_needs(action))
        return self._unmet(action, binding, _Query(closed, objs))

    def apply(
        self, name: str, args: tuple[str, ...], facts: Iterable[Atom], objects: Mapping[str, str]
    ) -> frozenset[Atom]:
        """The basic facts after applying `(name args...)`; raises ValueError, naming the
        unmet preconditions, when it is not applicable."""
        basic = frozenset(a for a in facts if a[0] not in self.rules)
        objs = self._objects(objects)
        action, binding = self._bind(name, args, objs)
        adds, dels = self._step(action, binding, _Facts(basic), objs)
        return frozenset((basic - dels) | adds)

    def replay(self, steps: Iterable[tuple[str, tuple[str, ...]]], facts: Iterable[Atom],
               objects: Mapping[str, str]) -> Iterator[tuple[set[Atom], set[Atom]]]:
        """What each step adds and deletes (the facts it changes), applying them in
        turn from `facts` as `apply` would, on one index of the state kept up to
        date: a long plan over a large kitchen is replayed without indexing the
        whole state again at every step or keeping every state (1400 steps over
        400 items: minutes and 2.8 GB that way, measured). Raises ValueError at
        the first inapplicable step, as `apply` does; `facts` is not changed."""
        objs = self._objects(objects)
        index = _Facts(a for a in facts if a[0] not in self.rules)
        for name, args in steps:
            action, binding = self._bind(name, args, objs)
            adds, dels = self._step(action, binding, index, objs)
            # as apply: (state - dels) | adds; what changed, once changed
            gone = {a for a in dels - adds if a in index.atoms}
            new = {a for a in adds if a not in index.atoms}
            for atom in gone:
                index.discard(atom)
            for atom in new:
                index.add(atom)
            yield new, gone

    def _step(self, action: Action, binding: Binding, state: _Facts,
              objs: _Objects) -> tuple[set[Atom], set[Atom]]:
        """(adds, dels) of a bound action in `state` (basic facts, indexed): decided
        on demand, or from the closure when an atom needs itself; ValueError,
        naming the unmet preconditions, when it is not applicable."""
        adds: set[Atom] = set()
        dels: set[Atom] = set()
        if self._lazy_ok:
            try:
                query = _Lazy(self.rules, state, objs).query
                unmet = self._unmet(action, binding, query)
                if not unmet:
                    self._effects(action.effect, binding, query, adds, dels)
            except _Cyclic:
                adds.clear()
                dels.clear()
            else:
                if unmet:
                    raise ValueError("unmet precondition " + ", ".join(unmet))
                return adds, dels
        query = _Query(self._closed(state.atoms, objs, self._action_needs(action)), objs)
        unmet = self._unmet(action, binding, query)
        if unmet:
            raise ValueError("unmet precondition " + ", ".join(unmet))
        self._effects(action.effect, binding, query, adds, dels)
        return adds, dels

    def _effects(
        self, eff: object, b: Binding, query: _Query, adds: set[Atom], dels: set[Atom]
    ) -> None:
        if eff is None:
            return
        if isinstance(eff, And):
            for op in eff.operands:
                self._effects(op, b, query, adds, dels)
        elif isinstance(eff, Predicate):
            head, terms = _atom_form(eff)
            adds.add((head, *(b[n] if var else n for var, n in terms)))
        elif isinstance(eff, Not) and isinstance(eff.argument, Predicate):
            head, terms = _atom_form(eff.argument)
            dels.add((head, *(b[n] if var else n for var, n in terms)))
        elif isinstance(eff, When):
            if query.holds(eff.condition, b):
                self._effects(eff.effect, b, query, adds, dels)
        elif isinstance(eff, ForallEffect):
            free = _sorted_variables(eff)
            for nb in query._enumerate(free, b):
                self._effects(eff.effect, nb, query, adds, dels)
        elif isinstance(eff, Increase):
            return  # the cost: see action_cost
        else:
            raise DomainError(f"unsupported effect {eff!r}")

    def action_cost(self, name: str, args: tuple[str, ...], functions: CostTable) -> int:
        """What `(name args...)` adds to (total-cost): its constant, or its cost
        function's value in `functions`; 1 when the action states no cost (unit
        cost, as planners count a domain without costs). Raises ValueError for an
        unknown action or a cost term the problem does not define."""
        action = self.actions.get(name)
        if action is None:
            raise ValueError(f"unknown action {name!r}")
        params = [str(p.name) for p in action.parameters]
        if len(params) != len(args):
            raise ValueError(f"{name} takes {len(params)} arguments, got {len(args)}")
        binding = dict(zip(params, args, strict=True))
        total = 0
        found = False
        for eff in _flatten_and(action.effect) if action.effect is not None else []:
            if not isinstance(eff, Increase):
                continue
            target, amount = eff.operands
            if not (isinstance(target, NumericFunction) and str(target.name) == "total-cost"):
                continue
            found = True
            if isinstance(amount, NumericValue):
                total += int(float(amount.value))
            elif isinstance(amount, NumericFunction):
                term = (str(amount.name), *(binding.get(str(t.name), str(t.name))
                                            for t in amount.terms))
                if term not in functions:
                    raise ValueError(f"cost ({' '.join(term)}) is not defined")
                total += int(functions[term])
            else:
                raise DomainError(f"unsupported cost expression {amount!r}")
        return total if found else 1


@functools.lru_cache(maxsize=8)
def _evaluator(path: str, mtime_ns: int) -> Evaluator:
    return Evaluator(load_domain(path))


def evaluator(domain_path: Path | str = DOMAIN_PATH) -> Evaluator:
    """The evaluator for a domain file, built once per file version."""
    resolved = Path(domain_path).resolve()
    return _evaluator(str(resolved), resolved.stat().st_mtime_ns)
