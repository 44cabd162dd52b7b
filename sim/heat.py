"""Heat: every item's temperature, a first-order model in simulated time.

AbeSim tracks a temperature per item (its dumps' `customStateVariables.temperature`,
20 C for most things, 150-240 C on an oven's shelf while it is on, 4 C on the fridge's
shelves). Here each item relaxes towards the temperature of where it is:

- in or on an oven that is on (its cavity or its hob): OVEN_C, with time constant
  HEAT_TAU_S;
- in a fridge: FRIDGE_C, with COOL_TAU_S;
- anywhere else, held included: room temperature (world.state.ROOM_C), with COOL_TAU_S.

The update is the exact solution for a constant surrounding over the elapsed time,
T <- A + (T - A) exp(-dt / tau), so a large tick or a batch of ticks gives the same
curve as many small ones. Where an item is comes from physics (its position inside
the fixture's containment region, not from a plan), read every UPDATE_S of simulated
time: a few pose reads per item, nothing like a full snapshot per tick.

The constants are a toy kitchen's, not a material model (its recipes bake for
seconds): a 3 s bake takes a tray from 20 C to about 60 C, a 10 s one to about
120 C, and from there it takes about two and a half minutes to fall below
world.state.HOT_C again. Tests may set the time constants of one model.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any, Protocol

from sim.layout import holding_box, inside_box
from world.state import ROOM_C

OVEN_C = 180.0  # AbeSim's oven: its shelf's temperature in the object knowledge
FRIDGE_C = 4.0  # AbeSim's fridge shelves
HEAT_TAU_S = 10.0
COOL_TAU_S = 120.0
UPDATE_S = 0.25  # simulated seconds between two looks at where things are


class HeatedKitchen(Protocol):
    """What the model reads of a built kitchen (sim.handles.HeatedKitchen has it;
    named here so that the handles can hold a model without an import circle)."""

    fixtures: dict[str, Any]  # name -> sim.handles.FixtureBody
    items: dict[str, Any]  # name -> sim.handles.ItemBody
    hands: dict[str, Any]  # name -> sim.handles.Hand

    @property
    def client(self) -> Any: ...
    def joint_value(self, fixture: str, which: str = "door") -> float | None: ...


def relax(temperature: float, ambient: float, dt: float, tau: float) -> float:
    """A first-order approach of `temperature` to `ambient` over `dt` seconds."""
    return ambient + (temperature - ambient) * math.exp(-dt / tau)


class HeatModel:
    """The temperatures of one kitchen's items (see the module docstring)."""

    def __init__(self, initial: dict[str, float | None] | None = None) -> None:
        self.temperatures: dict[str, float] = {
            n: ROOM_C if t is None else float(t) for n, t in (initial or {}).items()}
        self.heat_tau_s = HEAT_TAU_S
        self.cool_tau_s = COOL_TAU_S
        self._pending = 0.0

    def of(self, item: str) -> float:
        return self.temperatures.get(item, ROOM_C)

    def add(self, item: str, temperature: float | None) -> None:
        """A new item (a piece cut off another takes its temperature)."""
        self.temperatures[item] = ROOM_C if temperature is None else float(temperature)

    def remove(self, item: str) -> None:
        self.temperatures.pop(item, None)

    def advance(self, k: HeatedKitchen, dt: float) -> None:
        """Let `dt` simulated seconds pass (called by every tick)."""
        self._pending += dt
        if self._pending < UPDATE_S:
            return
        dt, self._pending = self._pending, 0.0
        surroundings = self.surroundings(k)
        for name in k.items:
            ambient, tau = surroundings.get(name, (ROOM_C, self.cool_tau_s))
            current = self.of(name)
            if current != ambient:
                self.temperatures[name] = relax(current, ambient, dt, tau)

    def surroundings(self, k: HeatedKitchen) -> dict[str, tuple[float, float]]:
        """(ambient temperature, time constant) of each item that is in an oven that is
        on, or in a fridge; the others are at room temperature."""
        heaters = [(fb, OVEN_C, self.heat_tau_s) for fb in k.fixtures.values()
                   if fb.geom.family == "oven" and _is_on(k, fb)]
        heaters += [(fb, FRIDGE_C, self.cool_tau_s) for fb in k.fixtures.values()
                    if fb.geom.family == "fridge"]
        if not heaters:
            return {}
        held = set(_carried(k))
        c = k.client
        # the exact test only for the fixtures whose world box holds the point (40
        # fridges x 400 items were half of a tick's time, measured)
        boxes = [holding_box(fb.geom.regions or (fb.geom.interior,), fb.pose)
                 for fb, _, _ in heaters]
        out: dict[str, tuple[float, float]] = {}
        for name, it in k.items.items():
            if name in held:
                continue
            pos = c.getBasePositionAndOrientation(it.body)[0]
            for (fb, ambient, tau), box in zip(heaters, boxes, strict=True):
                if not inside_box(pos, box):
                    continue
                if fb.geom.holds(fb.pose.inverse_apply(pos), margin=0.01):
                    out[name] = (ambient, tau)
                    break
        return out


def _is_on(k: HeatedKitchen, fb: Any) -> bool:
    knob = fb.geom.knob
    value = k.joint_value(fb.spec.name, "knob")
    return knob is not None and value is not None and value > knob.on_value / 2


def _carried(k: HeatedKitchen) -> Iterable[str]:
    for h in k.hands.values():
        yield from h.carried
