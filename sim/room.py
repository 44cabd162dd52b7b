"""How many more things a storage can take, measured in its free space.

A storage is full when the simulation cannot set the next thing down in it,
not when a count says so: a fridge holds as many onions as its shelves have
room for. At mapping time the planner needs that as a number per storage
(pddl/kitchen.pddl counts slots), so `measure_room` packs the items a cleanup
may bring into each storage, one after another, the largest first, on the
same free-space search Place uses (sim.layout.find_spot over the levels and
the other items' boxes, as perception.find_placement does; `first_spot` is
the same search, vectorised). Each item packed becomes a virtual box the
next must avoid; no body is created, nothing moves. An item that fits
nowhere even alone is `unfit` (the planner will not bring it); one that fits
alone but not beside the larger ones packed before it only ends `every`.

It reads pybullet (frames, item poses), so it runs on the tick thread with
the snapshot; the result rides in the WorldState (FixtureState.room,
room_for_all, unfit), which planning reads off the tick thread.

A storage's room is kept per kitchen, keyed by what it depends on as the
snapshot reads it: the items to pack, the storage's door, and the boxes of
every item near it that counts as an obstacle (the same within 5 mm). A look in a big kitchen
(160 storages, 400 items: 2.4 s of packing, each item shape tried once per
storage) then measures again only the storages the robot has changed since
the last look.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from sim.geometry import Vec3, yaw_quat
from sim.layout import ItemGeometry, Level, centre_bounds
from sim.perception import container_frame, container_levels, local_half, obstacles
from world.state import WorldState

if TYPE_CHECKING:
    from sim.handles import KitchenHandles

Box3 = tuple[Vec3, Vec3]  # lo, hi in a container's frame
# The turns an item is tried in, square to the storage (as a scene is built).
_YAWS = (0.0, math.pi / 2)


@dataclass(frozen=True)
class Room:
    """One storage's measured room for the items that may come (see the module)."""

    fits: int  # how many of them fit, packed largest first
    every: bool  # all of them fit
    unfit: tuple[str, ...]  # those that fit nowhere in it, even alone


def _size(geom: ItemGeometry) -> tuple[float, float]:
    """Footprint, then height: the packing order (largest first)."""
    h = geom.half
    return (h[0] * h[1], h[2])


def first_spot(level: Level, half: Vec3, obstacles: Sequence[Box3] | np.ndarray,
               gap: float = 0.01, step: float = 0.02) -> tuple[float, float] | None:
    """What sim.layout.find_spot answers without `prefer`: the first free point
    of the same grid in the same order (rows from the back, each left to
    right), by the same test, found faster. A full shelf is where the room
    test spends its time (find_spot tries every grid point against every box:
    50-80 ms for a stuffed fridge, 20 ms for a long counter).

    Only grid points that touch something on their left and behind need
    trying: the first free point cannot move a step back (a box, or the back
    row, stops it) nor a step left (the same), so its column is the first one
    clear of some box's right side (or the first column) and its row the
    first one clear of some box's front (or the first row). Those columns and
    rows are found with find_spot's own comparisons, so the answer is the same."""
    bounds = centre_bounds(level, half)
    if bounds is None:
        return None
    cx0, cx1, cy0, cy1 = bounds
    nx = max(1, int((cx1 - cx0) / step) + 1)
    ny = max(1, int((cy1 - cy0) / step) + 1)
    # the grid as find_spot computes it, float for float
    gx = cx0 + np.arange(nx) * (cx1 - cx0) / (nx - 1) if nx > 1 else np.array([(cx0 + cx1) / 2])
    gy = cy0 + np.arange(ny) * (cy1 - cy0) / (ny - 1) if ny > 1 else np.array([(cy0 + cy1) / 2])
    b = np.asarray(obstacles, dtype=float).reshape(-1, 6)
    z0, z1 = level.z + 0.004, level.z + 2 * half[2]
    b = b[(b[:, 2] < z1) & (b[:, 5] > z0) & (b[:, 3] > level.x0 - gap) & (b[:, 0] < level.x1 + gap)
          & (b[:, 4] > level.y0 - gap) & (b[:, 1] < level.y1 + gap)]
    if len(b) == 0:
        return float(gx[0]), float(gy[0])
    lo_x, lo_y, hi_x, hi_y = b[:, 0], b[:, 1], b[:, 3], b[:, 4]
    cols = _first_clear(gx[None, :] - half[0] - gap >= hi_x[:, None])
    rows = _first_clear(gy[None, :] - half[1] - gap >= hi_y[:, None])
    x = gx[cols][None, :, None]
    y = gy[rows][:, None, None]
    clear_x = (x + half[0] + gap <= lo_x) | (x - half[0] - gap >= hi_x)  # 1 x cols x m
    clear_y = (y + half[1] + gap <= lo_y) | (y - half[1] - gap >= hi_y)  # rows x 1 x m
    hits = np.flatnonzero((clear_x | clear_y).all(axis=2))  # rows x cols, back rows first
    if hits.size == 0:
        return None
    j, i = divmod(int(hits[0]), len(cols))
    return float(gx[cols[i]]), float(gy[rows[j]])


