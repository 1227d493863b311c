"""The one error type of the importers: something the *user* gave is unusable.

Recorded data never raises (it is counted in the `ImportReport`); a broken mapping file, an
unknown format or an unreadable file raises `ImportSetupError` with one line per problem.
It is local so that `logs` imports nothing from `forces`; the CLI turns it into
`forces.errors.UserError`.
"""

from __future__ import annotations


class ImportSetupError(ValueError):
    def __init__(self, *problems: str) -> None:
        self.problems: tuple[str, ...] = tuple(problems)
        super().__init__("\n".join(problems))
