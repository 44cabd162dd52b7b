"""How a run ended, as the report's `outcome` and the exit code say it."""

from __future__ import annotations

import enum


class Outcome(enum.StrEnum):
    COMPLETED = "completed"  # the recipe ran to its end
    ABORTED = "aborted"  # an abort stopped it; the cleanup ran
    DROPPED = "dropped"  # a drop (or a stop at once) left the kitchen as it was
    FAILED = "failed"  # a step failed, or the run hit its tick limit
