"""The robot's skills as small state machines satisfying `sim.skill.Skill`.

Each `step()` moves kinematic targets (base, hands, motor targets) by at most
one tick's worth of motion and returns; `Kitchen.tick()` applies physics.
So every skill spans several to tens of ticks per phase and an abort can land
in any phase. `cancel()` freezes motion where it is: hands and base keep their
current pose, a door or knob motor holds the joint's current position, a held
item stays held. Preconditions are checked on the first `step()` from a
fresh snapshot, so a skill can be created ahead of time.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

from sim.base_path import SIDE_REACH, FloorGrid, plan_path
from sim.bodies import body_aabb
from sim.geometry import (
    Pose,
    Quat,
    Vec3,
    planar_distance,
    quat_conj,
    quat_mul,
    quat_yaw,
    rotate,
    step_angle,
    step_towards,
    wrap_angle,
    yaw_quat,
)
from sim.handles import HANDS
from sim.perception import OPEN_FRACTION, container_frame, find_placement
from sim.skill import SkillStatus
from world import outcomes
from world.state import WorldState

if TYPE_CHECKING:
    from sim.handles import KitchenHandles
    from sim.layout import ItemGeometry

BASE_SPEED = 1.5  # m/s
BASE_TURN = 2.5  # rad/s
HAND_SPEED = 1.0  # m/s
HAND_TURN = 4.0  # rad/s
HINGE_RATE = 2.0  # rad/s the door motor target advances
SLIDE_RATE = 0.5  # m/s
KNOB_RATE = 3.0  # rad/s
FLOOR_REACH = 1.0  # how close the base must be to an item on the floor
ROBOT_TOP = 1.5  # m: what starts below this on the floor is in the base's way
FLOOR_ITEM_Z = 0.1  # m: an item whose bottom is below this lies on the floor
REROUTE_TICKS = 5  # how often a driving base checks for something new on the floor
BACK_OFF = 0.6  # m the base backs off a fixture before it turns, and comes in square
APPROACH = 0.1  # hands come in from this far above a target
GRASP_GAP = 0.08  # m between the closing hand and the item's box beyond which it grasps air
BLOCK_LAG = 0.03  # m a hand may trail where it was told to be before it counts as stopped
BLOCK_TICKS = 3  # ticks in a row it must trail that far: a blocked motion


class SkillBase:
    """Shared bookkeeping: status, phase, failure, cancellation, hand paths."""

    def __init__(self, kitchen: KitchenHandles, name: str, phase: str) -> None:
        self.k = kitchen
        self.name = name
        self.phase = phase
        self.failure: str | None = None
        # (item, fixture) when the skill failed because the fixture had no free spot
        # for the item: the next looks say it is full for that item (behaviours/context.py)
        self.no_room: tuple[str, str] | None = None
        self.ticks = 0  # step() calls that did work
        self._status: SkillStatus | None = None
        self._started = False
        self._cancelled = False
        self._path: list[tuple[Vec3, float]] = []
        self._trailing: dict[str, int] = {}

    def expected(self, world: WorldState) -> WorldState | None:
        """The look this skill leaves when it succeeds, from `world` before it runs
        (world/outcomes.py; what the planner plans ahead for); None: not said."""
        return None

    # -- the Skill protocol

    def step(self) -> SkillStatus:
        if self._status is not None:
            return self._status
        if self._cancelled:
            return self._fail("cancelled")
        if not self._started:
            self._started = True
            early = self._start()
            if early is not None:
                return early
        self.ticks += 1
        blocked = self._blocked_hand()
        if blocked is not None:
            return self._fail(blocked)
        return self._update()

    def _blocked_hand(self) -> str | None:
        """Why a hand (or what it holds) is stopped short of where it was told to
        be, for BLOCK_TICKS ticks in a row; None while every hand keeps up.

        A stopped hand is told to stay where physics holds it, so nothing is
        pushed through a shelf; the skill then ends with the failure.
        """
        k = self.k
        for hand in k.hands:
            seen = k.hand_reading(hand)
            told = k.hand_pose(hand)
            if math.dist(seen.pos, told.pos) <= BLOCK_LAG:
                self._trailing[hand] = 0
                continue
            self._trailing[hand] = self._trailing.get(hand, 0) + 1
            if self._trailing[hand] < BLOCK_TICKS:
                continue
            k.set_hand_world(hand, seen.pos, quat_yaw(seen.orn))
            self._path = []
            held = k.hands[hand].item
            what = f"the {hand} hand" + (f" (holding {held})" if held else "")
            by = ", ".join(k.hand_blockers(hand)) or "something it cannot pass"
            self._on_blocked()
            return f"path blocked: {what} is stopped by {by}"
        return None

    def _on_blocked(self) -> None:
        """Hook: leave what the skill drives (a door motor) in a defined state."""
        self._on_cancel()

    def cancel(self) -> None:
        """Stop where we are; idempotent, and a no-op once the skill ended."""
        if self._cancelled or self._status is not None:
            return
        self._cancelled = True
        self._path = []
        self._on_cancel()

    # -- for subclasses

    @property
    def status(self) -> SkillStatus | None:
        """The final status once ended, else None."""
        return self._status

    def _start(self) -> SkillStatus | None:
        """Check preconditions; return a final status to end at once."""
        return None

    def _update(self) -> SkillStatus:
        raise NotImplementedError

    def _on_cancel(self) -> None:
        pass

    def _fail(self, why: str) -> SkillStatus:
        self.failure = why
        self._status = SkillStatus.FAILED
        return self._status

    def _succeed(self) -> SkillStatus:
        self._status = SkillStatus.SUCCEEDED
        return self._status

    def _free_hand(self, state: WorldState, wanted: str | None) -> str | None:
        """The requested hand if free, else the first free one (right first).

        Sets `failure` text and returns None when no suitable hand is free.
        """
        holding = {"left": state.robot.left, "right": state.robot.right}
        if wanted is not None:
            if wanted not in holding:
                self.failure = f"unknown hand {wanted!r}"
                return None
            if holding[wanted] is not None:
                self.failure = f"{wanted} hand is holding {holding[wanted]}"
                return None
            return wanted
        for h in HANDS:
            if holding[h] is None:
                return h
        self.failure = "no free hand"
        return None

    def _require_at(self, state: WorldState, fixture: str) -> bool:
        if state.robot.at != fixture:
            where = state.robot.at or "no fixture"
            self.failure = f"robot is at {where}, not at {fixture}"
            return False
        return True

    def _accessible(self, state: WorldState, fixture: str) -> bool:
        fs = state.fixtures[fixture]
        if fs.open is False:
            self.failure = f"{fixture} is closed"
            return False
        return True

    def _set_path(self, *points: tuple[Vec3, float]) -> None:
        """Waypoints (world position, yaw) for the acting hand to visit in order."""
        self._path = list(points)

    def _follow(self, hand: str) -> bool:
        """Advance the hand along the current path; True when at its end."""
        if not self._path:
            return True
        target, yaw = self._path[0]
        pos, cur = self.k.hand_world(hand)
        dt = self.k.tick_seconds
        new, there = step_towards(pos, target, HAND_SPEED * dt)
        new_yaw, turned = step_angle(cur, yaw, HAND_TURN * dt)
        self.k.set_hand_world(hand, new, new_yaw)
        if there and turned:
            self._path.pop(0)
        return not self._path

    def _rest(self, hand: str) -> tuple[Vec3, float]:
        return self.k.rest_world(hand), self.k.base[2]

    def _hand_now(self, hand: str) -> tuple[Vec3, float]:
        return self.k.hand_world(hand)


def _up(v: Vec3, dz: float) -> Vec3:
    return (v[0], v[1], v[2] + dz)


SHELF_LIFT = 0.03  # m a hand rises at least inside a storage before it moves out or in
HAND_TOP = 0.09  # m from a hand's grip point to its palm's top, with room (sim/robot.py)
DOORWAY_MARGIN = 0.2  # m in front of a storage's front face: out of it, hand and load


PALM_HALF = 0.065  # m: half the palm's footprint (sim/robot.py PALM), with room


def room_for_palm(geom: ItemGeometry) -> ItemGeometry:
    """An item's footprint grown to the palm's where it is smaller, so a spot
    chosen for it leaves room for the hand that sets it down (a whisk set
    against a drawer's front would leave the palm on the panel)."""
    half = (max(geom.half[0], PALM_HALF), max(geom.half[1], PALM_HALF), geom.half[2])
    return geom if half == geom.half else replace(geom, half=half)


def _inside_storage(k: KitchenHandles, fixture: str | None) -> bool:
    """Whether things in `fixture` sit inside it (shelves, a fridge, an oven),
    where a hand must come in and go out through the front, rather than on top
    of it or in a drawer that rides out to be reached from above."""
    if fixture is None or fixture not in k.fixtures:
        return False
    geom = k.fixtures[fixture].geom
    return not geom.surface and not (geom.door is not None and geom.door.carries_contents)


def _doorway(k: KitchenHandles, fixture: str, point: Vec3) -> Vec3:
    """`point` carried straight out of the fixture's front, at the same height."""
    fb = k.fixtures[fixture]
    front = fb.geom.front()
    local = fb.pose.inverse_apply(point)
    return fb.pose.apply((local[0], max(local[1], front + DOORWAY_MARGIN), local[2]))


def load_top(k: KitchenHandles, hand: str) -> float:
    """How far above a hand's grip point the hand and what it carries reach (a
    bowl held by its rim carries pieces that stand above the hand)."""
    grip = k.hand_reading(hand).pos[2]
    tops = [body_aabb(k.client, k.items[n].body)[1][2] - grip for n in k.hands[hand].carried]
    return max([HAND_TOP, *(t + 0.02 for t in tops)])


PASS_CLEAR = 0.03  # m a hand's load passes above what stands in its way on a worktop
PALM_BELOW = 0.02  # m the palm reaches below the grip point (a grasp closes that high above)
PASS_STEP = 0.05  # m between the points of a hand's way that are checked


def pass_over(k: KitchenHandles, hand: str, here: Vec3, target: Vec3, yaws: Sequence[float],
              skip: Iterable[str] = ()) -> float:
    """The lowest grip height from which the hand and what it holds, carried from
    above `here` to above `target` (turned to any of `yaws` on the way), pass
    above every item standing in between (but those in `skip`): a blade brought
    down diagonally to the counter caught the rim of the bowl in front of it."""
    grip = k.hand_reading(hand)
    carried = k.hands[hand].carried
    corners = [(sx * PALM_HALF, sy * PALM_HALF) for sx in (-1, 1) for sy in (-1, 1)]
    low = grip.pos[2] - PALM_BELOW
    for name in carried:
        lo, hi = body_aabb(k.client, k.items[name].body)
        low = min(low, lo[2])
        corners += [grip.inverse_apply((cx, cy, grip.pos[2]))[:2]
                    for cx in (lo[0], hi[0]) for cy in (lo[1], hi[1])]
    hang = grip.pos[2] - low  # from the grip down to the lowest point of hand and load
    steps = max(1, math.ceil(math.dist(here[:2], target[:2]) / PASS_STEP))
    boxes = []
    for yaw in yaws:
        c, s = math.cos(yaw), math.sin(yaw)
        xs = [x * c - y * s for x, y in corners]
        ys = [x * s + y * c for x, y in corners]
        for i in range(steps + 1):
            px = here[0] + (target[0] - here[0]) * i / steps
            py = here[1] + (target[1] - here[1]) * i / steps
            boxes.append((px + min(xs), py + min(ys), px + max(xs), py + max(ys)))
    x0, y0 = min(b[0] for b in boxes), min(b[1] for b in boxes)
    x1, y1 = max(b[2] for b in boxes), max(b[3] for b in boxes)
    out = {*carried, *skip}
    need = -math.inf
    for name, it in k.items.items():
        if name in out:
            continue
        lo, hi = body_aabb(k.client, it.body)
        if hi[0] < x0 or lo[0] > x1 or hi[1] < y0 or lo[1] > y1:
            continue
        if any(hi[0] > b[0] + 0.01 and lo[0] < b[2] - 0.01 and hi[1] > b[1] + 0.01
               and lo[1] < b[3] - 0.01 for b in boxes):
            need = max(need, hi[2] + PASS_CLEAR + hang)
    return need


def _travel(k: KitchenHandles, fixture: str, point: Vec3, top: float = HAND_TOP) -> Vec3:
    """`point` raised as high as a hand can travel on its level of the storage:
    under the level above (or the storage's top), so it passes over what stands
    in front of its target rather than through it."""
    frame = container_frame(k, fixture) or k.fixtures[fixture].pose
    local = frame.inverse_apply(point)
    below = [lv for lv in k.fixtures[fixture].geom.levels
             if lv.z - 0.02 <= local[2] and lv.x0 - 0.05 <= local[0] <= lv.x1 + 0.05
             and lv.y0 - 0.05 <= local[1] <= lv.y1 + 0.05]
    if not below:
        return _up(point, SHELF_LIFT)
    level = max(below, key=lambda lv: lv.z)
    room = level.z + level.height - top - local[2]  # up to the load's top under the ceiling
    return _up(point, max(SHELF_LIFT, min(room, APPROACH * 4)))


def way_in(k: KitchenHandles, fixture: str | None, here: Vec3, target: Vec3,
           yaw: float, lift: float = APPROACH, top: float = HAND_TOP,
           over: float = -math.inf) -> list[tuple[Vec3, float]]:
    """Waypoints from a hand at `here` to a pose in or on a fixture: up first,
    so what the hand carries clears worktops and what stands on them, then
    through a storage's opening (in front of it as high as its level allows,
    in, then down), or over the target (at least at grip height `over`, see
    `pass_over`) and down."""
    if _inside_storage(k, fixture):
        assert fixture is not None
        above = _travel(k, fixture, target, top)
        path = [(_doorway(k, fixture, above), yaw), (above, yaw), (target, yaw)]
    else:
        above = _up(target, lift)
        path = [(above, yaw), (target, yaw)]
        if over > above[2]:
            path.insert(0, ((target[0], target[1], over), yaw))
    if path[0][0][2] > here[2]:
        path.insert(0, ((here[0], here[1], path[0][0][2]), yaw))
    return path


def way_out(k: KitchenHandles, fixture: str | None, here: Vec3, yaw: float,
            rest: tuple[Vec3, float], lift: float = APPROACH, top: float = HAND_TOP,
            over: float = -math.inf) -> list[tuple[Vec3, float]]:
    """Waypoints from a hand pose in or on a fixture back to rest: the way in,
    reversed (up, at least to grip height `over` off a worktop, out through the
    opening, over to the rest pose, down)."""
    if _inside_storage(k, fixture):
        assert fixture is not None
        above = _travel(k, fixture, here, top)
        path = [(above, yaw), (_doorway(k, fixture, above), yaw)]
    else:
        path = [((here[0], here[1], max(here[2] + lift, over)), yaw)]
    (rx, ry, rz), ryaw = rest
    last = path[-1][0]
    if last[2] > rz:
        path.append(((rx, ry, last[2]), ryaw))
    path.append(rest)
    return path


def rim_lift(k: KitchenHandles, vessel: str | None, bottom: float) -> float:
    """How far a hand must rise for a load whose bottom is at `bottom` to clear
    the rim of `vessel` (at least APPROACH): an onion slid in or out over the
    rim of AbeSim's 51 g bowl would shove the bowl along the counter."""
    if vessel is None or vessel not in k.items:
        return APPROACH
    rim = body_aabb(k.client, k.items[vessel].body)[1][2]
    return max(APPROACH, rim + 0.03 - bottom)


def _aligned_yaw(item_yaw: float, base_yaw: float) -> float:
    """Of the item's four side-on headings, the one nearest the base's heading."""
    options = [item_yaw + k * math.pi / 2 for k in range(4)]
    return wrap_angle(min(options, key=lambda a: abs(wrap_angle(a - base_yaw))))


# ------------------------------------------------------------------ navigate


class Navigate(SkillBase):
    """Drive the base to the standing spot in front of a fixture (or of the
    fixture holding an item) along a path around fixtures (sim/base_path.py):
    fold the hands in, then for each waypoint turn to it and drive straight;
    turn to face the fixture at the end."""

    def __init__(self, kitchen: KitchenHandles, target: str) -> None:
        super().__init__(kitchen, f"navigate {target}", "navigate")
        self.target = target
        self.goal: tuple[float, float, float] | None = None
        self._stage = 0  # 0: turn to the next waypoint, 1: drive to it, 2: turn square, 3: in
        self._route_left: list[tuple[float, float]] | None = None  # planned on the first step
        self._backing = False  # the first waypoint is straight back from a fixture
        self._end: tuple[float, float] = (0.0, 0.0)  # where the route ends
        self._on_floor: set[str] = set()  # items on the floor when the route was planned
        self._core = 0.0  # how far off fixtures the route keeps closed (FloorGrid)

    def expected(self, world: WorldState) -> WorldState | None:
        fixture = self.target if self.target in world.fixtures else world.fixture_of(self.target)
        return None if fixture is None else outcomes.after_move(world, fixture)

    def _start(self) -> SkillStatus | None:
        k, t = self.k, self.target
        if t in k.fixtures:
            self.goal = k.fixtures[t].standing
            return None
        if t not in k.items:
            return self._fail(f"unknown target {t!r}")
        state = k.snapshot()
        fixture = state.fixture_of(t)
        if fixture is not None:
            self.goal = k.fixtures[fixture].standing
            return None
        if state.items[t].held_by is not None:
            return self._fail(f"{t} is held")
        chain = state.items[t].at
        if chain is not None:
            return self._fail(f"{t} is in {chain}, which is carried")
        # On the floor: stand FLOOR_REACH * 0.6 from it, on the side we come from.
        ix, iy, _ = state.items[t].position
        bx, by, _ = k.base
        d = math.hypot(bx - ix, by - iy)
        ux, uy = ((bx - ix) / d, (by - iy) / d) if d > 1e-6 else (1.0, 0.0)
        r = FLOOR_REACH * 0.6
        self.goal = (ix + ux * r, iy + uy * r, math.atan2(-uy, -ux))
        return None

    def _route(self) -> list[tuple[float, float]]:
        """The base's waypoints to the goal, around fixtures and scenery (sim/base_path.py).

        From a fixture's standing spot the base first backs straight off, and it
        comes to one square to it from BACK_OFF out: what the hands carry (a
        knife reaches 0.6 m ahead) then never sweeps into the fixture as the
        base turns.
        """
        assert self.goal is not None
        k = self.k
        x, y, yaw = k.base
        gx, gy, gyaw = self.goal
        start = (x, y)
        far = math.hypot(gx - x, gy - y) > 2 * BACK_OFF
        self._backing = far and any(
            math.hypot(fb.standing[0] - x, fb.standing[1] - y) < 0.05
            for fb in k.fixtures.values())
        if self._backing:
            start = (x - BACK_OFF * math.cos(yaw), y - BACK_OFF * math.sin(yaw))
        square = far and self.target in k.fixtures
        end = (gx - BACK_OFF * math.cos(gyaw), gy - BACK_OFF * math.sin(gyaw)) if square \
            else (gx, gy)
        self._end = end
        route = self._plan(start, end)
        return ([start] if self._backing else []) + route

    def _plan(self, start: tuple[float, float], end: tuple[float, float]
              ) -> list[tuple[float, float]]:
        """A way where the hands at the base's sides pass every fixture; if there
        is none (the base starts, or the goal lies, that close to one), the way
        that only keeps the base off fixtures."""
        strict = FloorGrid(self.k.room, self._obstacles(), SIDE_REACH)
        for core, grid in ((SIDE_REACH, strict), (0.0, strict.without_core())):
            self._core = core
            route = plan_path(grid, start, end)
            if route is not None:
                return route
        return [end]

    def _obstacles(self) -> list[tuple[float, float, float, float]]:
        """Floor rectangles in the base's way: fixtures and scenery up to the
        robot's reach, and items lying on the floor (one dropped in the path)."""
        k = self.k
        c = k.client
        rects = []
        for body in [*(fb.body for fb in k.fixtures.values()), *k.props.values()]:
            # link by link: the box around a carcass and its door swung open covers
            # the floor in front of it, where the robot stands to work there
            for link in range(-1, c.getNumJoints(body)):
                lo, hi = c.getAABB(body, link)
                if lo[2] < ROBOT_TOP and hi[0] - lo[0] > 1e-3 and hi[1] - lo[1] > 1e-3:
                    rects.append((lo[0], hi[0], lo[1], hi[1]))
        self._on_floor = set()
        for name, it in k.items.items():
            if name == self.target or k.hands["left"].item == name or k.hands["right"].item == name:
                continue
            lo, hi = body_aabb(c, it.body)
            if lo[2] < FLOOR_ITEM_Z:
                self._on_floor.add(name)
                rects.append((lo[0], hi[0], lo[1], hi[1]))
        return rects

    def _reroute_if_blocked(self) -> None:
        """An item that came to lie on the floor since the route was planned (a
        drop, a slip) and lies across it: plan again from here."""
        k = self.k
        on_floor = {n for n, it in k.items.items() if n != self.target
                    and body_aabb(k.client, it.body)[0][2] < FLOOR_ITEM_Z}
        if on_floor <= self._on_floor or self._route_left is None:
            return
        x, y, _ = k.base
        grid = FloorGrid(k.room, self._obstacles(), self._core)
        ahead = [(x, y), *self._route_left]
        if all(grid.line_cost(a, b) < math.inf for a, b in itertools.pairwise(ahead)):
            return  # nothing new lies across the way
        self._route_left = self._plan((x, y), self._end)
        self._stage = 0

    def _update(self) -> SkillStatus:
        assert self.goal is not None
        k = self.k
        dt = k.tick_seconds
        if self._route_left is None:
            self._route_left = self._route()
        elif self._stage == 1 and self.ticks % REROUTE_TICKS == 0:
            self._reroute_if_blocked()
        x, y, yaw = k.base
        gx, gy, gyaw = self.goal
        hands_home = self._fold_hands(dt)
        if self._stage < 2 and not self._route_left:
            self._stage = 2
        if self._stage < 2:
            wx, wy = self._route_left[0]
            if self._backing:  # straight back from the fixture, facing it still
                (nx, ny, _), done = step_towards((x, y, 0.0), (wx, wy, 0.0), BASE_SPEED * dt)
                k.set_base(nx, ny, yaw)
                if done:
                    self._route_left.pop(0)
                    self._backing = False
                return SkillStatus.RUNNING
            if math.hypot(wx - x, wy - y) < 0.02:
                self._route_left.pop(0)
                self._stage = 0
                return SkillStatus.RUNNING
        if self._stage == 0:
            if not hands_home:  # turn only with the hands folded in
                return SkillStatus.RUNNING
            heading = math.atan2(wy - y, wx - x)
            yaw, done = step_angle(yaw, heading, BASE_TURN * dt)
            k.set_base(x, y, yaw)
            if done:
                self._stage = 1
            return SkillStatus.RUNNING
        if self._stage == 1:
            (nx, ny, _), done = step_towards((x, y, 0.0), (wx, wy, 0.0), BASE_SPEED * dt)
            k.set_base(nx, ny, yaw)
            if done:
                self._route_left.pop(0)
                self._stage = 0
            return SkillStatus.RUNNING
        if self._stage == 2:
            yaw, done = step_angle(yaw, gyaw, BASE_TURN * dt)
            k.set_base(x, y, yaw)
            if done and hands_home:
                self._stage = 3
            return SkillStatus.RUNNING
        (nx, ny, _), there = step_towards((x, y, 0.0), (gx, gy, 0.0), BASE_SPEED * dt)
        k.set_base(nx, ny, gyaw)  # square to the fixture for the last BACK_OFF
        if there:
            for hand in k.hands:  # back at rest, clear of any handle a cancelled skill held
                k.hand_works(hand, None)
            return self._succeed()
        return SkillStatus.RUNNING

    def _fold_hands(self, dt: float) -> bool:
        """Move both hands (in the base frame) towards rest; True when both are."""
        home = True
        for name, h in self.k.hands.items():
            h.local, there = step_towards(h.local, self.k.rest_local(name), HAND_SPEED * dt)
            h.yaw, turned = step_angle(h.yaw, 0.0, HAND_TURN * dt)
            home = home and there and turned
        return home


# ------------------------------------------------------------------ doors


def _axis_quat(axis: Vec3, angle: float) -> Quat:
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def _approach_value(current: float, goal: float, max_step: float) -> float:
    """A scalar moved at most `max_step` towards `goal`."""
    if abs(goal - current) <= max_step:
        return goal
    return current + math.copysign(max_step, goal - current)


class _JointSkill(SkillBase):
    """Reach a handle or knob, drive the joint with its motor, retract."""

    which = "door"

    def __init__(self, kitchen: KitchenHandles, fixture: str, hand: str | None, name: str,
                 action_phase: str) -> None:
        super().__init__(kitchen, name, "reach")
        self.fixture = fixture
        self.wanted_hand = hand
        self.hand: str | None = None
        self._action_phase = action_phase
        self._goal = 0.0
        self._command = 0.0
        self._rate = 1.0
        self._tolerance = 0.02
        self._waited = 0

    def _grip_point(self, value: float) -> Vec3:
        """World position of the handle/knob grip with the joint at `value`."""
        raise NotImplementedError

    def _already_done(self, value: float) -> bool:
        raise NotImplementedError

    def _start(self) -> SkillStatus | None:
        k = self.k
        fb = k.fixtures.get(self.fixture)
        if fb is None:
            return self._fail(f"unknown fixture {self.fixture!r}")
        joint = fb.door_joint if self.which == "door" else fb.knob_joint
        if joint is None:
            what = "door" if self.which == "door" else "knob"
            return self._fail(f"{self.fixture} has no {what}")
        state = k.snapshot()
        value = k.joint_value(self.fixture, self.which)
        assert value is not None
        if self._already_done(value):
            return self._succeed()
        if not self._require_at(state, self.fixture):
            return self._fail(self.failure or "not there")
        self.hand = self._free_hand(state, self.wanted_hand)
        if self.hand is None:
            return self._fail(self.failure or "no free hand")
        self._command = value
        for hand in k.hands:  # the door's sweep passes the idle hand too (see hand_works)
            k.hand_works(hand, self.fixture)
        grip = self._grip_point(value)
        self._set_path((self._approach(grip), k.base[2]), (grip, k.base[2]))
        return None

    def _approach(self, grip: Vec3) -> Vec3:
        """A point a little in front of the grip, towards the robot."""
        bx, by, _ = self.k.base
        d = math.hypot(bx - grip[0], by - grip[1]) or 1.0
        return (grip[0] + (bx - grip[0]) / d * APPROACH, grip[1] + (by - grip[1]) / d * APPROACH,
                grip[2])

    def _update(self) -> SkillStatus:
        assert self.hand is not None
        k = self.k
        if self.phase == "reach":
            if self._follow(self.hand):
                self.phase = self._action_phase
                self._begin_action()
            return SkillStatus.RUNNING
        if self.phase == self._action_phase:
            self._command = _approach_value(self._command, self._goal,
                                            self._rate * k.tick_seconds)
            k.drive_joint(self.fixture, self.which, self._command)
            self.k.set_hand_world(self.hand, self._grip_point(self._command), k.base[2])
            value = k.joint_value(self.fixture, self.which)
            assert value is not None
            if self._command == self._goal:
                self._waited += 1
                if abs(value - self._goal) <= self._tolerance:
                    grip = self._grip_point(value)
                    self._set_path((self._approach(grip), k.base[2]),
                                   self._rest(self.hand))
                    self.phase = "retract"
                elif self._waited > 40:
                    k.hold_joint_here(self.fixture, self.which)
                    return self._fail(f"{self.fixture} {self.which} is blocked at {value:.2f}")
            return SkillStatus.RUNNING
        if self._follow(self.hand):
            for hand in k.hands:
                k.hand_works(hand, None)
            return self._succeed()
        return SkillStatus.RUNNING

    def _begin_action(self) -> None:
        """Hook run once when the joint starts to move."""

    def _on_cancel(self) -> None:
        if self.phase == self._action_phase:
            self.k.hold_joint_here(self.fixture, self.which)


class MoveDoor(_JointSkill):
    """open / close: phases "reach", "open" or "close", "retract"."""

    which = "door"

    def __init__(self, kitchen: KitchenHandles, fixture: str, hand: str | None,
                 opening: bool) -> None:
        verb = "open" if opening else "close"
        super().__init__(kitchen, fixture, hand, f"{verb} {fixture}", verb)
        self.opening = opening
        fb = kitchen.fixtures.get(fixture)
        if fb is not None and fb.geom.door is not None:
            door = fb.geom.door
            self._goal = door.open_value if opening else 0.0
            slide = door.joint == "slide"
            self._rate = SLIDE_RATE if slide else HINGE_RATE
            self._tolerance = 0.01 if slide else 0.04

    def expected(self, world: WorldState) -> WorldState | None:
        return outcomes.after_door(world, self.fixture, self.opening)

    def _grip_point(self, value: float) -> Vec3:
        fb = self.k.fixtures[self.fixture]
        door = fb.geom.door
        assert door is not None
        if door.joint == "slide":
            joint = Pose(tuple(door.origin[i] + door.axis[i] * value for i in range(3)))  # type: ignore[arg-type]
        else:
            joint = Pose(door.origin, _axis_quat(door.axis, value))
        return fb.pose.compose(joint).apply(door.handle)

    def _begin_action(self) -> None:
        door = self.k.fixtures[self.fixture].geom.door
        if door is not None and door.carries_contents:
            # sleeping items would not ride along with the drawer box
            state = self.k.snapshot()
            self.k.wake(n for n in state.items if state.fixture_of(n) == self.fixture)

    def _already_done(self, value: float) -> bool:
        door = self.k.fixtures[self.fixture].geom.door
        assert door is not None
        fraction = value / door.open_value
        return fraction >= 0.95 if self.opening else fraction <= OPEN_FRACTION


class TurnKnob(_JointSkill):
    """turn_on / turn_off: phases "reach", "turn", "retract"."""

    which = "knob"

    def __init__(self, kitchen: KitchenHandles, device: str, hand: str | None, on: bool) -> None:
        verb = "turn_on" if on else "turn_off"
        super().__init__(kitchen, device, hand, f"{verb} {device}", "turn")
        self.on = on
        fb = kitchen.fixtures.get(device)
        if fb is not None and fb.geom.knob is not None:
            self._goal = fb.geom.knob.on_value if on else 0.0
            self._rate = KNOB_RATE
            self._tolerance = 0.08

    def expected(self, world: WorldState) -> WorldState | None:
        return outcomes.after_knob(world, self.fixture, self.on)

    def _grip_point(self, value: float) -> Vec3:
        fb = self.k.fixtures[self.fixture]
        knob = fb.geom.knob
        assert knob is not None
        return fb.pose.apply((knob.origin[0], knob.origin[1] + 0.045, knob.origin[2]))

    def _already_done(self, value: float) -> bool:
        knob = self.k.fixtures[self.fixture].geom.knob
        assert knob is not None
        is_on = value > knob.on_value / 2
        if self.on:
            return is_on and value >= knob.on_value - self._tolerance
        return value <= self._tolerance


# ------------------------------------------------------------------ grasp / place


class Grasp(SkillBase):
    """Phases "reach" (above the item, then down), "grasp" (close: a fixed
    constraint, collisions of the item off), "lift" (up, back to carry)."""

    CLOSE_TICKS = 3

    def __init__(self, kitchen: KitchenHandles, item: str, hand: str | None = None) -> None:
        super().__init__(kitchen, f"grasp {item}", "reach")
        self.item = item
        self.wanted_hand = hand
        self.hand: str | None = None
        self.fixture: str | None = None  # where the item is, once started
        self.vessel: str | None = None  # the vessel it lies in, if any
        self._dwell = 0

    def expected(self, world: WorldState) -> WorldState | None:
        return outcomes.after_grasp(world, self.item, self.wanted_hand)

    def _start(self) -> SkillStatus | None:
        k, item = self.k, self.item
        if item not in k.items:
            return self._fail(f"unknown item {item!r}")
        state = k.snapshot()
        ist = state.items[item]
        if ist.held_by is not None:
            return self._fail(f"{item} is already held by the {ist.held_by} hand")
        fixture = state.fixture_of(item)
        if fixture is not None:
            if not self._require_at(state, fixture) or not self._accessible(state, fixture):
                return self._fail(self.failure or "")
        elif ist.at is not None:
            return self._fail(f"{item} is in {ist.at}, which is carried")
        elif planar_distance(ist.position, state.robot.position) > FLOOR_REACH:
            return self._fail(f"{item} is on the floor out of reach")
        self.hand = self._free_hand(state, self.wanted_hand)
        if self.hand is None:
            return self._fail(self.failure or "no free hand")
        pose = k.items[item].pose(k.client)
        top = ist.aabb[1][2]
        yaw = k.base[2]
        if k.items[item].geom.shape != "sphere":
            yaw = _aligned_yaw(quat_yaw(pose.orn), k.base[2])
        # the palm reaches PALM_HALF ahead of the grip: for an item shallower than
        # that (a knife against a cabinet's back), grip it nearer its front edge
        (lo_x, lo_y, _), (hi_x, hi_y, _) = ist.aabb
        fx, fy = math.cos(yaw), math.sin(yaw)
        deep = abs(fx) * (hi_x - lo_x) / 2 + abs(fy) * (hi_y - lo_y) / 2
        back = max(0.0, PALM_HALF - deep)
        # over what a vessel holds, too (a cut onion's pieces stand above a bowl's
        # rim): the palm closes above them, not on them
        top = max([top, *(o.aabb[1][2] for o in state.items.values() if o.at == item)])
        grip = (pose.pos[0] - fx * back, pose.pos[1] - fy * back, top + 0.02)
        self.fixture = fixture
        self.vessel = ist.at if ist.at in k.items else None
        here, now = self._hand_now(self.hand)
        over = pass_over(k, self.hand, here, grip, (now, yaw),
                         skip={item, *state.inside_transitively(item)})
        self._set_path(*way_in(k, fixture, here, grip, yaw, over=over))
        return None

    def _update(self) -> SkillStatus:
        assert self.hand is not None
        if self.phase == "reach":
            if self._follow(self.hand):
                self.phase = "grasp"
            return SkillStatus.RUNNING
        if self.phase == "grasp":
            self._dwell += 1
            if self._dwell >= self.CLOSE_TICKS:
                # to the item or what it holds (the palm closes above a bowl's pieces)
                inside = (self.k.snapshot().inside_transitively(self.item)
                          if self.k.items[self.item].geom.vessel else set())
                boxes = [body_aabb(self.k.client, self.k.items[n].body)
                         for n in (self.item, *inside)]
                lo = [min(b[0][i] for b in boxes) for i in range(3)]
                hi = [max(b[1][i] for b in boxes) for i in range(3)]
                at = self._hand_now(self.hand)[0]
                gap = math.dist(at, [min(max(v, a), b) for v, a, b in zip(at, lo, hi, strict=True)])
                if gap > GRASP_GAP:  # it moved (knocked, fell) while the hand came
                    return self._fail(f"{self.item} moved out of the {self.hand} hand's "
                                      f"reach ({gap:.2f} m away)")
                self.k.attach(self.hand, self.item)
                pos, yaw = self._hand_now(self.hand)
                bottom = body_aabb(self.k.client, self.k.items[self.item].body)[0][2]
                lift = rim_lift(self.k, self.vessel, bottom)
                rest = self._rest(self.hand)
                over = pass_over(self.k, self.hand, pos, rest[0], (yaw, rest[1]))
                self._set_path(*way_out(self.k, self.fixture, pos, yaw, rest,
                                        lift, load_top(self.k, self.hand), over=over))
                self.phase = "lift"
            return SkillStatus.RUNNING
        if self._follow(self.hand):
            return self._succeed()
        return SkillStatus.RUNNING


class Place(SkillBase):
    """Phases "reach" (above a free spot, then down), "release" (constraint
    removed, collisions back, a few ticks to settle), "retract"."""

    SETTLE_TICKS = 4

    def __init__(self, kitchen: KitchenHandles, item: str, destination: str) -> None:
        super().__init__(kitchen, f"place {item} {destination}", "reach")
        self.item = item
        self.destination = destination
        self.hand: str | None = None
        self.fixture: str | None = None  # the fixture the destination is in or is
        self._dwell = 0

    def expected(self, world: WorldState) -> WorldState | None:
        return outcomes.after_place(world, self.item, self.destination)

    def _start(self) -> SkillStatus | None:
        k, item, dest = self.k, self.item, self.destination
        if item not in k.items:
            return self._fail(f"unknown item {item!r}")
        state = k.snapshot()
        self.hand = state.holder_of(item)
        if self.hand is None:
            return self._fail(f"{item} is not held")
        if dest == item:
            return self._fail(f"cannot place {item} into itself")
        if dest in k.fixtures:
            fixture: str | None = dest
        elif dest in k.items:
            if not k.items[dest].geom.vessel:
                return self._fail(f"{dest} is not a vessel")
            if state.items[dest].held_by is not None:
                return self._fail(f"{dest} is held")
            if dest in state.inside_transitively(item):
                return self._fail(f"{dest} is inside {item}")
            fixture = state.fixture_of(dest)
            if fixture is None and state.items[dest].at is not None:
                return self._fail(f"{dest} is in {state.items[dest].at}, which is carried")
        else:
            return self._fail(f"unknown destination {dest!r}")
        if fixture is not None:
            if not self._require_at(state, fixture) or not self._accessible(state, fixture):
                return self._fail(self.failure or "")
            cap = k.fixtures[fixture].spec.capacity
            if dest == fixture and cap is not None and len(state.contents(fixture)) >= cap:
                return self._fail(f"{fixture} is full (capacity {cap})")
        elif planar_distance(state.items[dest].position, state.robot.position) > FLOOR_REACH:
            return self._fail(f"{dest} is on the floor out of reach")
        target = self._plan_spot()
        if target is None:
            if dest in k.fixtures:
                self.no_room = (item, dest)
            return self._fail(f"no free space in {dest}")
        hand_pos, hand_yaw = target
        self.fixture = fixture
        hand_z = self._hand_now(self.hand)[0][2]
        hang = hand_z - body_aabb(k.client, k.items[item].body)[0][2]  # grip above load's bottom
        vessel = dest if dest in k.items else None
        lift = rim_lift(k, vessel, hand_pos[2] - hang)
        here, now = self._hand_now(self.hand)
        over = pass_over(k, self.hand, here, hand_pos, (now, hand_yaw))
        self._set_path(*way_in(k, fixture, here, _up(hand_pos, 0.02), hand_yaw, lift,
                               load_top(k, self.hand), over=over))
        self._path.append((hand_pos, hand_yaw))
        return None

    def _plan_spot(self) -> tuple[Vec3, float] | None:
        """Hand pose that sets the item down on a free spot, trying the four
        headings square to the container, nearest the hand's heading first."""
        k = self.k
        assert self.hand is not None
        c = k.client
        hand_pose = k.hand_reading(self.hand)
        rel = hand_pose.inverse().compose(k.items[self.item].pose(c))
        frame_yaw = self._frame_yaw()
        hand_yaw = quat_yaw(hand_pose.orn)
        yaws = sorted((wrap_angle(frame_yaw + j * math.pi / 2) for j in range(4)),
                      key=lambda a: abs(wrap_angle(a - hand_yaw)))
        frame = container_frame(k, self.destination)
        if frame is None:
            return None
        inv = quat_conj(frame.orn)
        carried = set(k.hands[self.hand].carried)
        prefer = None
        fb = k.fixtures.get(self.destination)
        if fb is not None:
            # set things down near the robot rather than at the back of a worktop
            # or at the far end of a long cabinet, out of the hand's reach
            prefer_pt = frame.inverse_apply((k.base[0], k.base[1], 0.0))
            prefer = (prefer_pt[0], prefer_pt[1])
        for yaw in yaws:
            item_orn = quat_mul(yaw_quat(yaw), rel.orn)
            geom = k.items[self.item].geom
            pose = find_placement(k, self.destination, room_for_palm(geom) if fb else geom,
                                  [quat_mul(inv, item_orn)], exclude=carried, prefer=prefer)
            if pose is not None:
                offset = rotate(yaw_quat(yaw), rel.pos)
                hand_pos = (pose.pos[0] - offset[0], pose.pos[1] - offset[1],
                            pose.pos[2] - offset[2])
                return hand_pos, yaw
        return None

    def _frame_yaw(self) -> float:
        frame = container_frame(self.k, self.destination)
        return quat_yaw(frame.orn) if frame is not None else 0.0

    def _update(self) -> SkillStatus:
        assert self.hand is not None
        k = self.k
        if self.phase == "reach":
            if self._follow(self.hand):
                self.phase = "release"
                k.detach(self.hand)
            return SkillStatus.RUNNING
        if self.phase == "release":
            self._dwell += 1
            if self._dwell >= self.SETTLE_TICKS:
                pos, yaw = self._hand_now(self.hand)
                rest = self._rest(self.hand)
                over = pass_over(k, self.hand, pos, rest[0], (yaw, rest[1]), skip={self.item})
                self._set_path(*way_out(k, self.fixture, pos, yaw, rest, over=over))
                self.phase = "retract"
            return SkillStatus.RUNNING
        if self._follow(self.hand):
            where = k.snapshot().items[self.item].at
            if where != self.destination:
                return self._fail(f"{self.item} ended up at {where}, not {self.destination}")
            return self._succeed()
        return SkillStatus.RUNNING


# ------------------------------------------------------------------ cut / wait


class Cut(SkillBase):
    """Phases "reach" (tool above the object), "cut" (`strokes` down/up
    strokes, counted in `strokes_done`), "retract"."""

    DEPTH = 0.06
    STROKE_SPEED = 0.5  # m/s

    def __init__(self, kitchen: KitchenHandles, obj: str, tool: str, strokes: int = 4, *,
                 verb: str = "cut", on_stroke: Callable[[int], object] | None = None) -> None:
        super().__init__(kitchen, f"{verb} {obj} {tool}", "reach")
        self.on_stroke = on_stroke  # told each stroke's number as it ends (sim.pieces)
        self.object = obj
        self.tool = tool
        self.strokes = max(0, int(strokes))
        self.strokes_done = 0
        self._vessel: str | None = None  # the vessel the object lies in, if any
        self.hand: str | None = None
        self._above: Vec3 = (0.0, 0.0, 0.0)
        self._down = True

    def _start(self) -> SkillStatus | None:
        k = self.k
        if self.tool not in k.items:
            return self._fail(f"unknown tool {self.tool!r}")
        if self.object not in k.items:
            return self._fail(f"unknown object {self.object!r}")
        state = k.snapshot()
        self.hand = state.holder_of(self.tool)
        if self.hand is None:
            return self._fail(f"{self.tool} is not held")
        if state.items[self.object].held_by is not None:
            return self._fail(f"{self.object} is held")
        fixture = state.fixture_of(self.object)
        if fixture is None:
            return self._fail(f"{self.object} is not on a fixture")
        at = state.items[self.object].at
        self._vessel = at if at in k.items else None
        if not self._require_at(state, fixture) or not self._accessible(state, fixture):
            return self._fail(self.failure or "")
        hand_pos = k.hand_reading(self.hand).pos
        tool_low = state.items[self.tool].aabb[0][2]
        hang = hand_pos[2] - tool_low  # hand height above the tool's lowest point
        ox, oy, _ = state.items[self.object].position
        top = state.items[self.object].aabb[1][2]
        self._above = (ox, oy, top + 0.03 + hang)
        yaw = k.base[2] + math.pi / 2  # blade across the robot's view
        self._yaw = yaw
        self._set_path((_up(self._above, APPROACH), yaw), (self._above, yaw))
        # Until the blade is back out: a cut stopped by an abort is lifted clear first
        k.cutting[self.tool] = tuple(x for x in (self.object, self._vessel) if x)
        return None

    def _update(self) -> SkillStatus:
        assert self.hand is not None
        k = self.k
        if self.phase == "reach":
            if self._follow(self.hand):
                self.phase = "cut"
                self._blade_passes(True)
                if self.strokes == 0:
                    self._set_path(self._rest(self.hand))
                    self.phase = "retract"
            return SkillStatus.RUNNING
        if self.phase == "cut":
            target = _up(self._above, -self.DEPTH) if self._down else self._above
            pos, yaw = self._hand_now(self.hand)
            new, there = step_towards(pos, target, self.STROKE_SPEED * k.tick_seconds)
            k.set_hand_world(self.hand, new, yaw)
            if there:
                if not self._down:
                    self.strokes_done += 1
                    if self.on_stroke is not None:
                        self.on_stroke(self.strokes_done)
                        self._blade_passes(True)  # the pieces are new bodies
                    if self.strokes_done >= self.strokes:
                        # up clear of the pieces, over, then down to rest: a long
                        # blade swung back diagonally would sweep the bowl away
                        self._set_path(*way_out(k, None, self._above, yaw, self._rest(self.hand)))
                        self.phase = "retract"
                self._down = not self._down
            return SkillStatus.RUNNING
        if self._follow(self.hand):
            self._blade_passes(False)  # out and clear: the knife collides again
            k.cutting.pop(self.tool, None)
            return self._succeed()
        return SkillStatus.RUNNING


    def _blade_passes(self, allowed: bool) -> None:
        """Let the tool go through the object, the pieces cut from it and the vessel
        it lies in (or not): a stroke cuts down to the bowl, it does not shove it."""
        for name, it in self.k.items.items():
            if name in (self.object, self._vessel) or it.spec.origin == self.object:
                self.k.pass_through(self.tool, name, allowed)


def hand_inside(k: KitchenHandles, hand: str) -> str | None:
    """The storage a hand's grip point is inside now (the fridge, a cabinet's
    shelf, the oven), if any; a worktop or an open drawer is not inside."""
    points = [k.hand_reading(hand).pos]
    for item in k.hands[hand].carried:  # or what it holds: a long knife's blade
        lo, hi = body_aabb(k.client, k.items[item].body)
        points += [(x, y, (lo[2] + hi[2]) / 2) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])]
    for name, fb in k.fixtures.items():
        if not _inside_storage(k, name):
            continue
        frame = container_frame(k, name) or fb.pose
        if any(fb.geom.holds(frame.inverse_apply(p), margin=0.02) for p in points):
            return name
    return None


