"""Where things are and what shape they have, decided from kind names alone.

Everything here is plain geometry (no pybullet), so that the body builders,
the perception code and the skills agree on one model of each fixture and
item, and so that it can be tested without a physics client.

Conventions: a fixture's frame has its origin on the floor at the centre of
its footprint, x along its width, +y out of its front face, z up. The robot
stands `standoff` metres in front of the front face, facing it. An item's
frame has its origin at the centre of its bounding box.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

from sim.geometry import Pose, Vec3, quat_yaw, rotated_half_extents
from world.scene import FixtureSpec

RGBA = tuple[float, float, float, float]

WALL = 0.02  # carcass wall thickness
DOOR = 0.025  # door panel thickness
STANDOFF = 0.55  # front face to the robot's base centre
HINGE_OPEN = 1.5  # radians
SLIDE_OPEN = 0.5  # metres: full-extension slides, so a hand reaches the back from above
KNOB_ON = math.pi / 2
# The floor a robot needs in front of a fixture's face: it stands STANDOFF out and
# turns within a 0.45 m radius there (the floor plan keeps it free).
STANDING_ZONE = STANDOFF + 0.45


class SceneLayoutError(ValueError):
    """A scene that cannot be built as written: a fixture with no place where the
    robot can stand in front of it, an item with no room where the scene puts it.
    `subject` is the fixture or item named, the message says why (the CLI prints
    it as bad input, exit 2)."""

    def __init__(self, subject: str, why: str) -> None:
        self.subject = subject
        self.why = why
        super().__init__(why)

@dataclass(frozen=True)
class Box:
    """An axis-aligned box in some body's frame."""

    half: Vec3
    center: Vec3

    def contains(self, p: Vec3, margin: float = 0.0) -> bool:
        return all(abs(p[i] - self.center[i]) <= self.half[i] + margin for i in range(3))

    @property
    def lo(self) -> Vec3:
        return tuple(self.center[i] - self.half[i] for i in range(3))  # type: ignore[return-value]

    @property
    def hi(self) -> Vec3:
        return tuple(self.center[i] + self.half[i] for i in range(3))  # type: ignore[return-value]

    @property
    def volume(self) -> float:
        return 8.0 * self.half[0] * self.half[1] * self.half[2]


@dataclass(frozen=True)
class Level:
    """A surface inside a container where items can be set down, in the
    container's frame: footprints must lie within [x0, x1] x [y0, y1] and
    items may be at most `height` tall."""

    x0: float
    x1: float
    y0: float
    y1: float
    z: float
    height: float


@dataclass(frozen=True)
class DoorGeometry:
    """A door (revolute) or drawer (prismatic) link of a fixture."""

    joint: str  # "hinge" or "slide"
    origin: Vec3  # joint frame in the fixture's base frame
    axis: Vec3  # joint axis in that frame; positive motion opens
    open_value: float  # radians or metres when fully open
    boxes: tuple[Box, ...]  # link geometry in the joint frame
    handle: Vec3  # where a hand takes hold, in the joint frame
    mass: float = 2.0

    @property
    def carries_contents(self) -> bool:
        """A drawer's interior moves with its link; a door's doesn't."""
        return self.joint == "slide"


@dataclass(frozen=True)
class KnobGeometry:
    """A device's on/off knob: a revolute link turning about `axis`."""

    origin: Vec3
    axis: Vec3
    on_value: float = KNOB_ON
    radius: float = 0.03


