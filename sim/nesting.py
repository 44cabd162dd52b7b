"""Whether an item fits the vessel a scene starts it in, and how much smaller it
must be built if not.

A scene that puts `small_bowl` (a Bowl) in `large_bowl` (a Bowl too) means a
bowl in a bowl: kinds carry one size each, so the inner one is built scaled
down until it stands on the outer one's floor. Only a nesting that would need
an item shrunk past `MIN_SCALE` (a pot in a cup) is refused, since no
reading of it is sensible. The fit is the one `sim.perception.find_placement`
tests (a footprint on the vessel's inscribed square, its height under the
level's), so an item scaled here is an item the builder can place. Plain
geometry, no pybullet: the executive checks a scene with it before the
simulation starts, and the kitchen scales with it as it builds.
"""

from __future__ import annotations

import math
from dataclasses import replace

from sim.layout import ItemGeometry

MIN_SCALE = 0.5  # below this a nesting is not a smaller copy but a different thing
ROOM = 0.005  # the fit is rounded down to leave at least this fraction of room


class NestingError(ValueError):
    """An item the scene puts where it cannot go (a pot in a cup, an apple in a
    knife); `item` is the inner item's name, so a caller can point at its entry."""

    def __init__(self, item: str, message: str) -> None:
        super().__init__(message)
        self.item = item
        self.message = message


def across(geom: ItemGeometry) -> float:
    """An item's size for messages: its widest horizontal extent, in metres."""
    return 2.0 * max(geom.half[0], geom.half[1])


def fit_scale(inner: ItemGeometry, vessel: ItemGeometry) -> float:
    """The uniform scale (at most 1, rounded down to hundredths) at which `inner`,
    standing as built, fits on the floor of the empty `vessel`."""
    level = vessel.level
    hx, hy, hz = inner.half
    width, depth = level.x1 - level.x0, level.y1 - level.y0
    # A box may stand turned a quarter (find_placement tries yaw 0 and pi/2).
    flat = max(min(width / (2 * hx), depth / (2 * hy)), min(width / (2 * hy), depth / (2 * hx)))
    exact = min(flat, level.height / (2 * hz))
    if exact >= 1.0:
        return 1.0
    return math.floor(exact * (1.0 - ROOM) * 100.0) / 100.0


def scaled(geom: ItemGeometry, factor: float) -> ItemGeometry:
    """`geom` uniformly scaled: extents, walls, bottom and model offset; the mass
    as a solid's (with the cube of the factor)."""
    if factor == 1.0:
        return geom
    return replace(
        geom,
        half=_times(geom.half, factor),
        mass=geom.mass * factor ** 3,
        wall=geom.wall * factor,
        bottom=geom.bottom * factor,
        offset=_times(geom.offset, factor),
        extra={k: v * factor for k, v in geom.extra.items()},
    )


def nest_scale(name: str, kind: str, geom: ItemGeometry, vessel_name: str,
               vessel_kind: str, vessel: ItemGeometry) -> float:
    """The scale `name` is built at in `vessel_name` (1.0 when it fits as it is);
    NestingError when the vessel holds nothing or the item would have to shrink
    below MIN_SCALE."""
    if not vessel.vessel:
        raise NestingError(name, f"{name} cannot go inside {vessel_name} ({vessel_kind} is "
                           "not a vessel: put it in a bowl or a pot, or on a fixture)")
    factor = fit_scale(geom, vessel)
    if factor < MIN_SCALE:
        raise NestingError(name, f"{name} ({kind}, {across(geom):.2f} m) cannot go inside "
                           f"{vessel_name} ({vessel_kind}, {across(vessel):.2f} m)")
    return factor


def scale_note(name: str, factor: float, vessel_name: str) -> str:
    """The report's words for an item built smaller to fit its vessel."""
    return f"{name} scaled to {factor:.2f} to fit inside {vessel_name}"


def _times(v: tuple[float, float, float], f: float) -> tuple[float, float, float]:
    return (v[0] * f, v[1] * f, v[2] * f)
