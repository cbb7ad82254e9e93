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


def dump_frames(dump_file):
    """Every frame of a clayflow gz snapshot file: (step, unwrapped positions in atom-id order
    (um), molecule ids). Written here from the dump format (not MDAnalysis), so that the
    rigidity tests read the raw numbers LAMMPS wrote, triclinic boxes included."""
    import gzip

    text = gzip.decompress(open(dump_file, "rb").read()).decode()
    frames = []
    for chunk in text.split("ITEM: TIMESTEP\n")[1:]:
        lines = chunk.splitlines()
        step, n = int(lines[0]), int(lines[2])
        bounds = np.array([[float(v) for v in lines[4 + k].split()] for k in range(3)])
        tilt = bounds[:, 2] if bounds.shape[1] == 3 else np.zeros(3)  # xy xz yz
        # triclinic dumps give the bounding box: the box's own edges without the tilts
        lo = bounds[:, 0] - np.array([min(0.0, tilt[0], tilt[1], tilt[0] + tilt[1]),
                                      min(0.0, tilt[2]), 0.0])
        hi = bounds[:, 1] - np.array([max(0.0, tilt[0], tilt[1], tilt[0] + tilt[1]),
                                      max(0.0, tilt[2]), 0.0])
        names = lines[7].split()[2:]
        atoms = np.array([line.split() for line in lines[8:8 + n]], float)
        col = {name: k for k, name in enumerate(names)}
        atoms = atoms[np.argsort(atoms[:, col["id"]])]
        length = hi - lo
        h = np.array([[length[0], 0.0, 0.0], [tilt[0], length[1], 0.0],
                      [tilt[1], tilt[2], length[2]]])
        image = atoms[:, [col["ix"], col["iy"], col["iz"]]]
        xyz = atoms[:, [col["x"], col["y"], col["z"]]] + image @ h
        frames.append((step, xyz, atoms[:, col["mol"]].astype(np.int64)))
    return frames


def rigidity_error(reference_xyz, xyz, mol) -> float:
    """Largest relative change of any distance between two spheres of one platelet, from
    ``reference_xyz`` to ``xyz`` (both unwrapped, the same atom order)."""
    worst = 0.0
    for m in np.unique(mol):
        a, b = reference_xyz[mol == m], xyz[mol == m]
        i, j = np.triu_indices(len(a), k=1)
        d0 = np.linalg.norm(a[i] - a[j], axis=1)
        d1 = np.linalg.norm(b[i] - b[j], axis=1)
        worst = max(worst, float(np.max(np.abs(d1 - d0) / d0)))
    return worst


def settled_walled_bed(root, quiet):
    """A settled z-walls bed of 12 platelets of D = 0.15 um (floor and lid, periodic sides),
    built at a solids fraction of 0.04 and settled 1000 steps: ``root / "settle"``."""
    from clayflow.protocols.assembly.build import BuildAssembly
    from clayflow.protocols.assembly.settle import SettleProtocol
    from clayflow.protocols.runner import run as run_protocol
    from clayflow.scenes.assembly import AssemblySpec

    spec = AssemblySpec(n_platelets=12, distribution="fixed", diameters_um=(0.15,), seed=5,
                        solids_fraction=0.04, boundary="z-walls", box_aspect=(1, 1, 2))
    run_protocol(BuildAssembly(source=spec), root / "build", **quiet)
    run_protocol(SettleProtocol(source=str(root / "build"), n_steps=1000, dump_every=0),
                 root / "settle", **quiet)
    return root / "settle"