@dataclass(frozen=True)
class FixtureGeometry:
    family: str  # counter, cabinet, drawer, fridge, oven, storage
    size: Vec3  # width (x), depth (y), height (z)
    carcass: tuple[Box, ...]
    interior: Box  # containment region, in the container frame (link frame for drawers)
    levels: tuple[Level, ...]  # in the container frame
    door: DoorGeometry | None
    knob: KnobGeometry | None
    color: RGBA
    surface: bool = False  # items rest on top rather than inside
    # A measured model's containment regions (what counts as inside: a shelf's
    # space, the oven's cavity and its hob); empty: `interior` alone.
    regions: tuple[Box, ...] = ()
    bounds: Box | None = None  # a model's bounding box in its frame (None: centred on x/y)
    model: str | None = None  # the URDF it was built from

    def holds(self, local: Vec3, margin: float = 0.0) -> bool:
        """Whether a point in the container frame counts as inside or on it."""
        if self.regions:
            return any(r.contains(local, margin) for r in self.regions)
        return self.interior.contains(local, margin)

    def extent(self) -> tuple[float, float, float, float]:
        """x0, x1, y0 (back), y1 (front) of the fixture in its frame."""
        if self.bounds is not None:
            lo, hi = self.bounds.lo, self.bounds.hi
            return lo[0], hi[0], lo[1], hi[1]
        w, d, _ = self.size
        return -w / 2, w / 2, -d / 2, d / 2

    def front(self) -> float:
        """The y of the fixture's front face (its opening) in its frame."""
        return self.extent()[3]

    def standing_pose(self, pose: Pose) -> tuple[float, float, float]:
        """(x, y, yaw) of the robot base in front of the fixture, facing it."""
        x0, x1, _, front = self.extent()
        x, y, _ = pose.apply(((x0 + x1) / 2, front + STANDOFF, 0.0))
        return x, y, quat_yaw(pose.orn) - math.pi / 2

    def footprint(
        self, pose: Pose, standing_zone: bool = True
    ) -> tuple[float, float, float, float]:
        """World x/y bounds of the fixture (and the floor the robot needs in front)."""
        x0, x1, back, front_face = self.extent()
        front = front_face + (STANDING_ZONE if standing_zone else 0.0)
        corners = [
            pose.apply((sx, sy, 0.0))
            for sx in (x0 - 0.1, x1 + 0.1)
            for sy in (back, front)
        ]
        xs = [c[0] for c in corners]
        ys = [c[1] for c in corners]
        return min(xs), max(xs), min(ys), max(ys)

    def body_rect(self, pose: Pose) -> tuple[float, float, float, float]:
        """World x/y bounds of the fixture's body alone (no margins, no zone)."""
        x0, x1, back, front = self.extent()
        corners = [pose.apply((sx, sy, 0.0)) for sx in (x0, x1) for sy in (back, front)]
        xs = [c[0] for c in corners]
        ys = [c[1] for c in corners]
        return min(xs), max(xs), min(ys), max(ys)

    def z_range(self, z: float) -> tuple[float, float]:
        """The body's lowest and highest point with its frame `z` above the floor."""
        if self.bounds is not None:
            return z + self.bounds.lo[2], z + self.bounds.hi[2]
        return z, z + self.size[2]


def _carcass(
    w: float, d: float, h: float, plinth: float, shelves: Sequence[float] = ()
) -> tuple[tuple[Box, ...], Box, tuple[Level, ...]]:
    """Bottom block, back, sides and top of an open-fronted box, plus shelves.

    Returns the wall boxes, the interior region and the support levels.
    """
    t = WALL
    boxes = [
        Box((w / 2, d / 2, plinth / 2), (0.0, 0.0, plinth / 2)),
        Box((w / 2, t / 2, h / 2), (0.0, -d / 2 + t / 2, h / 2)),
        Box((t / 2, d / 2, h / 2), (-w / 2 + t / 2, 0.0, h / 2)),
        Box((t / 2, d / 2, h / 2), (w / 2 - t / 2, 0.0, h / 2)),
        Box((w / 2, d / 2, t / 2), (0.0, 0.0, h - t / 2)),
    ]
    x0, x1 = -w / 2 + t, w / 2 - t
    y0, y1 = -d / 2 + t, d / 2
    floors = [plinth]
    for z in shelves:
        boxes.append(Box((w / 2 - t, d / 2 - t / 2, t / 2), (0.0, t / 2, z)))
        floors.append(z + t / 2)
    ceilings = [z - t / 2 for z in shelves] + [h - t]
    m = 0.01  # keep footprints off the walls
    levels = tuple(
        Level(x0 + m, x1 - m, y0 + m, y1 - 0.02, f, c - f - 0.01)
        for f, c in zip(floors, ceilings, strict=True)
    )
    interior = Box(((x1 - x0) / 2, (y1 - y0) / 2, (h - t - plinth) / 2),
                   ((x0 + x1) / 2, (y0 + y1) / 2, (plinth + h - t) / 2))
    return tuple(boxes), interior, levels


