"""A scene built in the simulation, with what only the simulation can find wrong
with it (no room left in a bowl that already holds three apples) said as input
errors at the item's entry, never as a traceback.

What can be told from the scene's records alone (a pot inside a cup, an apple
inside a knife) is refused while the scene is read (`scene_records`); this is
the rest, which needs the bodies placed.
"""

from __future__ import annotations

from typing import Any

from executive.errors import InputError
from sim.kitchen import Kitchen
from sim.layout import SceneLayoutError
from sim.nesting import NestingError
from world.scene import Scene


def build_kitchen(scene: Scene, **options: Any) -> Kitchen:
    """`Kitchen(scene, **options)`; InputError `where: message` when an item cannot
    be put where the scene starts it."""
    try:
        return Kitchen(scene, **options)
    except NestingError as err:
        item = scene.item(err.item)
        where = item.where if item is not None and item.where else f"{scene.source}:1"
        raise InputError([f"{where}: {err.message}"]) from err
    except SceneLayoutError as err:  # a fixture with no place the robot can reach
        line = scene.lines.get(err.subject, 1)
        raise InputError([f"{scene.source}:{line}: the scene cannot be built: {err}"]) from err
