"""One small hierarchy of the errors the executive turns into exit codes."""

from __future__ import annotations


class ExecutiveError(Exception):
    """Base of every error the CLI knows how to report."""


class InputError(ExecutiveError):
    """Bad recipe or scene input. Carries every problem found, each already
    formatted as `path:line: message`, so the user fixes them in one go."""

    def __init__(self, problems: list[str]):
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


# Exit codes, grouped by meaning (docs/CONTRACT.md lists them per command).
EXIT_OK = 0  # recipe completed, or aborted/dropped and verified safe
EXIT_UNSAFE = 1  # aborted/dropped/failed and the kitchen not verified safe
EXIT_BAD_INPUT = 2  # recipe or scene error, nothing run