def _side_door(w: float, d: float, z0: float, z1: float) -> DoorGeometry:
    """A door hinged on the fixture's left edge (-x), swinging out with +angle."""
    hh = (z1 - z0) / 2
    return DoorGeometry(
        joint="hinge",
        origin=(-w / 2, d / 2 + 0.003, (z0 + z1) / 2),
        axis=(0.0, 0.0, 1.0),
        open_value=HINGE_OPEN,
        boxes=(
            Box((w / 2 - 0.003, DOOR / 2, hh), (w / 2, DOOR / 2, 0.0)),
            Box((0.012, 0.015, min(0.12, hh / 2)), (w - 0.06, DOOR + 0.015, 0.0)),
        ),
        handle=(w - 0.06, DOOR + 0.04, 0.0),
    )


def _bottom_door(w: float, d: float, z0: float, z1: float) -> DoorGeometry:
    """An oven door hinged along its bottom edge, dropping forward with +angle."""
    hd = z1 - z0
    return DoorGeometry(
        joint="hinge",
        origin=(0.0, d / 2 + 0.003, z0),
        axis=(-1.0, 0.0, 0.0),
        open_value=HINGE_OPEN,
        boxes=(
            Box((w / 2 - 0.01, DOOR / 2, hd / 2), (0.0, DOOR / 2, hd / 2)),
            Box((w / 3, 0.015, 0.012), (0.0, DOOR + 0.015, hd - 0.05)),
        ),
        handle=(0.0, DOOR + 0.04, hd - 0.05),
    )


def _knob(w: float, d: float, z: float) -> KnobGeometry:
    return KnobGeometry(origin=(w / 2 - 0.1, d / 2 + 0.003, z), axis=(0.0, 1.0, 0.0))


def fixture_family(kind: str) -> str:
    """The geometry family a kind name belongs to; unknown kinds are 'storage'."""
    k = kind.lower()
    for words, family in (
        (("counter", "table", "island", "worktop"), "counter"),
        (("drawer",), "drawer"),
        (("fridge", "refrigerator", "freezer"), "fridge"),
        (("oven", "stove"), "oven"),
        (("cabinet", "cupboard", "pantry"), "cabinet"),
    ):
        if any(wd in k for wd in words):
            return family
    return "storage"


def fixture_geometry(spec: FixtureSpec) -> FixtureGeometry:
    """The shape of a fixture, from its kind; `opens` adds a door, `switchable` a knob."""
    family = fixture_family(spec.kind)
    knob: KnobGeometry | None = None
    door: DoorGeometry | None = None
    if family == "counter":
        w, d, h = 1.6, 0.6, 0.9
        carcass: tuple[Box, ...] = (Box((w / 2, d / 2, h / 2), (0.0, 0.0, h / 2)),)
        interior = Box((w / 2, d / 2, 0.3), (0.0, 0.0, h + 0.3))
        levels: tuple[Level, ...] = (Level(-w / 2 + 0.03, w / 2 - 0.03, -d / 2 + 0.03,
                                           d / 2 - 0.04, h, 0.5),)
        if spec.switchable:
            knob = _knob(w, d, h - 0.07)
        return FixtureGeometry(family, (w, d, h), carcass, interior, levels, None, knob,
                               (0.78, 0.74, 0.68, 1.0), surface=True)
    if family == "drawer":
        return _drawer_geometry(spec)
    if family == "fridge":
        w, d, h = 0.8, 0.7, 1.8
        carcass, interior, levels = _carcass(w, d, h, 0.1, shelves=(0.62, 1.17))
        if spec.opens:
            door = _side_door(w, d, 0.03, h - 0.01)
        if spec.switchable:
            knob = _knob(w, d, h + 0.04)
        color: RGBA = (0.93, 0.94, 0.96, 1.0)
    elif family == "oven":
        w, d, h = 0.7, 0.65, 0.9
        carcass, interior, levels = _carcass(w, d, 0.74, 0.28)
        carcass = (*carcass, Box((w / 2, d / 2, 0.08), (0.0, 0.0, 0.82)))  # control panel
        if spec.opens:
            door = _bottom_door(w, d, 0.28, 0.74)
        if spec.switchable:
            knob = _knob(w, d, 0.82)
        color = (0.25, 0.25, 0.27, 1.0)
    elif family == "cabinet":
        w, d, h = 1.2, 0.5, 1.0
        carcass, interior, levels = _carcass(w, d, h, 0.1, shelves=(0.55,))
        if spec.opens:
            door = _side_door(w, d, 0.04, h - 0.01)
        if spec.switchable:
            knob = _knob(w, d, h + 0.04)
        color = (0.62, 0.45, 0.3, 1.0)
    else:
        w, d, h = 0.8, 0.5, 0.9
        carcass, interior, levels = _carcass(w, d, h, 0.1, shelves=(0.5,))
        if spec.opens:
            door = _side_door(w, d, 0.04, h - 0.01)
        if spec.switchable:
            knob = _knob(w, d, h - 0.06)
        color = (0.5, 0.6, 0.55, 1.0)
    return FixtureGeometry(family, (w, d, h), carcass, interior, levels, door, knob, color)


