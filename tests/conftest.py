"""Shared fixtures: small platelet scenes with fixed seeds, tolerance helper, Agg backend."""

from __future__ import annotations

import os
from dataclasses import replace

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

from clayflow.geometry import PlateletSpec  # noqa: E402
from clayflow.protocols.approach import ApproachProtocol  # noqa: E402


@pytest.fixture
def small_protocol():
    """Factory: an approach protocol on small platelets (0.4 and 0.2 um), cheap to run."""

    def make(jitter=0.4, rotations=(0.0, 30.0), n_steps=3000, **changes):
        base = ApproachProtocol(
            big=PlateletSpec(diameter_um=0.4, seed=11, jitter=jitter),
            small=PlateletSpec(diameter_um=0.2, seed=12, jitter=jitter),
            rotations_deg=tuple(rotations), n_steps=n_steps, sample_every=50, dump_every=150)
        return replace(base, **changes)

    return make
