"""Two parallel platelets in a box, written as a LAMMPS data file.

The large platelet (molecule 1) lies in the plane x = 0; the small one (molecule 2) lies in
the plane x = thickness + h, so h is the surface-to-surface separation (um). Sphere types:
1 = face, 2 = edge. Atom style ``hybrid sphere molecular``: columns
``id type x y z diameter density molecule`` (diameter um, density pg/um^3, chosen so each
sphere carries its platelet's mass share).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .geometry import EDGE_TYPE, FACE_TYPE, Platelet

DATA_ATOM_STYLE = "hybrid sphere molecular"
#: the atom_style string MDAnalysis needs to read these data files correctly
MDANALYSIS_ATOM_STYLE = "id type x y z diameter density resid"
BIG, SMALL = 1, 2  # molecule ids


@dataclass(frozen=True)
class TwoPlateletScene:
    """A fixed large platelet and a parallel small platelet at separation h (um)."""

    big: Platelet
    small: Platelet
    separation_um: float

    def __post_init__(self):
        if not math.isclose(self.big.spec.thickness_um, self.small.spec.thickness_um):
            raise ValueError("both platelets must have the same thickness")

    @property
    def thickness_um(self) -> float:
        return self.big.spec.thickness_um

    @property
    def small_plane_x_um(self) -> float:
        return self.thickness_um + self.separation_um

    @property
    def n_atoms(self) -> int:
        return self.big.n_spheres + self.small.n_spheres

    def arrays(self):
        """(positions um, types, molecule ids, diameters um, densities pg/um^3)."""
        xyz = np.vstack([self.big.positions(0.0), self.small.positions(self.small_plane_x_um)])
        types = np.concatenate([self.big.types, self.small.types])
        mol = np.concatenate([np.full(self.big.n_spheres, BIG), np.full(self.small.n_spheres, SMALL)])
        dens = np.concatenate([np.full(self.big.n_spheres, sphere_density(self.big)),
                               np.full(self.small.n_spheres, sphere_density(self.small))])
        return xyz, types, mol, np.full(xyz.shape[0], self.thickness_um), dens


def sphere_density(platelet: Platelet) -> float:
    """Density (pg/um^3) that gives each sphere its share of the platelet mass."""
    return platelet.sphere_mass_pg / (math.pi * platelet.spec.thickness_um ** 3 / 6.0)


def write_data_file(scene: TwoPlateletScene, path, title: str = "clayflow two-platelet scene") -> Path:
    """Write the scene as a LAMMPS data file (atomic rename, so never half-written)."""
    return write_atoms(path, *scene.arrays(), title=title)


def write_single_platelet(platelet: Platelet, path) -> Path:
    """Write one platelet (molecule 1, in the plane x = 0) as a LAMMPS data file."""
    n = platelet.n_spheres
    return write_atoms(path, platelet.positions(0.0), platelet.types, np.ones(n, int),
                       np.full(n, platelet.spec.thickness_um), np.full(n, sphere_density(platelet)),
                       title=f"clayflow platelet {platelet.spec.to_dict()}")


def write_atoms(path, xyz, types, mol, diam, dens, title: str) -> Path:
    """Atoms section of ``hybrid sphere molecular``; box padded by a sphere + 0.1 um."""
    pad = float(diam.max()) + 0.1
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