def _drawer_geometry(spec: FixtureSpec) -> FixtureGeometry:
    """A drawer unit: solid below, a sliding drawer box near the top.

    The drawer box's interior is the container; it rides on the prismatic
    link, so items inside travel with it when it opens. Without `opens` the
    box is part of the carcass with no front panel (an open cubby).
    """
    w, d, h = 0.6, 0.55, 0.9
    t = WALL
    z0, z1 = 0.66, 0.86  # the cavity the drawer box slides in
    carcass: tuple[Box, ...] = (
        Box((w / 2, d / 2, z0 / 2), (0.0, 0.0, z0 / 2)),
        Box((w / 2, t / 2, (h - z0) / 2), (0.0, -d / 2 + t / 2, (h + z0) / 2)),
        Box((t / 2, d / 2, (h - z0) / 2), (-w / 2 + t / 2, 0.0, (h + z0) / 2)),
        Box((t / 2, d / 2, (h - z0) / 2), (w / 2 - t / 2, 0.0, (h + z0) / 2)),
        Box((w / 2, d / 2, (h - z1) / 2), (0.0, 0.0, (h + z1) / 2)),
    )
    bh, bt = 0.15, 0.012  # drawer box wall height and thickness
    bw = w / 2 - t - 0.005
    yb, yf = -d / 2 + t + 0.005, d / 2  # back of the box, the carcass front face
    cy, hy = (yb + yf) / 2, (yf - yb) / 2
    box = [
        Box((bw, hy, bt / 2), (0.0, cy, 0.002 + bt / 2)),
        Box((bw, bt / 2, bh / 2), (0.0, yb + bt / 2, bh / 2)),
        Box((bt / 2, hy, bh / 2), (-bw + bt / 2, cy, bh / 2)),
        Box((bt / 2, hy, bh / 2), (bw - bt / 2, cy, bh / 2)),
    ]
    fy = d / 2 + 0.003  # the drawer front sits just proud of the carcass front
    ix0, ix1 = -bw + bt, bw - bt
    iy0, iy1 = yb + bt, fy
    floor = 0.002 + bt
    interior = Box(((ix1 - ix0) / 2, (iy1 - iy0) / 2, (bh - floor) / 2 + 0.02),
                   (0.0, (iy0 + iy1) / 2, floor + (bh - floor) / 2 + 0.02))
    levels: tuple[Level, ...] = (
        Level(ix0 + 0.008, ix1 - 0.008, iy0 + 0.008, iy1 - 0.01, floor, bh - floor + 0.02),
    )
    door: DoorGeometry | None = None
    if spec.opens:
        front = Box((w / 2 - 0.004, DOOR / 2, (z1 - z0) / 2 + 0.015),
                    (0.0, fy + DOOR / 2, (z1 - z0) / 2))
        handle_box = Box((0.1, 0.015, 0.012), (0.0, fy + DOOR + 0.015, (z1 - z0) / 2))
        door = DoorGeometry(
            joint="slide",
            origin=(0.0, 0.0, z0),
            axis=(0.0, 1.0, 0.0),
            open_value=SLIDE_OPEN,
            boxes=(*box, front, handle_box),
            handle=(0.0, fy + DOOR + 0.04, (z1 - z0) / 2),
            mass=3.0,
        )
    else:
        carcass = carcass + tuple(
            Box(b.half, (b.center[0], b.center[1], b.center[2] + z0)) for b in box
        )
        ic = interior.center
        interior = Box(interior.half, (ic[0], ic[1], ic[2] + z0))
        levels = tuple(Level(lv.x0, lv.x1, lv.y0, lv.y1, lv.z + z0, lv.height) for lv in levels)
    knob = _knob(w, d, h - 0.04) if spec.switchable else None
    return FixtureGeometry("drawer", (w, d, h), carcass, interior, levels, door, knob,
                           (0.66, 0.5, 0.34, 1.0))


