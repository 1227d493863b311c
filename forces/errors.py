"""Errors that reach the user as one clear line (no traceback).

`UserError` is raised for any mistake in what a user gave us: a file, a field, an option.
Its message names the file, the field, the value and what is allowed. The CLI prints it
and exits with status 2. Library code raises it; it never prints.
"""

from __future__ import annotations


class UserError(Exception):
    """A user mistake; ``str(err)`` is the whole message (one or more lines, one per problem)."""

    def __init__(self, *problems: str) -> None:
        self.problems: tuple[str, ...] = tuple(problems)
        super().__init__("\n".join(problems))


class ConvergenceError(RuntimeError):
    """A solver did not converge where a caller required it to."""



class InputWarning(UserWarning):
    """A user's input that is plausible but suspicious (the CLI prints it as one line)."""
