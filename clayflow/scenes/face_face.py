"""Two parallel platelets face to face, written as a LAMMPS data file.

The large platelet (molecule 1) lies in the plane x = 0; the small one (molecule 2) lies in
the plane x = thickness + h, so h is the surface-to-surface separation (um). Sphere types:
1 = face, 2 = edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..geometry import Platelet
from .datafile import sphere_density, write_atoms

BIG, SMALL = 1, 2  # molecule ids


@dataclass(frozen=True)
class FaceFaceScene:
    """A fixed large platelet and a parallel small platelet at separation h (um)."""

    big: Platelet
    small: Platelet
    separation_um: float

    def __post_init__(self):
        if not math.isclose(self.big.spec.thickness_um, self.small.spec.thickness_um):
            raise ParameterError("small thickness_um", self.small.spec.thickness_um,
                                 f"the large platelet's thickness ({self.big.spec.thickness_um} um)")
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

    def write(self, path, title: str = "clayflow face-face scene") -> Path:
        """Write the scene as a LAMMPS data file."""
        return write_atoms(path, *self.arrays(), title=title)
