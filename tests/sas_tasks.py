"""Fast Downward SAS tasks read and stepped in Python, for comparing two encodings of
one problem (planning/sas_writer.py against the translator) state by state."""

from __future__ import annotations

import dataclasses
import random


@dataclasses.dataclass
class Operator:
    name: str
    prevail: list[tuple[int, int]]
    effects: list[tuple[list[tuple[int, int]], int, int, int]]  # (conds, var, pre, post)
    cost: int


@dataclasses.dataclass
class SasTask:
    values: list[list[str]]  # each variable's value names
    layers: list[int]
    init: list[int]
    goal: list[tuple[int, int]]
    operators: list[Operator]
    axioms: list[tuple[list[tuple[int, int]], int, int, int]]  # (conds, var, old, new)

    @classmethod
    def parse(cls, text: str) -> SasTask:
        lines = iter(text.splitlines())

        def upto(word: str) -> None:
            while next(lines) != word:
                pass

        upto("end_metric")
        values, layers = [], []
        for _ in range(int(next(lines))):
            upto("begin_variable")
            next(lines)
            layers.append(int(next(lines)))
            values.append([next(lines) for _ in range(int(next(lines)))])
            upto("end_variable")
        for _ in range(int(next(lines))):
            upto("end_mutex_group")
        upto("begin_state")
        init = [int(next(lines)) for _ in values]
        upto("begin_goal")
        goal = [tuple(map(int, next(lines).split())) for _ in range(int(next(lines)))]
        upto("end_goal")
        operators = []
        for _ in range(int(next(lines))):
            upto("begin_operator")
            name = next(lines)
            prevail = [tuple(map(int, next(lines).split())) for _ in range(int(next(lines)))]
            effects = []
            for _ in range(int(next(lines))):
                nums = list(map(int, next(lines).split()))
                n = nums[0]
                conds = [(nums[1 + 2 * i], nums[2 + 2 * i]) for i in range(n)]
                var, pre, post = nums[1 + 2 * n:]
                effects.append((conds, var, pre, post))
            operators.append(Operator(name, prevail, effects, int(next(lines))))
            upto("end_operator")
        axioms = []
        for _ in range(int(next(lines))):
            upto("begin_rule")
            conds = [tuple(map(int, next(lines).split())) for _ in range(int(next(lines)))]
            var, old, new = map(int, next(lines).split())
            axioms.append((conds, var, old, new))
            upto("end_rule")
        return cls(values, layers, init, goal, operators, axioms)

    def closed(self, state: list[int]) -> list[int]:
        """`state` with its derived variables evaluated, layer by layer."""
        s = list(state)
        for v, layer in enumerate(self.layers):
            if layer >= 0:
                s[v] = self.init[v]
        for layer in sorted({x for x in self.layers if x >= 0}):
            rules = [r for r in self.axioms if self.layers[r[1]] == layer]
            grew = True
            while grew:
                grew = False
                for conds, var, _, new in rules:
                    if s[var] != new and all(s[c] == x for c, x in conds):
                        s[var] = new
                        grew = True
        return s

    def applicable(self, s: list[int]) -> list[Operator]:
        return [op for op in self.operators
                if all(s[v] == x for v, x in op.prevail)
                and all(pre == -1 or s[var] == pre for _, var, pre, _ in op.effects)]

    def apply(self, op: Operator, s: list[int]) -> list[int]:
        nxt = list(s)
        for conds, var, _, post in op.effects:
            if all(s[c] == x for c, x in conds):
                nxt[var] = post
        return self.closed(nxt)

    def facts(self, s: list[int]) -> dict[str, bool]:
        """Each atom a variable names, true or false in `s`."""
        out: dict[str, bool] = {}
        for v, names in enumerate(self.values):
            for i, name in enumerate(names):
                kind, _, atom = name.partition(" ")
                if kind == "Atom":
                    out[atom] = s[v] == i
                elif kind == "NegatedAtom":
                    out[atom] = s[v] != i
        return out

    def goal_holds(self, s: list[int]) -> bool:
        return all(s[v] == x for v, x in self.goal)


def compare_walks(a: SasTask, b: SasTask, *, walks: int, steps: int, seed: int) -> int:
    """Random walks stepped in both tasks at once; asserts that in each state they
    apply the same operators, agree on every atom both name, and on the goal.
    Returns the number of states compared."""
    rng = random.Random(seed)
    compared = 0
    for _ in range(walks):
        sa, sb = a.closed(a.init), b.closed(b.init)
        for _ in range(steps):
            fa, fb = a.facts(sa), b.facts(sb)
            shared = fa.keys() & fb.keys()
            differ = sorted(x for x in shared if fa[x] != fb[x])
            assert not differ, f"atoms differ: {differ[:5]}"
            assert a.goal_holds(sa) == b.goal_holds(sb)
            ops_a = {op.name: op for op in a.applicable(sa)}
            ops_b = {op.name: op for op in b.applicable(sb)}
            assert sorted(ops_a) == sorted(ops_b), (sorted(set(ops_a) ^ set(ops_b))[:5])
            compared += 1
            if not ops_a:
                break
            name = rng.choice(sorted(ops_a))
            assert ops_a[name].cost == ops_b[name].cost, name
            sa, sb = a.apply(ops_a[name], sa), b.apply(ops_b[name], sb)
    return compared
