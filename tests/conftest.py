"""Shared fixtures: small platelet scenes with fixed seeds, Agg backend."""

from __future__ import annotations

import os

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

from helpers import small_approach  # noqa: E402


@pytest.fixture
def small_protocol():
    """Factory: an approach protocol on small platelets (0.4 and 0.2 um), cheap to run."""
    return small_approach
