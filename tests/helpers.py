"""Helpers shared by the tests."""

import math

import numpy as np

from dataclasses import replace

from clayflow.geometry import PlateletSpec
from clayflow.protocols.pair.approach import ApproachProtocol


def small_approach(jitter=0.4, rotations=(0.0, 30.0), n_steps=3000, method="dynamic", **changes):
    """An approach protocol on small platelets (0.4 and 0.2 um), cheap to run."""
    base = ApproachProtocol(
        big=PlateletSpec(diameter_um=0.4, seed=11, jitter=jitter),
        small=PlateletSpec(diameter_um=0.2, seed=12, jitter=jitter),
        rotations_deg=tuple(rotations), n_steps=n_steps, sample_every=50, dump_every=150,
        method=method)
    return replace(base, **changes)


def load_deck(deck_file, deck_dir, out_dir):
    """A LAMMPS instance that has executed a clayflow deck up to (not including) its run.

    Tests use it to look inside a real run (forces, velocities) where files would round.
    """
    from pathlib import Path

    from clayflow import engine

    Path(out_dir).mkdir(parents=True, exist_ok=True)
    return engine.open_deck(deck_file, {"deck": deck_dir, "out": out_dir})


def min_interplatelet_distance(xyz: np.ndarray, mol: np.ndarray, lengths, periodic) -> float:
    """Smallest centre distance (um) between spheres of different platelets: brute force over
    platelet pairs and every image within one box length (O(N^2) in platelets: an
    independent check of the builder's KD-tree)."""
    lengths = np.asarray(lengths, float)
    shifts = np.array([(i, j, k) for i in ((-1, 0, 1) if periodic[0] else (0,))
                       for j in ((-1, 0, 1) if periodic[1] else (0,))
                       for k in ((-1, 0, 1) if periodic[2] else (0,))], float) * lengths
    groups = [xyz[mol == m] for m in np.unique(mol)]
    best = np.inf
    for a in range(len(groups)):
        for b in range(a + 1, len(groups)):
            for s in shifts:
                d2 = ((groups[a][:, None, :] - (groups[b] + s)[None, :, :]) ** 2).sum(axis=2)
                best = min(best, float(d2.min()))
    return math.sqrt(best)
