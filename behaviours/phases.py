"""The named phases each recipe verb passes through, in order.

A phase is a child of the step's Sequence, so a tree snapshot shows where
an abort landed. Some phases repeat (a fetch into the fridge opens twice);
a scripted `in_step` trigger fires when the step first enters the phase.
Door and device phases that have nothing to do succeed at once.
"""

from __future__ import annotations

FETCH = ("approach", "open", "grasp", "close", "carry", "open", "place", "close")
TOOL = ("approach", "open", "grasp", "close", "carry")

PHASES_BY_VERB: dict[str, tuple[str, ...]] = {
    "fetch": FETCH,
    "move": FETCH,
    "transfer": FETCH,
    "pick": ("approach", "open", "grasp", "close"),
    "put": ("carry", "open", "place", "close"),
    "open": ("approach", "open"),
    "close": ("approach", "close"),
    "turn_on": ("approach", "turn_on"),
    "turn_off": ("approach", "turn_off"),
    "cut": (*TOOL, "cut"),
    "peel": (*TOOL, "peel"),
    "bake": (*FETCH, "turn_on", "bake", "turn_off"),
    "wait": ("wait",),
}
