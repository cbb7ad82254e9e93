"""Sphere arrangements in the platelet plane: the hexagonal lattice, its jitter, Poisson disks.

All lengths in um. Functions are pure numpy and deterministic for a given seed.
"""

from __future__ import annotations

import math

import numpy as np

from clayflow.errors import ParameterError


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


#: the closest two face spheres of a Poisson-disk platelet may come, as a fraction of the
#: lattice spacing: at the lattice's number density this covers 33 % of the plane with the
#: exclusion discs, well below random sequential addition's jamming limit (54.7 %), so the
#: placement never stalls
POISSON_MIN_DISTANCE_FRACTION = 0.6


def poisson_disk(n: int, inside, bounds: tuple, min_distance_um: float, seed: int,
                 fixed: np.ndarray | None = None, max_attempts: int = 200) -> np.ndarray:
    """n points by random sequential addition: uniform candidates, none closer than
    ``min_distance_um`` to a point already placed (or to ``fixed`` points).

    ``inside(points) -> mask`` says where points may go; ``bounds`` = (umin, umax, vmin, vmax).
    A cell grid of side min_distance/sqrt(2) holds at most one point per cell, so each
    candidate checks its 5 x 5 neighbourhood only. Deterministic for a given seed.
    """
    rng = np.random.default_rng(seed)
    cell = min_distance_um / math.sqrt(2.0)
    umin, umax, vmin, vmax = bounds
    nu, nv = int((umax - umin) / cell) + 1, int((vmax - vmin) / cell) + 1
    grid = -np.ones((nu + 4, nv + 4), dtype=np.int64)
    points = np.empty((n, 2))
    others = np.zeros((0, 2)) if fixed is None else np.asarray(fixed, float)
    store = np.vstack([others, np.zeros((n, 2))])

    def cell_of(p):
        return int((p[0] - umin) / cell) + 2, int((p[1] - vmin) / cell) + 2

    for k, p in enumerate(others):
        i, j = cell_of(p)
        if 0 <= i < nu + 4 and 0 <= j < nv + 4:
            grid[i, j] = k
    count, filled = 0, others.shape[0]
    limit2 = min_distance_um ** 2
    attempts = 0
    while count < n:
        batch = rng.uniform((umin, vmin), (umax, vmax), size=(max(64, 2 * (n - count)), 2))
        batch = batch[inside(batch)]
        for p in batch:
            attempts += 1
            i, j = cell_of(p)
            near = grid[i - 2:i + 3, j - 2:j + 3]
            near = near[near >= 0]
            if near.size and (((store[near] - p) ** 2).sum(axis=1) < limit2).any():
                continue
            grid[i, j] = filled
            store[filled] = p
            points[count] = p
            filled += 1
            count += 1
            if count == n:
                break
        if attempts > max_attempts * n:
            raise ParameterError("arrangement", "poisson-disk",
                                 f"a density random sequential addition can reach (placed only "
                                 f"{count} of {n} spheres)")
    return points
