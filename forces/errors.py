"""Errors that reach the user as one clear line (no traceback).

`UserError` is raised for any mistake in what a user gave us: a file, a field, an option.
Its message names the file, the field, the value and what is allowed. The CLI prints it
and exits with status 2. Library code raises it; it never prints.
"""

from __future__ import annotations

import os
from pathlib import Path


class UserError(Exception):
    """A user mistake; ``str(err)`` is the whole message (one or more lines, one per problem)."""

    def __init__(self, *problems: str) -> None:
        self.problems: tuple[str, ...] = tuple(problems)
        super().__init__("\n".join(problems))


class ConvergenceError(RuntimeError):
    """A solver did not converge where a caller required it to."""


def read_user_text(path: str | os.PathLike[str], what: str, suffix: str,
                   encoding: str = "utf-8", content: str = "UTF-8 text") -> str:
    """Read a user's text file; every failure is one :class:`UserError` line.

    ``what`` names the kind of file ("boat file"), ``suffix`` the expected extension
    (".toml"), ``content`` what the file must hold ("UTF-8 TOML"), all used in the messages.
    """
    p = Path(path)
    article = "an" if what[:1].lower() in "aeiou" else "a"
    try:
        return p.read_text(encoding=encoding)
    except FileNotFoundError:
        raise UserError(f"{p}: no such {what}") from None
    except IsADirectoryError:
        raise UserError(f"{p}: is a folder; give {article} {what} ({suffix})") from None
    except UnicodeDecodeError:
        raise UserError(f"{p}: not a text file; {article} {what} is {content}") from None
    except PermissionError as exc:
        raise UserError(f"{p}: cannot read the {what} ({exc.__class__.__name__})") from None
