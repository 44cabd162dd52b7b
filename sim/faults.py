"""Faults a test can inject into the kitchen, to prove the executive copes with
the world not doing what the plan said: a grasp that slips, a door that will
not close, an item that falls into the robot's path, a held item that catches on
a shelf's edge. Only tests arm them; a
normal run has none."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Slip:
    item: str
    on_grasp: int = 1  # the n-th time the item is grasped (1 = the first)
    after_ticks: int = 10  # this long after the grasp closed, it slips out of the hand


@dataclass
class Faults:
    slips: list[Slip] = field(default_factory=list)
    # fixtures whose door springs back to this fraction open whenever it is pushed further shut
    jammed: dict[str, float] = field(default_factory=dict)
    # held items that catch on the edge of the storage they are lifted out of, once,
    # for this many ticks (a lip in front of the item, then it comes free)
    snags: dict[str, int] = field(default_factory=dict)
    # item -> (tick, x, y): at that tick the item falls onto the floor there
    drops: dict[str, tuple[int, float, float]] = field(default_factory=dict)
    log: list[str] = field(default_factory=list)

    def slip(self, item: str, on_grasp: int = 1, after_ticks: int = 10) -> None:
        self.slips.append(Slip(item, on_grasp, after_ticks))

    def drop_in_path(self, item: str, at_tick: int, where: tuple[float, float]) -> None:
        self.drops[item] = (at_tick, where[0], where[1])

    def snag(self, item: str, for_ticks: int = 10) -> None:
        self.snags[item] = for_ticks

    def jam(self, fixture: str, fraction_open: float = 0.4) -> None:
        self.jammed[fixture] = fraction_open
