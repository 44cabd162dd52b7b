"""The room a storage has, as sim/room.py packs it: answering each item shape once
per storage gives the same room as trying every item."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

import sim.room as room
from executive.inputs.recipe import load_recipe
from executive.inputs.scene_build import build_kitchen
from executive.runner import classify_scene
from executive.tools.bench_scale import write_kitchen
from ontology_client.classifier import Classifier
from planning.planner import CleanupPlanner
from sim.geometry import yaw_quat
from sim.perception import container_frame, container_levels, local_half, obstacles


def _room_trying_every_item(k, storage: str, items: list[str], ignore: set[str]):
    """The packing as it was written first: every item searched for, in turn."""
    frame = container_frame(k, storage)
    levels = container_levels(k, storage)
    if frame is None or not levels:
        return None
    fixed = np.array([(*lo, *hi) for lo, hi in obstacles(k, frame, ignore | {storage})],
                     dtype=float).reshape(-1, 6)
    boxes, fits, every, unfit = fixed, 0, True, []
    ordered = sorted((n for n in items if n in k.items),
                     key=lambda n: room._size(k.items[n].geom), reverse=True)
    for name in ordered:
        geom = k.items[name].geom
        halves = list(dict.fromkeys(local_half(geom, yaw_quat(y)) for y in (0.0, math.pi / 2)))
        box = room._spot(levels, halves, boxes)
        if box is None and fits:
            every = False
            if room._spot(levels, halves, fixed) is not None:
                continue
        if box is None:
            unfit.append(name)
            every = False
            continue
        boxes = np.vstack((box, boxes))
        fits += 1
    return room.Room(fits, every, tuple(sorted(unfit)))


def test_packing_each_shape_once_gives_the_room_trying_every_item_gives(tmp_path: Path):
    recipe = load_recipe(write_kitchen(tmp_path, 100))
    types = classify_scene(recipe.scene, Classifier("local"), recipe.made_items).types
    planner = CleanupPlanner(types)
    k = build_kitchen(recipe.scene)
    try:
        for _ in range(3):
            k.tick()
        world = k.snapshot()
        wanted = planner.room_wanted(world, None)
        compared = 0
        for storage, items in sorted(wanted.items()):
            inside = world.inside_transitively(storage)
            items = [n for n in items if n not in inside]
            if len(items) < 10:
                continue
            ignore = room._far(k, room._spots(world), storage)
            assert room.room_in(k, storage, items, ignore) == _room_trying_every_item(
                k, storage, items, ignore), storage
            compared += 1
        assert compared >= 10  # counters, fridges, cabinets and drawers with many to take
    finally:
        k.close()


def test_a_storage_is_packed_again_only_when_an_obstacle_moved_more_than_the_grain(
        tmp_path: Path, monkeypatch):
    recipe = load_recipe(write_kitchen(tmp_path, 20))
    types = classify_scene(recipe.scene, Classifier("local"), recipe.made_items).types
    planner = CleanupPlanner(types)
    k = build_kitchen(recipe.scene)
    try:
        k.tick()
        world = k.snapshot()
        wanted = planner.room_wanted(world, None)
        packed: list[str] = []
        real = room.room_in

        def counted(k, storage, items, ignore):
            packed.append(storage)
            return real(k, storage, items, ignore)

        monkeypatch.setattr(room, "room_in", counted)
        first = room.measure_room(k, world, wanted)
        assert packed  # a new kitchen: measured
        rooms = {f: s.room for f, s in first.fixtures.items()}

        def shifted(dx: float):
            name = next(n for n, s in world.items.items() if s.at == "counter1")
            item = world.items[name]
            lo, hi = item.aabb
            box = ((lo[0] + dx, lo[1], lo[2]), (hi[0] + dx, hi[1], hi[2]))
            return replace(world, items={**world.items, name: replace(item, aabb=box)})

        packed.clear()
        again = room.measure_room(k, shifted(0.004), wanted)  # settled by 4 mm: the same
        assert packed == [] and {f: s.room for f, s in again.fixtures.items()} == rooms
        room.measure_room(k, shifted(0.02), wanted)  # moved 2 cm: near storages again
        assert packed and "counter1" in packed
    finally:
        k.close()
