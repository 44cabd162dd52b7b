"""What a kitchen is made of, independent of how it was written down.

The executive parses scene files (YAML or AbeSim dumps) into these records;
the simulation builds bodies from them. Nothing here knows pybullet.
"""

from __future__ import annotations

from dataclasses import dataclass, field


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


@dataclass(frozen=True)
class ItemSpec:
    """A movable object. `at` names a fixture or another item (a vessel)."""

    name: str
    kind: str
    at: str
    properties: dict[str, bool] = field(default_factory=dict)
    store_in: str | None = None  # the scene's override of where this item belongs


@dataclass(frozen=True)
class RobotSpec:
    at: str  # the fixture the robot starts in front of


@dataclass(frozen=True)
class Scene:
    name: str
    fixtures: tuple[FixtureSpec, ...]
    items: tuple[ItemSpec, ...]
    robot: RobotSpec
    source: str = "<inline>"

    def fixture(self, name: str) -> FixtureSpec | None:
        return next((f for f in self.fixtures if f.name == name), None)

    def item(self, name: str) -> ItemSpec | None:
        return next((i for i in self.items if i.name == name), None)

    @property
    def names(self) -> set[str]:
        return {f.name for f in self.fixtures} | {i.name for i in self.items}