# ---------------------------------------------------------------- items


@dataclass(frozen=True)
class ItemGeometry:
    """An item's collision shape, from its kind name."""

    shape: str  # "vessel", "box" or "sphere"
    half: Vec3  # bounding-box half extents in the item frame (origin at the centre)
    mass: float
    color: RGBA
    wall: float = 0.0  # vessel wall thickness
    bottom: float = 0.0  # vessel bottom thickness
    extra: dict[str, float] = field(default_factory=dict)
    # An AbeSim model: its bounding box's centre in the URDF's frame (the item's
    # own frame is that centre), and the URDF it was measured from.
    offset: Vec3 = (0.0, 0.0, 0.0)
    model: str | None = None

    @property
    def vessel(self) -> bool:
        return self.shape == "vessel"

    @property
    def radius(self) -> float:
        return self.half[0]

    @property
    def interior(self) -> Box:
        """What counts as inside the vessel, in its frame (up to a little above the rim)."""
        r = min(self.half[0], self.half[1]) - self.wall
        zb = -self.half[2] + self.bottom
        top = self.half[2] + 0.06
        return Box((r, r, (top - zb) / 2), (0.0, 0.0, (top + zb) / 2))

    @property
    def level(self) -> Level:
        """Where things can be set down inside the vessel: its inscribed square."""
        s = (min(self.half[0], self.half[1]) - self.wall) / math.sqrt(2.0)
        return Level(-s, s, -s, s, -self.half[2] + self.bottom, 2 * self.half[2] + 0.1)


def _size_factor(kind: str) -> float:
    k = kind.lower()
    if "small" in k or "mini" in k:
        return 0.75
    if "large" in k or "big" in k:
        return 1.3
    return 1.0


def item_geometry(kind: str) -> ItemGeometry:
    """A primitive shape chosen from words in the kind name (see the module doc)."""
    k = kind.lower()
    f = _size_factor(kind)
    words = re.split(r"[^a-z0-9]+", re.sub(r"(?<=[a-z0-9])(?=[A-Z])", " ", kind).lower())
    if "cup" in words or "mug" in words:  # as words: a cupcake holds nothing
        return ItemGeometry("vessel", (0.04 * f, 0.04 * f, 0.045 * f), 0.15 * f,
                            (0.92, 0.9, 0.85, 1.0), wall=0.005, bottom=0.008)
    if any(w in k for w in ("bowl", "pot", "pan", "colander")):
        if "pot" in k:
            r, h = 0.12, 0.14
        elif "pan" in k:
            r, h = 0.13, 0.05
        elif "colander" in k:
            r, h = 0.11, 0.09
        else:
            r, h = 0.1, 0.08
        return ItemGeometry("vessel", (r * f, r * f, h * f / 2), 0.4 * f,
                            (0.85, 0.85, 0.9, 1.0), wall=0.008, bottom=0.012)
    for word, full in (
        ("knife", (0.3, 0.035, 0.02)),
        ("whisk", (0.28, 0.06, 0.06)),
        ("spoon", (0.22, 0.045, 0.02)),
        ("spatula", (0.3, 0.08, 0.02)),
    ):
        if word in k:
            return ItemGeometry("box", _half(full, f), 0.1, (0.7, 0.72, 0.75, 1.0))
    for word, r, color in (
        ("onion", 0.04, (0.8, 0.65, 0.4, 1.0)),
        ("apple", 0.04, (0.8, 0.1, 0.1, 1.0)),
        ("tomato", 0.035, (0.9, 0.2, 0.15, 1.0)),
        ("orange", 0.04, (1.0, 0.55, 0.0, 1.0)),
        ("egg", 0.025, (0.95, 0.92, 0.85, 1.0)),
        ("berry", 0.015, (0.85, 0.1, 0.2, 1.0)),
    ):
        if word in k:
            rr = r * f
            return ItemGeometry("sphere", (rr, rr, rr), 0.15, color)
    for word, full in (
        ("tray", (0.36, 0.26, 0.03)),
        ("sheet", (0.36, 0.26, 0.015)),
        ("board", (0.35, 0.22, 0.02)),
    ):
        if word in k:
            return ItemGeometry("box", _half(full, f), 0.3, (0.35, 0.35, 0.38, 1.0))
    for word, full in (
        ("butter", (0.12, 0.06, 0.05)),
        ("bag", (0.14, 0.09, 0.2)),
        ("cheese", (0.1, 0.08, 0.06)),
        ("bottle", (0.07, 0.07, 0.25)),
    ):
        if word in k:
            return ItemGeometry("box", _half(full, f), 0.25, (0.95, 0.93, 0.8, 1.0))
    return ItemGeometry("box", _half((0.1, 0.1, 0.1), f), 0.2, (0.4, 0.6, 0.8, 1.0))


