"""Settings of every test session (all packages' tests and the system tests).

The contact-table cache (wheelclimb_sim/contact/table_cache.py) goes to a directory of this
session's own, never the user's: set before any test runs, so the test process and every
process it starts (nodes, CLI calls) share it, and removed at the end of the session.
"""

from __future__ import annotations

import os
import shutil
import tempfile

import pytest
from wheelclimb_sim.contact.table_cache import CACHE_DIR_ENV

_CACHE_DIR = pytest.StashKey[str]()


def pytest_configure(config: pytest.Config) -> None:
    config.stash[_CACHE_DIR] = tempfile.mkdtemp(prefix="wheelclimb-test-cache-")
    os.environ[CACHE_DIR_ENV] = config.stash[_CACHE_DIR]


def pytest_unconfigure(config: pytest.Config) -> None:
    if _CACHE_DIR in config.stash:
        shutil.rmtree(config.stash[_CACHE_DIR], ignore_errors=True)
