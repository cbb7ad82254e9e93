"""Sphere arrangements in the platelet plane: the hexagonal lattice and its jitter.

All lengths in um. Functions are pure numpy and deterministic for a given seed.
"""

from __future__ import annotations

import math

import numpy as np


def lattice_sites(spacing: float, reach: float) -> np.ndarray:
    """Hexagonal lattice sites (um) within a square of half-side ``reach`` around 0."""
    n = int(math.ceil(reach / spacing / (math.sqrt(3.0) / 2.0))) + 2
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    i, j = i.ravel().astype(float), j.ravel().astype(float)
    u = (i + 0.5 * j) * spacing
    v = (math.sqrt(3.0) / 2.0) * j * spacing
    return np.stack([u, v], axis=1)


def jitter_offsets(n: int, width_um: float, seed: int) -> np.ndarray:
    """(n, 2) uniform random offsets inside a square of side ``width_um`` (um), seeded."""
    rng = np.random.default_rng(seed)
    half = 0.5 * width_um
    return rng.uniform(-half, half, size=(n, 2))
