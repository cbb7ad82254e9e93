"""Shared fixtures: small platelet scenes with fixed seeds, Agg backend."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

from helpers import small_approach  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
def plugin_cache(tmp_path_factory):
    """The clayflow/table plugin is compiled once per test session, into a fresh cache (so the
    suite checks the build in this environment); worker processes inherit the setting."""
    from clayflow.engine.plugin import CACHE_ENV

    old = os.environ.get(CACHE_ENV)
    os.environ[CACHE_ENV] = str(tmp_path_factory.mktemp("plugin-cache"))
    yield Path(os.environ[CACHE_ENV])
    if old is None:
        os.environ.pop(CACHE_ENV, None)
    else:
        os.environ[CACHE_ENV] = old


@pytest.fixture
def small_protocol():
    """Factory: an approach protocol on small platelets (0.4 and 0.2 um), cheap to run."""
    return small_approach
