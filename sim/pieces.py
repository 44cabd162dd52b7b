"""Cutting and peeling change the world: new bodies for pieces and peel.

A cut (sim.skills.Cut) calls `Slicer.stroke` after each stroke: stroke i of n cuts
slice i off the item's far end (along its own x axis) as a new body, and the item
becomes the shorter rest; the last stroke turns the rest into the last piece and
the item is gone from the kitchen (and so from every later snapshot). An abort in
the middle of a cut finds the item shorter and the pieces cut so far. A peel calls
`peel` after its last stroke: the item stays where it is, flagged peeled
(world.pieces.PEELED), and its peel lies next to it.

Pieces and peel are plain boxes (the item's colour; a peel brown and thin): a
kitchen's shapes, not AbeSim's meshes. They rest where they were made, with a few
millimetres between them, and take the item's temperature. Names and kinds come
from world.pieces (the recipe decides them at load, so classification is done
before the run).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, Protocol

from sim.bodies import body_pose
from sim.geometry import Pose, quat_yaw, yaw_quat
from sim.heat import HeatModel
from sim.layout import ItemGeometry
from world.pieces import PEELED, peel_kind
from world.scene import ItemSpec

GAP = 0.005  # metres between two pieces, so that they rest apart
PEEL_COLOR = (0.55, 0.4, 0.2, 1.0)
PEEL_THICKNESS = 0.006


class CuttableKitchen(Protocol):
    """What making pieces needs of a built kitchen (sim.kitchen.Kitchen has it)."""

    items: dict[str, Any]  # name -> sim.handles.ItemBody
    heat: HeatModel

    @property
    def client(self) -> Any: ...
    def add_body(self, spec: ItemSpec, geom: ItemGeometry, pose: Pose) -> None: ...
    def remove_body(self, name: str) -> None: ...


def _upright(pose: Pose) -> Pose:
    """Where an item is, turned only about the vertical: pieces lie flat whatever it did."""
    return Pose(pose.pos, yaw_quat(quat_yaw(pose.orn)))


def _box(half: tuple[float, float, float], mass: float, color: tuple[float, ...]
         ) -> ItemGeometry:
    return ItemGeometry("box", half, max(mass, 0.01), color)  # type: ignore[arg-type]


@dataclass
class Slicer:
    """One cut of `item` into `names` (one piece per stroke); see the module docstring."""

    kitchen: CuttableKitchen
    item: str
    names: Sequence[str]
    _frame: Pose | None = None
    _geom: ItemGeometry | None = None
    _spec: ItemSpec | None = None

    def stroke(self, done: int) -> None:
        """Stroke `done` (1-based) has ended: cut its piece off."""
        k = self.kitchen
        n = len(self.names)
        if not 1 <= done <= n or (self._frame is None and self.item not in k.items):
            return
        if self._frame is None:  # the first stroke: the whole item's frame and size
            it = k.items[self.item]
            self._frame = _upright(body_pose(k.client, it.body))
            self._geom, self._spec = it.geom, it.spec
        assert self._geom is not None and self._spec is not None
        hx, hy, hz = self._geom.half
        width = 2 * hx / n
        temperature = k.heat.of(self.item)
        mass = self._geom.mass / n
        color = self._geom.color
        piece = replace(self._spec, name=self.names[done - 1], at="", pose=None,
                        origin=self.item, store_in=None, temperature=None)
        # slice `done` spans [-hx + (done-1) w, -hx + done w]; pieces cut earlier lie
        # a gap further out each, so none overlaps the next
        x = -hx + (done - 0.5) * width - GAP * (n - done + 1)
        k.remove_body(self.item)
        k.add_body(piece, _box((width / 2, hy, hz), mass, color),
                   self._frame.compose(Pose((x, 0.0, 0.001))))
        k.heat.add(piece.name, temperature)
        if done < n:  # the rest: slices done+1 .. n
            rest = (n - done) * width / 2
            k.add_body(self._spec, _box((rest, hy, hz), mass * (n - done), color),
                       self._frame.compose(Pose((done * width / 2, 0.0, 0.001))))
            k.heat.add(self.item, temperature)


def peel(kitchen: CuttableKitchen, item: str, name: str) -> None:
    """Peel `item`: it is flagged peeled, and its peel `name` lies beside it."""
    k = kitchen
    if item not in k.items or name in k.items:
        return
    it = k.items[item]
    it.spec = replace(it.spec, properties={**it.spec.properties, PEELED: True})
    pose = _upright(body_pose(k.client, it.body))
    hx, hy, hz = it.geom.half
    half = (hx, hy, PEEL_THICKNESS / 2)
    # beside the item along its y axis, resting where the item's bottom is
    beside = Pose((0.0, -(hy + GAP + hy), -hz + PEEL_THICKNESS / 2 + 0.001))
    spec = ItemSpec(name, peel_kind(it.spec.kind), at="", origin=item)
    k.add_body(spec, _box(half, 0.01, PEEL_COLOR), pose.compose(beside))
    k.heat.add(name, k.heat.of(item))
