"""The room a storage has, as sim/room.py packs it: answering each item shape once
per storage gives the same room as trying every item."""

from __future__ import annotations

import math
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
            ignore = room._far(k, world, storage)
            assert room.room_in(k, storage, items, ignore) == _room_trying_every_item(
                k, storage, items, ignore), storage
            compared += 1
        assert compared >= 10  # counters, fridges, cabinets and drawers with many to take
    finally:
        k.close()