def _first_clear(clear: np.ndarray) -> np.ndarray:
    """Sorted grid indices: 0, and per box the first index past it (boxes x grid)."""
    past = clear.any(axis=1)
    found = np.sort(np.concatenate(([0], clear.argmax(axis=1)[past])))
    # (np.unique's answer; np.unique imports numpy.ma, 45 ms of a paper run's start)
    return found[np.concatenate(([True], found[1:] != found[:-1]))]


def _spot(levels: Sequence[Level], halves: Sequence[Vec3],
          boxes: np.ndarray) -> np.ndarray | None:
    """The box (lo xyz, hi xyz) an item of one of `halves` would fill on the
    first level with room for it."""
    for level in levels:
        for half in halves:
            xy = first_spot(level, half, boxes)
            if xy is not None:
                x, y = xy
                return np.array([x - half[0], y - half[1], level.z,
                                 x + half[0], y + half[1], level.z + 2 * half[2]])
    return None


def room_in(k: KitchenHandles, storage: str, items: Sequence[str],
            ignore: set[str]) -> Room | None:
    """`storage`'s room for `items` (None: not a container). `ignore`: no
    obstacles (held things and what they hold hang nowhere; far things are in
    no storage of this one's). A fixture with no level to set things on has
    room for none of them."""
    frame = container_frame(k, storage)
    if frame is None:
        return None
    levels = container_levels(k, storage)
    if not levels:
        return Room(0, False, tuple(sorted(items)))
    fixed = np.array([(*lo, *hi) for lo, hi in obstacles(k, frame, ignore | {storage})],
                     dtype=float).reshape(-1, 6)
    boxes = fixed  # the fixed ones and the packed ones
    fits = 0
    every = True
    unfit: list[str] = []
    ordered = sorted((n for n in items if n in k.items),
                     key=lambda n: _size(k.items[n].geom), reverse=True)
    # Items of one shape get one answer: a shape that found no spot finds none until
    # something more is packed, and whether it fits alone never changes (a counter
    # that may take 300 items of 15 kinds searched 300 times, twice: 0.1-0.2 s a
    # storage of a 400-item kitchen, measured).
    no_spot: set[tuple[Vec3, ...]] = set()
    alone: dict[tuple[Vec3, ...], bool] = {}
    for name in ordered:
        geom = k.items[name].geom
        halves = tuple(dict.fromkeys(local_half(geom, yaw_quat(y)) for y in _YAWS))
        box = None if halves in no_spot else _spot(levels, halves, boxes)
        if box is None:
            no_spot.add(halves)
        if box is None and fits:
            every = False
            if halves not in alone:
                alone[halves] = _spot(levels, halves, fixed) is not None
            if alone[halves]:
                continue  # it fits, but not beside the larger ones before it
        if box is None:
            unfit.append(name)
            every = False
            continue
        boxes = np.vstack((box, boxes))  # the newest first: the next is likeliest to meet it
        no_spot.clear()
        fits += 1
    return Room(fits, every, tuple(sorted(unfit)))


def _far(k: KitchenHandles, spots: tuple[list[str], np.ndarray], storage: str) -> set[str]:
    """Items too far from `storage` to stand in it (its frame's origin is within
    its bounds, so twice its diagonal is a safe reach): left out of its obstacles,
    which otherwise turns every item of the kitchen into its frame. `spots`:
    every item's name and floor position (_spots), read once per look (per
    storage, 400 items took 20 ms a look at 160 storages, measured)."""
    fb = k.fixtures[storage]
    w, d, h = fb.geom.size
    reach = 2.0 * math.sqrt(w * w + d * d + h * h) + 0.3
    x, y, _ = fb.pose.pos
    names, xy = spots
    if not names:
        return set()
    far = np.hypot(xy[:, 0] - x, xy[:, 1] - y) > reach
    return {names[i] for i in np.flatnonzero(far)}


