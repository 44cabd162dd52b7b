"""A WorldState is what the robot believes after looking: facts read from the
simulation's geometry, joints and grasp constraints, never from a plan.

It is plain data so that mapping, verification and reports can work on it
off the tick thread without touching pybullet.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

Vec3 = tuple[float, float, float]
AABB = tuple[Vec3, Vec3]

#: Room temperature, degrees Celsius: where items start and what they cool to.
ROOM_C = 20.0
#: Above this an item is hot: it is never put into a closed storage, the fridge or
#: the trash, and left out it is named by the verdict (docs/CONTRACT.md, "Heat").
#: 50 C is where a surface starts to burn a hand held to it.
HOT_C = 50.0


@dataclass(frozen=True)
class ItemState:
    name: str
    kind: str
    # The fixture or vessel item the object rests in or on; None when held or on the floor.
    at: str | None
    held_by: str | None  # "left", "right" or None
    position: Vec3
    aabb: AABB
    properties: dict[str, bool] = field(default_factory=dict)
    temperature: float = ROOM_C  # degrees Celsius, from the simulation's heat model
    origin: str | None = None  # the item it was cut or peeled from (world.pieces)

    @property
    def on_floor(self) -> bool:
        return self.at is None and self.held_by is None

    @property
    def hot(self) -> bool:
        return self.temperature > HOT_C


@dataclass(frozen=True)
class FixtureState:
    name: str
    kind: str
    opens: bool
    switchable: bool
    open: bool | None  # None when the fixture has no door
    on: bool | None  # None when the fixture is not a device
    position: Vec3
    door_joint: float | None = None  # radians (hinge) or metres (slide)
    capacity: int | None = None  # the scene's stated upper bound on its contents, if any
    # door_joint as a fraction of fully open (0 closed .. 1 open); None without a door.
    # `open` is True as soon as the door is ajar (fraction > 0.03), so a door left
    # half-open by an abort still counts as unsafe.
    door_fraction: float | None = None
    # Room measured in the simulation's free space (sim/room.py) for the items a
    # cleanup may bring here: `room` more of them fit, packed one after another
    # (None: not measured, and the mapper falls back on its role's default count);
    # `room_for_all` when every one of them fits, so the count bounds what may
    # come rather than the storage; `unfit` the ones that fit nowhere in it even
    # alone (the fridge is full for them whatever the count says).
    room: int | None = None
    room_for_all: bool = False
    unfit: tuple[str, ...] = ()


@dataclass(frozen=True)
class RobotState:
    at: str | None  # nearest fixture the base stands in front of, if any
    left: str | None  # item held in the left hand
    right: str | None
    position: Vec3
    yaw: float = 0.0  # heading of the base, radians


@dataclass(frozen=True)
class WorldState:
    sim_time: float
    robot: RobotState
    items: dict[str, ItemState]
    fixtures: dict[str, FixtureState]

    def holder_of(self, item: str) -> str | None:
        """The hand holding `item`, if any."""
        if self.robot.left == item:
            return "left"
        if self.robot.right == item:
            return "right"
        return None

    def contents(self, container: str) -> list[str]:
        """Items resting directly in or on `container`."""
        return list(self._contents.get(container, ()))

    @functools.cached_property
    def _contents(self) -> dict[str, tuple[str, ...]]:
        # (read once per state: the mapper asks of every fixture and vessel, and a
        # scan of the items each time was quadratic in a 400-item kitchen)
        out: dict[str, list[str]] = {}
        for n, s in self.items.items():
            if s.at is not None:
                out.setdefault(s.at, []).append(n)
        return {c: tuple(sorted(ns)) for c, ns in out.items()}

    def fixture_of(self, item: str) -> str | None:
        """The fixture an item is in or on, through nested vessels; None when the
        item, or a vessel it is in, is held or on the floor."""
        seen: set[str] = set()
        name: str | None = item
        while name is not None and name not in self.fixtures:
            if name in seen or name not in self.items:
                return None
            seen.add(name)
            name = self.items[name].at
        return name if name != item else None

    def inside_transitively(self, container: str) -> set[str]:
        """Every item inside `container`, through nested vessels."""
        found: set[str] = set()
        frontier = [container]
        while frontier:
            c = frontier.pop()
            for name in self.contents(c):
                if name not in found:
                    found.add(name)
                    frontier.append(name)
        return found
