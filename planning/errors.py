"""The planning package's exceptions, in one place so callers can map them to
exit codes without importing every module."""

from __future__ import annotations


class PlanningError(Exception):
    """Base class of every error raised by the planning package."""


class MappingError(PlanningError, ValueError):
    """The world state (or the types given for it) cannot be stated in the domain."""


class DomainError(PlanningError):
    """The domain file uses a construct the Python evaluator cannot evaluate."""


class PlanExecutionError(PlanningError):
    """A plan step is not applicable in the state the previous steps produced."""

    def __init__(self, step: int, action: str, reason: str) -> None:
        super().__init__(f"step {step} {action}: {reason}")
        self.step = step  # 1-based, as VAL and the plan file count
        self.action = action
        self.reason = reason


class ToolNotInstalled(PlanningError):
    """An external tool (Fast Downward, VAL) is not installed in this environment."""
