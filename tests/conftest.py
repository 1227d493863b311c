"""Test-session settings shared by every test module.

The user cache (:mod:`yachtsim.cache`) goes to a fresh folder for the session, so a test run
never reads or fills the developer's ``~/.cache/yachtsim`` (subprocesses inherit it)."""

from __future__ import annotations

import os
import tempfile

from yachtsim import cache

if not os.environ.get(cache.ENV):
    os.environ[cache.ENV] = tempfile.mkdtemp(prefix="yachtsim-test-cache-")
