"""Errors raised by `logs` (no dependency on `forces`; the CLI maps them to `UserError`)."""

from __future__ import annotations


class LogFormatError(ValueError):
    """A log file that is missing, not an MCAP, or holds nothing we can read (one-line message)."""