def _spots(world: WorldState) -> tuple[list[str], np.ndarray]:
    names = list(world.items)
    xy = np.array([world.items[n].position[:2] for n in names], dtype=float).reshape(-1, 2)
    return names, xy


_Kept = dict[Hashable, list[tuple[np.ndarray, "Room | None"]]]
_MEASURED: weakref.WeakKeyDictionary[object, _Kept] = weakref.WeakKeyDictionary()
_KEPT = 4096  # arrangements kept per kitchen (a storage, its items, door and obstacles)
_PER_KEY = 4  # rooms kept per arrangement (the obstacles' boxes differ)


_GRAIN = 0.005  # m: boxes that moved less than this are the same obstacles (items settle)


def _boxes(world: WorldState) -> tuple[list[str], np.ndarray]:
    """Every item's name and box (a row of 6), sorted by name: once per look, for
    every storage's key."""
    names = sorted(world.items)
    rows = np.array([[c for corner in world.items[n].aabb for c in corner] for n in names],
                    dtype=float).reshape(len(names), 6)
    return names, rows


def _room_key(world: WorldState, storage: str, items: Sequence[str], ignore: set[str],
              boxes: tuple[list[str], np.ndarray]) -> tuple[Hashable, np.ndarray]:
    """What `room_in` reads, as the snapshot has it: the items, the door and which
    items are obstacles to it (the key), and those obstacles' boxes (compared
    within _GRAIN: a box on a fixed grid flipped a cell when an item settled by
    a fraction of a millimetre, and 14 of 160 storages were packed again at an
    abort's look, measured)."""
    state = world.fixtures[storage]
    door = None if state.door_joint is None else round(state.door_joint, 3)
    names, rows = boxes
    keep = [i for i, n in enumerate(names) if n not in ignore]
    key = (storage, tuple(items), door, tuple(names[i] for i in keep))
    return key, rows[keep]


def _kept_room(kept: _Kept, key: Hashable, rows: np.ndarray) -> tuple[bool, Room | None]:
    for seen, room in kept.get(key, ()):
        if seen.shape == rows.shape and (not len(rows)
                                         or float(np.abs(seen - rows).max()) <= _GRAIN):
            return True, room
    return False, None


def measure_room(k: KitchenHandles, world: WorldState,
                 wanted: Mapping[str, Sequence[str]]) -> WorldState:
    """`world` with every storage carrying its room for the items `wanted` names
    for it (those already in it are left out; none named: room for nothing,
    which is all that may come)."""
    carried: set[str] = set()
    for name, item in world.items.items():
        if item.held_by is not None:
            carried |= {name, *world.inside_transitively(name)}
    fixtures = dict(world.fixtures)
    kept = _MEASURED.setdefault(k, {})
    boxes = _boxes(world)
    spots = _spots(world)
    for storage in k.fixtures:
        state = fixtures.get(storage)
        if state is None:
            continue
        inside = world.inside_transitively(storage)
        items = [n for n in wanted.get(storage, ()) if n not in inside]
        if not items:  # nothing may come: room for all of it, no need to look
            fixtures[storage] = replace(state, room=0, room_for_all=True, unfit=())
            continue
        ignore = carried | _far(k, spots, storage)
        key, rows = _room_key(world, storage, items, ignore, boxes)
        found, room = _kept_room(kept, key, rows)
        if not found:
            room = room_in(k, storage, items, ignore)
            if len(kept) >= _KEPT:
                kept.clear()
            seen = kept.setdefault(key, [])
            if len(seen) >= _PER_KEY:
                seen.pop(0)
            seen.append((rows, room))
        if room is not None:
            fixtures[storage] = replace(state, room=room.fits, room_for_all=room.every,
                                        unfit=room.unfit)
    return replace(world, fixtures=fixtures)


def look(k: KitchenHandles,
         wanted: Callable[[WorldState], Mapping[str, Sequence[str]]]) -> WorldState:
    """A snapshot with the room measured for what `wanted` (the planner's
    placement rules, asked of this snapshot) says may go where."""
    world = k.snapshot()
    return measure_room(k, world, wanted(world))
