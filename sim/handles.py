"""The handles of a built kitchen (its pybullet bodies, joints and hands) and
the face that skills, perception and the camera use to reach them.

They depend on this module and never on `sim.kitchen`, which builds the bodies
and offers those parts as its methods: so the kitchen can use them without an
import circle.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Protocol

from sim.bodies import body_pose, centre_pose
from sim.faults import Faults
from sim.geometry import Pose, Vec3
from sim.heat import HeatModel
from sim.layout import FixtureGeometry, ItemGeometry
from world.scene import FixtureSpec, ItemSpec, Scene
from world.state import WorldState

# Physics steps per simulated second: 6 substeps per 0.05 s tick. AbeSim's robot on
# motors made 240 Hz cost a third of the sim's speed (11.8x real time in the
# default kitchen); at 120 Hz every bundled recipe ends as it did, at 28x.
PHYSICS_HZ = 120.0
HANDS = ("right", "left")  # preference order when a skill may pick a hand
# Hand rest/carry poses in the base frame (x forward, y left), yaw relative to the base:
# high enough that what a hand carries hangs clear of worktops as the robot
# stands at or turns by them (AbeSim's knife hangs 15 cm below the grip).
HAND_REST: dict[str, Vec3] = {"left": (0.3, 0.22, 1.12), "right": (0.3, -0.22, 1.12)}


@dataclass
class FixtureBody:
    """A built fixture: its spec, geometry, floor pose and pybullet handles."""

    spec: FixtureSpec
    geom: FixtureGeometry
    pose: Pose
    body: int
    door_joint: int | None
    knob_joint: int | None
    standing: tuple[float, float, float]  # robot base (x, y, yaw) in front of it
    door_target: float = 0.0
    knob_target: float = 0.0


@dataclass
class ItemBody:
    spec: ItemSpec
    geom: ItemGeometry
    body: int

    def pose(self, client: Any) -> Pose:
        """The item frame's world pose: its bounding box's centre."""
        return body_pose(client, self.body)

    def model_pose(self, client: Any) -> Pose:
        """Where AbeSim would say the item is: its URDF frame's pose."""
        return centre_pose(client, self.body, tuple(-v for v in self.geom.offset))  # type: ignore[arg-type]


@dataclass
class Hand:
    """One of the robot's hands: link `link` of the robot's body `body`. Its
    commanded pose lives in the base frame, so it follows the base."""

    name: str
    body: int
    local: Vec3
    link: int = -1
    yaw: float = 0.0  # relative to the base heading
    grasp: int | None = None  # constraint id of the grasp, if holding
    item: str | None = None
    glue: list[int] = field(default_factory=list)  # constraints tying a vessel's contents
    carried: list[str] = field(default_factory=list)  # items whose collisions are off


class KitchenHandles(Protocol):
    """What a skill, a look or a camera may read and drive in a built kitchen
    (`sim.kitchen.Kitchen` is the one implementation)."""

    scene: Scene
    fixtures: dict[str, FixtureBody]
    items: dict[str, ItemBody]
    hands: dict[str, Hand]
    robot: int
    sim_time: float
    ticks: int
    tick_seconds: float
    faults: Faults
    heat: HeatModel  # every item's temperature (sim.heat)
    robot_speed: float  # m/s of the fastest of base and hands over the last tick
    room: tuple[float, float, float, float]  # the floor's x0, x1, y0, y1 (sim.floor_plan)
    passing: set[tuple[str, str]]  # (tool, item) let through one another (pass_through)
    cutting: dict[str, tuple[str, ...]]  # tool -> what a cut under way (or stopped) is in

    @property
    def client(self) -> Any: ...
    @property
    def base(self) -> tuple[float, float, float]: ...
    def set_base(self, x: float, y: float, yaw: float) -> None: ...
    def base_pose(self) -> Pose: ...
    def hand_pose(self, hand: Hand | str) -> Pose: ...
    def hand_world(self, hand: str) -> tuple[Vec3, float]: ...
    def hand_reading(self, hand: str) -> Pose: ...
    def base_reading(self) -> Pose: ...
    def set_hand_world(self, hand: str, pos: Vec3, yaw: float) -> None: ...
    def rest_local(self, hand: str) -> Vec3: ...
    def rest_world(self, hand: str) -> Vec3: ...
    def joint_value(self, fixture: str, which: str = "door") -> float | None: ...
    def drive_joint(self, fixture: str, which: str, target: float) -> None: ...
    def hold_joint_here(self, fixture: str, which: str) -> None: ...
    def wake(self, items: Iterable[str]) -> None: ...
    def hand_works(self, hand: str, fixture: str | None) -> None: ...
    def attach(self, hand: str, item: str) -> None: ...
    def pass_through(self, a: str, b: str, allowed: bool) -> None: ...
    def hand_blockers(self, hand: str) -> list[str]: ...
    def detach(self, hand: str) -> str | None: ...
    def snapshot(self) -> WorldState: ...
