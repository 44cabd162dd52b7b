"""A lower bound on the cost of any plan for a cleanup problem.

The anytime search improves its plan until `improve_s` runs out, even when
the plan it holds is already as cheap as any can be. A bound no plan can beat
lets the planner stop at once when its plan's cost equals it. The bound must
be admissible (never above the optimum), so it counts only what every plan
has to do, with the domain's costs (pddl/kitchen.pddl):

- an item that is unsafe and rests in no place any rank allows for it (nor is
  a vessel of perishables in a fridge) cannot become safe unless it, or
  something it is inside, is moved: one pick (4, none when held) and one put
  (4) per topmost movable thing holding such items (contents travel along);
  nothing that other items do can make it stowed where no rank allows it;
- such an item's fixture (or, dropped, the fixture it lies near) must be
  walked to unless the robot stands there, at the cheapest walk into it; so
  must every open door and device the goal asks about;
- an item picked at a fixture it must walk to goes on to a place it may go,
  so when none of those is among the fixtures counted, one more walk (the
  same when nothing is to be visited and the item may not stay where the
  robot stands);
- a door the goal wants closed: 5; a device on: 3 (and 5 more if open);
  a closed door that is the only place some item may go: 5 to open it, and 5
  to close it again when the goal asks for it closed.
"""

from __future__ import annotations

from collections.abc import Mapping

from planning.kept import kept_for
from planning.problem import FIXTURE_GOALS, ITEM_GOALS, RANK_PREDICATES, MappedProblem, Term

_HOLDING = ("holding-left", "holding-right")
_PICK = _PUT = 4
_OPEN = _CLOSE = 5
_SWITCH = 3


def lower_bound(problem: MappedProblem, unmet: set[str]) -> int:
    """An admissible lower bound on the cost of a plan for `problem` from its init;
    `unmet`: the names of the goal atoms' objects that are not yet safe
    (planning.safety.unmet), so that the rules are not evaluated twice."""
    init = problem.init
    parent = {a[1]: a[2] for a in init if a[0] == "at"}
    held = {a[1] for a in init if a[0] in _HOLDING}
    scope = {a[1] for a in init if a[0] == "in-scope"}
    fixtures = set(problem.roles)
    near = {a[1]: a[2] for a in init if a[0] == "dropped-near"}
    opened = {a[1] for a in init if a[0] in ("opened", "ajar")}
    on = {a[1] for a in init if a[0] == "turned-on"}
    robot = next((a[1] for a in init if a[0] == "robot-at"), None)
    places: dict[str, set[str]] = {}
    for a in init:
        if a[0] in RANK_PREDICATES:
            places.setdefault(a[1], set()).add(a[2])
    perishable = {o for o, t in problem.objects.items() if t == "perishable"}

    def chain(x: str) -> list[str]:
        out, at = [], parent.get(x)
        while at is not None and at not in out:
            out.append(at)
            at = parent.get(at)
        return out

    def holds_perishable(v: str) -> bool:
        return any(v in chain(p) for p in perishable)

    total = 0
    roots: set[str] = set()
    visit: set[str] = set()
    targets: list[tuple[str | None, set[str]]] = []  # per item to move: from, where it may go
    must_open: set[str] = set()
    items = [g[1] for g in problem.goal if g[0] in ITEM_GOALS and len(g) > 1]
    for x in items:
        if x not in unmet:
            continue
        up = chain(x)
        if x not in held and any(f in places.get(x, ()) for f in up):
            continue  # in some ranked place: other items' moves may make it stowed
        if x not in held and problem.objects.get(x) == "vessel" and holds_perishable(x) and any(
                problem.roles.get(f) == "fridge" for f in up):
            continue
        if any(y in held for y in up):
            root = next(y for y in up if y in held)
        else:
            movable = [y for y in [x, *up] if y in scope and y not in fixtures]
            if not movable:
                return 0  # it cannot be moved at all: no plan, no bound to speak of
            root = movable[-1]
        roots.add(root)
        source = None
        if root not in held:
            source = next((f for f in chain(root) if f in fixtures), None)
            source = source if source is not None else near.get(root)
            if source is not None:
                visit.add(source)
                if _clopenable(problem, source) and source not in opened:
                    must_open.add(source)  # nothing is taken out through a closed door
        allowed = set(places.get(x, ())) - set(up)
        targets.append((source, allowed))
        if len(allowed) == 1:
            (only,) = allowed
            if _clopenable(problem, only) and only not in opened:
                must_open.add(only)  # nothing is put in through a closed door
    total += sum(_PUT + (0 if r in held else _PICK) for r in roots)
    for g in problem.goal:
        if g[0] in FIXTURE_GOALS and len(g) > 1:
            d = g[1]
            if d in opened:
                total += _CLOSE
                visit.add(d)
            if g[0] == "safe-device" and d in on:
                total += _SWITCH
                visit.add(d)
    door_goals = {g[1] for g in problem.goal if g[0] in FIXTURE_GOALS and len(g) > 1}
    for d in must_open:
        total += _OPEN + (_CLOSE if d in door_goals else 0)
        visit.add(d)
    visit.discard(robot)  # type: ignore[arg-type]
    walk_in = kept_for(problem.functions, _walks_in)
    total += sum(walk_in.get(f, 0) for f in visit)
    # One more walk into a place some item may go, when no walk counted reaches one:
    # an item picked at a fixture to visit (the robot has left where it stood), or,
    # with nothing to visit, one that cannot go where the robot stands.
    extra = [min((walk_in.get(f, 0) for f in allowed), default=0)
             for source, allowed in targets
             if (source in visit and not allowed & visit)
             or (not visit and robot is not None and robot not in allowed)]
    return total + max(extra, default=0)


def _clopenable(problem: MappedProblem, fixture: str) -> bool:
    return problem.objects.get(fixture) in ("fridge", "clopenablestorage", "device")


def _walks_in(functions: Mapping[Term, int]) -> dict[str, int]:
    """The cheapest walk into each fixture (none listed: the problem states no
    walking costs into it, so 0). One pass over the travel costs, kept while the
    same costs come back (planning.kept): a pass per fixture to visit took 50 ms
    a door batch at 160 fixtures, one pass a batch 15 ms (measured)."""
    cheapest: dict[str, int] = {}
    for k, v in functions.items():
        if k[0] == "travel-cost" and len(k) == 3 and k[1] != k[2]:
            old = cheapest.get(k[2])
            if old is None or v < old:
                cheapest[k[2]] = v
    return cheapest
