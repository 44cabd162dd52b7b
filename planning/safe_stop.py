"""The last rung of the fallback ladder: a safe stop that needs no planner.

When Fast Downward crashes, times out or finds no plan, the robot must
still not freeze holding a knife: put down what is held where it may go
(the nearest fixture its placement rules allow: a counter, an open storage;
never the floor, never a knife into the fridge), switch every device off and
close every door. The result is a plan in the domain's action vocabulary, so
the same executor carries it out, and every step is checked against the
domain's own preconditions before it is emitted (planning.evaluator): a step
the domain would reject is never part of it. With both hands full and only a
closed storage to go to, one item is first put down on the nearest place that
takes it without opening anything, so that a hand is free to open the door.

Whatever cannot be done that way (nowhere to put an item) is left as it is;
the verifier reports it.
"""

from __future__ import annotations

from planning.domain import FLOOR, LEVEL_TYPE
from planning.evaluator import evaluator
from planning.plan import PlanAction
from planning.problem import Atom, MappedProblem, with_contents


class _Sim:
    """The problem's state, advanced only by steps the domain accepts.

    Only the fixtures, what the hands hold (and what is inside it) are in its
    state: the safe stop touches nothing else, and no precondition of its steps
    reads another item (room reads the slot facts, acceptable the held item's
    own places). A 400-item kitchen's safe stop closed every derived predicate
    over every item at each question, and took 14 s (measured)."""

    def __init__(self, problem: MappedProblem) -> None:
        self.problem = problem
        self.ev = evaluator()
        basic = self.ev.basic_facts(problem.init)
        held = {a[1] for a in basic if a[0] in ("holding-left", "holding-right")}
        children: dict[str, list[str]] = {}
        for a in basic:
            if a[0] == "at":
                children.setdefault(a[2], []).append(a[1])
        carried = with_contents(held, children)
        roles = set(problem.roles)
        hidden = {o for o, t in problem.objects.items()
                  if o not in roles and o not in carried and t not in (LEVEL_TYPE, FLOOR)}
        self.objects = {o: t for o, t in problem.objects.items() if o not in hidden}
        self.state: frozenset[Atom] = frozenset(
            a for a in basic if not any(x in hidden for x in a[1:]))
        self.plan: list[PlanAction] = []

    def holds(self, atom: Atom) -> bool:
        return atom in self.state

    def derived(self, atom: Atom) -> bool:
        return atom in self.ev.closure(self.state, self.objects, only={atom[0]})

    def try_step(self, name: str, *args: str) -> bool:
        if self.ev.unmet_preconditions(name, args, self.state, self.objects):
            return False
        self.state = self.ev.apply(name, args, self.state, self.objects)
        self.plan.append(PlanAction(name, args))
        return True

    @property
    def robot_at(self) -> str | None:
        return next((a[1] for a in self.state if a[0] == "robot-at"), None)

    def go(self, fixture: str) -> bool:
        here = self.robot_at
        return here == fixture or (here is not None and self.try_step("navigate", here, fixture))

    def walk(self, fixture: str) -> int:
        here = self.robot_at
        if here is None or here == fixture:
            return 0
        return self.problem.functions.get(("travel-cost", here, fixture), 0)


def _held(sim: _Sim) -> list[tuple[str, str]]:
    return sorted(
        (a[0].removeprefix("holding-"), a[1]) for a in sim.state if a[0].startswith("holding-")
    )


def _put_down(sim: _Sim, hand: str, item: str, *, may_open: bool) -> bool:
    """Put `item` into the nearest fixture that takes it; open a door only if allowed."""
    candidates = sorted(sim.problem.roles, key=lambda f: (sim.walk(f), f))
    for fixture in candidates:
        if not sim.derived(("acceptable", item, fixture)) or not sim.derived(("room", fixture)):
            continue
        closed = sim.problem.objects.get(fixture) in ("clopenablestorage", "fridge", "device") \
            and not sim.holds(("opened", fixture))
        if closed and not may_open:
            continue
        saved_state, saved_plan = sim.state, list(sim.plan)
        ok = sim.go(fixture)
        if ok and closed:
            ok = sim.try_step("open", fixture)
        ok = ok and sim.try_step(f"put-{hand}", item, fixture)
        if ok:
            return True
        sim.state, sim.plan = saved_state, saved_plan
    return False


def safe_stop_actions(problem: MappedProblem) -> list[PlanAction]:
    """The safe stop for a mapped problem; every step applicable in turn."""
    sim = _Sim(problem)
    # Devices first: nothing is taken out of, or put into, an oven that is on.
    for device in sorted(a[1] for a in sim.state if a[0] == "turned-on"):
        if sim.go(device):
            sim.try_step("turn-off", device)
    held = _held(sim)
    pending: list[tuple[str, str]] = []
    for hand, item in held:
        # Without opening anything first: a counter, an open storage.
        if not _put_down(sim, hand, item, may_open=False):
            pending.append((hand, item))
    for hand, item in pending:
        _put_down(sim, hand, item, may_open=True)
    for device in sorted(a[1] for a in sim.state if a[0] == "turned-on"):
        if sim.go(device):
            sim.try_step("turn-off", device)
    for door in sorted(a[1] for a in sim.state if a[0] in ("opened", "ajar")):
        if sim.go(door):
            sim.try_step("close", door)
    return sim.plan