class Retract(SkillBase):
    """Phase "retract": every hand inside a storage backs out the way it came (up
    as high as its level allows, out through the front, to rest), and a tool an
    abort stopped mid-cut is lifted straight up out of what it was cutting (its
    blade still down in the onion and the bowl: moved sideways, the hand would
    drag the bowl off the counter), one after the other; nothing to do when no
    hand is inside. `moved` says which did."""

    def __init__(self, kitchen: KitchenHandles) -> None:
        super().__init__(kitchen, "retract", "retract")
        self.moved: list[str] = []
        self._queue: list[tuple[str, str]] = []

    def _start(self) -> SkillStatus | None:
        self._queue = [(h, f) for h in self.k.hands if (f := hand_inside(self.k, h)) is not None]
        self._queue += [(h, _CUT) for h in self.k.hands
                        if h not in {q[0] for q in self._queue} and self._lodged(h)]
        if not self._queue:
            return self._succeed()
        self._begin()
        return None

    def _begin(self) -> None:
        hand, fixture = self._queue[0]
        here = self.k.hand_reading(hand)
        if fixture == _CUT:
            self._lift_out(hand, here.pos, quat_yaw(here.orn))
            return
        self._set_path(*way_out(self.k, fixture, here.pos, quat_yaw(here.orn), self._rest(hand),
                                top=load_top(self.k, hand)))
        held = self.k.hands[hand].item
        self.moved.append(f"{hand} hand" + (f" (holding {held})" if held else "")
                          + f" backed out of {fixture}")

    def _lodged(self, hand: str) -> bool:
        """Whether what the hand holds is down in, or touching, a free item (a cut the
        abort stopped: the blade in the onion, on the bowl's rim)."""
        k = self.k
        carried = k.hands[hand].carried
        if not carried:
            return False
        if any(t in carried for t, _ in k.passing) or any(t in k.cutting for t in carried):
            return True
        return any(b in k.items for b in k.hand_blockers(hand))

    def _lift_out(self, hand: str, here: Vec3, yaw: float) -> None:
        """Straight up until what the hand holds clears the top of the items it is
        down in or touching, then over to rest and down."""
        k = self.k
        carried = list(k.hands[hand].carried)
        cut = {b for a, b in k.passing if a in carried and b in k.items}
        cut |= {b for b in k.hand_blockers(hand) if b in k.items and b not in carried}
        for tool in carried:  # what it was cutting, and the pieces cut from it so far
            for name in k.cutting.get(tool, ()):
                cut |= {n for n, it in k.items.items() if n == name or it.spec.origin == name}
        bottom = min(body_aabb(k.client, k.items[t].body)[0][2] for t in carried)
        top = max((body_aabb(k.client, k.items[b].body)[1][2] for b in cut), default=bottom)
        up = (here[0], here[1], here[2] + max(0.0, top - bottom) + CUT_CLEARANCE)
        # then over at that height and down, as a finished cut leaves: straight to
        # rest, the blade swung round as it came down and swept the bowl's rim
        self._set_path(*way_out(k, None, up, yaw, self._rest(hand), lift=0.0))
        self.moved.append(f"{hand} hand (holding {', '.join(carried)}) lifted clear of "
                          f"{', '.join(sorted(cut))}")

    def _update(self) -> SkillStatus:
        hand, what = self._queue[0]
        if self._follow(hand):
            if what == _CUT:  # out and clear: the blade collides again, the cut is over
                carried = self.k.hands[hand].carried
                for a, b in [pr for pr in self.k.passing if pr[0] in carried]:
                    self.k.pass_through(a, b, False)
                for tool in carried:
                    self.k.cutting.pop(tool, None)
            self._queue.pop(0)
            if not self._queue:
                return self._succeed()
            self._begin()
        return SkillStatus.RUNNING


_CUT = "(a cut)"  # Retract's queue entry for a tool stopped in what it was cutting
CUT_CLEARANCE = 0.04  # m a lifted blade ends above what it was cutting


class Wait(SkillBase):
    """Phase "wait": succeeds once `seconds` of simulated time have passed."""

    def __init__(self, kitchen: KitchenHandles, seconds: float) -> None:
        super().__init__(kitchen, f"wait {seconds:g}", "wait")
        self.seconds = max(0.0, float(seconds))
        self._until = 0.0

    def _start(self) -> SkillStatus | None:
        self._until = self.k.sim_time + self.seconds
        if self.seconds <= 0:
            return self._succeed()
        return None

    def _update(self) -> SkillStatus:
        # step() runs before tick(): succeed once this tick will reach the deadline
        if self.k.sim_time + self.k.tick_seconds >= self._until - 1e-9:
            return self._succeed()
        return SkillStatus.RUNNING
