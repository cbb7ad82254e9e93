"""LAMMPS data files of platelet scenes (atom style ``hybrid sphere molecular``).

Columns ``id type x y z diameter density molecule`` (diameter um, density pg/um^3, chosen so
each sphere carries its platelet's mass share). Files are written to a temporary name and
renamed, so a data file is never half-written.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..geometry import EDGE_TYPE, FACE_TYPE, Platelet

DATA_ATOM_STYLE = "hybrid sphere molecular"
#: the atom_style string MDAnalysis needs to read these data files correctly
MDANALYSIS_ATOM_STYLE = "id type x y z diameter density resid"
#: empty space (um) between the outermost sphere surface and the box of a data file
BOX_PADDING_UM = 0.1


def sphere_density(platelet: Platelet) -> float:
    """Density (pg/um^3) that gives each sphere its share of the platelet mass."""
    return platelet.sphere_mass_pg / (math.pi * platelet.spec.thickness_um ** 3 / 6.0)


def write_single_platelet(platelet: Platelet, path) -> Path:
    """Write one platelet (molecule 1, in the plane x = 0) as a LAMMPS data file."""
    n = platelet.n_spheres
    return write_atoms(path, platelet.positions(0.0), platelet.types, np.ones(n, int),
                       np.full(n, platelet.spec.thickness_um), np.full(n, sphere_density(platelet)),
                       title=f"clayflow platelet {platelet.spec.to_dict()}")


def write_atoms(path, xyz, types, mol, diam, dens, title: str) -> Path:
    """Atoms section of ``hybrid sphere molecular``; box padded by a sphere + BOX_PADDING_UM."""
    pad = float(diam.max()) + BOX_PADDING_UM
    lo = xyz.min(axis=0) - pad
    hi = xyz.max(axis=0) + pad
    lines = [f"# {title}", "", f"{xyz.shape[0]} atoms", f"{max(FACE_TYPE, EDGE_TYPE)} atom types", ""]
    for axis, name in enumerate("xyz"):
        lines.append(f"{lo[axis]:.12g} {hi[axis]:.12g} {name}lo {name}hi")
    lines += ["", f"Atoms # {DATA_ATOM_STYLE}", ""]
    for i in range(xyz.shape[0]):
        x, y, z = xyz[i]
        lines.append(f"{i + 1} {types[i]} {x:.15g} {y:.15g} {z:.15g} {diam[i]:.12g} "
                     f"{dens[i]:.12g} {mol[i]}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
    return path
