"""What a kitchen is made of, independent of how it was written down.

The executive parses scene files (YAML or AbeSim dumps) into these records;
the simulation builds bodies from them. Nothing here knows pybullet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


@dataclass(frozen=True)
class FixtureSpec:
    """An immobile storage or device: counter, cabinet, drawer, fridge, oven."""

    name: str
    kind: str
    opens: bool = False
    switchable: bool = False
    # Optional placement override: (x, y, yaw radians). None: the layout's default for the kind.
    pose: tuple[float, float, float] | None = None
    capacity: int | None = None
    open: bool = False  # initial door state
    on: bool = False  # initial device state
    z: float = 0.0  # height of the fixture's frame above the floor (AbeSim's models)


@dataclass(frozen=True)
class ItemSpec:
    """A movable object. `at` names a fixture or another item (a vessel)."""

    name: str
    kind: str
    at: str
    properties: dict[str, bool] = field(default_factory=dict)
    store_in: str | None = None  # the scene's override of where this item belongs
    # Where the item starts (position, quaternion x y z w), when the scene file
    # says so (AbeSim's); None: set down in `at` wherever there is room.
    pose: tuple[Vec3, Quat] | None = None
    # Where the scene file wrote the item (`scene.yaml:12`, `scene.json: entry 3`),
    # for messages about it that only the simulation can find; "" when unknown.
    where: str = field(default="", compare=False)
    # Degrees Celsius at the start, when the scene says (AbeSim's dumps, `temperature:`
    # in a YAML scene); None: room temperature.
    temperature: float | None = None
    # The item this one was cut or peeled from (world.pieces); None for the scene's own.
    origin: str | None = None


@dataclass(frozen=True)
class PropSpec:
    """A body that is neither a fixture nor an item: walls, chairs, an empty
    table, a plant, a robot. Built as a fixed obstacle where it stands."""

    name: str
    kind: str
    position: Vec3
    orientation: Quat = (0.0, 0.0, 0.0, 1.0)
    joints: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class RobotSpec:
    at: str  # the fixture the robot starts in front of
    name: str | None = None  # the scene's name of our robot, when the scene places robots


@dataclass(frozen=True)
class Scene:
    name: str
    fixtures: tuple[FixtureSpec, ...]
    items: tuple[ItemSpec, ...]
    robot: RobotSpec
    source: str = "<inline>"
    # Build fixtures and items from AbeSim's models where a kind has one.
    models: bool = False
    props: tuple[PropSpec, ...] = ()
    robots: tuple[PropSpec, ...] = ()  # every robot the scene places; ours is robot.name
    # The line of `source` each fixture and item is written on, where known: what a
    # problem found only when the scene is built (no place for a fixture) points at.
    lines: dict[str, int] = field(default_factory=dict)

    def fixture(self, name: str) -> FixtureSpec | None:
        return next((f for f in self.fixtures if f.name == name), None)

    def item(self, name: str) -> ItemSpec | None:
        return next((i for i in self.items if i.name == name), None)

    @property
    def names(self) -> set[str]:
        return {f.name for f in self.fixtures} | {i.name for i in self.items}

    def other_robots(self) -> tuple[PropSpec, ...]:
        """The robots that are not ours: obstacles, never items."""
        return tuple(r for r in self.robots if r.name != self.robot.name)


def with_robot(scene: Scene, name: str | None) -> Scene:
    """The scene with robot `name` as ours (None: the first), starting in front of
    the fixture nearest to where the scene places it. Names match without regard
    to case (AbeSim writes `Abe`, its scenes name it `abe`). ValueError for a name
    the scene does not place."""
    if not scene.robots:
        if name is None:
            return scene
        raise ValueError(f"scene {scene.name!r} places no robots, so there is no {name!r}")
    chosen = scene.robots[0] if name is None else next(
        (r for r in scene.robots if r.name.lower() == name.lower()), None)
    if chosen is None:
        names = ", ".join(r.name for r in scene.robots)
        raise ValueError(f"scene {scene.name!r} has no robot {name!r} (its robots: {names})")
    placed = [f for f in scene.fixtures if f.pose is not None]
    at = scene.robot.at
    if placed:
        x, y = chosen.position[0], chosen.position[1]
        at = min(placed, key=lambda f: math.hypot(f.pose[0] - x, f.pose[1] - y)).name  # type: ignore[index]
    return replace(scene, robot=RobotSpec(at=at, name=chosen.name))