def _half(full: Vec3, f: float) -> Vec3:
    return (full[0] * f / 2, full[1] * f / 2, full[2] * f / 2)


# ---------------------------------------------------------------- free space


def centre_bounds(level: Level, half: Vec3) -> tuple[float, float, float, float] | None:
    """Where on `level` the centre of a box of `half` extents may lie (x0, x1, y0,
    y1), or None when the box is too tall or too wide for it."""
    if 2 * half[2] > level.height + 1e-9:
        return None
    cx0, cx1 = level.x0 + half[0], level.x1 - half[0]
    cy0, cy1 = level.y0 + half[1], level.y1 - half[1]
    if cx0 > cx1 + 1e-9 or cy0 > cy1 + 1e-9:
        return None
    return cx0, cx1, cy0, cy1


def find_spot(
    level: Level,
    half: Vec3,
    obstacles: Sequence[tuple[Vec3, Vec3]],
    gap: float = 0.01,
    step: float = 0.02,
    prefer: tuple[float, float] | None = None,
) -> tuple[float, float] | None:
    """A footprint centre on `level` for a box of `half` extents (container
    frame) that overlaps none of the `obstacles` (container-frame AABBs).

    Candidates go from the back row forward, each row left to right (first
    fit packs tightest), or nearest to `prefer` first when it is given.
    """
    bounds = centre_bounds(level, half)
    if bounds is None:
        return None
    cx0, cx1, cy0, cy1 = bounds
    z0, z1 = level.z + 0.004, level.z + 2 * half[2]
    relevant = [
        (lo, hi) for lo, hi in obstacles if lo[2] < z1 and hi[2] > z0
        and hi[0] > level.x0 - gap and lo[0] < level.x1 + gap
        and hi[1] > level.y0 - gap and lo[1] < level.y1 + gap
    ]
    nx = max(1, int((cx1 - cx0) / step) + 1)
    ny = max(1, int((cy1 - cy0) / step) + 1)
    xs = [cx0 + i * (cx1 - cx0) / (nx - 1) if nx > 1 else (cx0 + cx1) / 2 for i in range(nx)]
    ys = [cy0 + j * (cy1 - cy0) / (ny - 1) if ny > 1 else (cy0 + cy1) / 2 for j in range(ny)]
    if prefer is None:
        candidates: Iterator[tuple[float, float]] = ((x, y) for y in ys for x in xs)
    else:
        px, py = prefer
        candidates = iter(sorted(((x, y) for y in ys for x in xs),
                                 key=lambda c: (c[0] - px) ** 2 + (c[1] - py) ** 2))
    for x, y in candidates:
        if all(
            x + half[0] + gap <= lo[0] or x - half[0] - gap >= hi[0]
            or y + half[1] + gap <= lo[1] or y - half[1] - gap >= hi[1]
            for lo, hi in relevant
        ):
            return x, y
    return None


Box3 = tuple[Vec3, Vec3]  # lo, hi in the world


def inside_box(pos: Vec3, box: Box3) -> bool:
    """Whether a point lies in a world box (holding_box's)."""
    (x0, y0, z0), (x1, y1, z1) = box
    return x0 <= pos[0] <= x1 and y0 <= pos[1] <= y1 and z0 <= pos[2] <= z1


def holding_box(regions: Sequence[Box], frame: Pose, margin: float = 0.03) -> Box3:
    """The world box around the regions of a container that hold things, grown by
    `margin`, more than the holding tests grow them (sim/perception.py and
    sim/heat.py: 0.01 m): no point they count as held lies outside. The cheap
    test before the exact one in the container's frame."""
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    for b in regions:
        c = frame.apply(b.center)
        h = rotated_half_extents(frame.orn, (b.half[0] + margin, b.half[1] + margin,
                                             b.half[2] + margin))
        for i in range(3):
            lo[i], hi[i] = min(lo[i], c[i] - h[i]), max(hi[i], c[i] + h[i])
    return (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2])
