"""Two platelets placed for an approach along x: the fixed one (molecule 1) and the driven one (2).

Every pair scene (face-face, edge-face, edge-edge) is built in the same frame: the approach
axis is x, the driven platelet sits at +x of the fixed one, and the separation h (um) is the
surface-to-surface gap between the interacting sphere layers (for an edge: the rim row of
lattice sites). A :class:`PairScene` holds what the deck and the analysis need and nothing
about how it was built:

- sphere arrays, the anchor (a fixed sphere) first, so ``h = xcm(small, x) - x[1] - offset``
  with a constant ``separation_offset_um``;
- the free motions of the driven platelet besides the normal one (translations y, z;
  rotations about x, y, z): what keeps it parallel, perpendicular or coplanar;
- two of its spheres whose direction in the yz plane measures its twist about x.

``cropped`` keeps only the fixed spheres the driven platelet can reach: within the law's
cutoff plus a drift margin of where its spheres are at the closest approach (and along a
shear path). Lengths um, densities pg/um^3.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from clayflow.errors import ParameterError
from clayflow.geometry import Platelet
from clayflow.scenes.datafile import sphere_density, write_atoms

BIG, SMALL = 1, 2  # molecule ids
#: the anchor sphere (a fixed sphere) has atom id 1 in every pair-scene data file
ANCHOR_ID = 1


@dataclass(frozen=True)
class PairScene:
    """A fixed and a driven platelet at separation h; see the module docstring."""

    kind: str
    big: Platelet
    small: Platelet
    big_xyz: np.ndarray = field(repr=False)  # every fixed sphere, um
    small_xyz: np.ndarray = field(repr=False)  # the driven spheres at separation h, um
    separation_um: float
    free_force: tuple = (True, True)  # translation of the driven platelet along y, z
    free_torque: tuple = (True, False, False)  # its rotation about x, y, z
    kept: np.ndarray | None = field(default=None, repr=False)  # fixed spheres written, anchor first

    @property
    def thickness_um(self) -> float:
        return self.big.spec.thickness_um

    @property
    def big_order(self) -> np.ndarray:
        """Indices of the fixed spheres that are written, the anchor first."""
        return np.arange(self.big.n_spheres) if self.kept is None else self.kept

    @property
    def n_big(self) -> int:
        """Fixed spheres written (all, or those kept by cropping)."""
        return int(self.big_order.size)

    @property
    def n_atoms(self) -> int:
        return self.n_big + self.small.n_spheres

    @property
    def anchor_xyz(self) -> np.ndarray:
        return self.big_xyz[self.big_order[0]]

    @property
    def small_centre(self) -> np.ndarray:
        """Centre of mass of the driven platelet (um); its spheres have equal masses."""
        return self.small_xyz.mean(axis=0)

    @property
    def separation_offset_um(self) -> float:
        """Constant so that h = xcm(small, x) - x[anchor] - offset (um)."""
        return float(self.small_centre[0] - self.anchor_xyz[0] - self.separation_um)

    @property
    def twist_atoms(self) -> tuple[int, int]:
        """Atom ids of two driven spheres far apart in the yz plane (measure rotation about x)."""
        yz = self.small_xyz[:, 1:] - self.small_centre[1:]
        direction = np.linalg.svd(yz, full_matrices=False)[2][0]
        along = yz @ direction
        return self.n_big + 1 + int(np.argmin(along)), self.n_big + 1 + int(np.argmax(along))

    @property
    def twist_reference(self) -> tuple[float, float]:
        """(dy, dz) between the twist atoms at the start (um)."""
        i, j = (k - self.n_big - 1 for k in self.twist_atoms)
        d = self.small_xyz[j] - self.small_xyz[i]
        return float(d[1]), float(d[2])

    @property
    def small_extent_um(self) -> float:
        """Largest distance of a driven sphere from its centre in the yz plane (um)."""
        return float(np.linalg.norm(self.small_xyz[:, 1:] - self.small_centre[1:], axis=1).max())

    def at(self, separation_um: float) -> "PairScene":
        """The same scene with the driven platelet moved along x to another separation."""
        shift = np.array([separation_um - self.separation_um, 0.0, 0.0])
        return replace(self, small_xyz=self.small_xyz + shift, separation_um=float(separation_um))

    def cropped(self, reach_um: float, closest_separation_um: float,
                shear_path_um: float = 0.0) -> "PairScene":
        """Keep the fixed spheres within ``reach_um`` of a driven sphere at the closest approach.

        ``shear_path_um``: the driven platelet also slides this far along +y; every position
        along the path counts. The anchor is the kept sphere nearest to their centre.
        """
        closest = self.at(closest_separation_um).small_xyz
        step = 0.5 * reach_um
        shifts = np.arange(0.0, shear_path_um + step, step) if shear_path_um > 0 else [0.0]
        near = np.zeros(self.big.n_spheres, bool)
        for dy in shifts:
            near |= _within(self.big_xyz, closest + np.array([0.0, dy, 0.0]), reach_um)
        order = np.flatnonzero(near)
        if order.size == 0:
            raise ParameterError("crop reach_um", reach_um, "a reach that keeps at least one fixed "
                                 "sphere (the platelets are out of each other's range)")
        kept_xyz = self.big_xyz[order]
        anchor = int(np.argmin(np.linalg.norm(kept_xyz - kept_xyz.mean(axis=0), axis=1)))
        return replace(self, kept=np.concatenate([[order[anchor]], np.delete(order, anchor)]))

    def arrays(self):
        """(positions um, types, molecule ids, diameters um, densities pg/um^3), anchor first."""
        order = self.big_order
        xyz = np.vstack([self.big_xyz[order], self.small_xyz])
        types = np.concatenate([self.big.types[order], self.small.types])
        mol = np.concatenate([np.full(self.n_big, BIG), np.full(self.small.n_spheres, SMALL)])
        dens = np.concatenate([np.full(self.n_big, sphere_density(self.big)),
                               np.full(self.small.n_spheres, sphere_density(self.small))])
        return xyz, types, mol, np.full(xyz.shape[0], self.thickness_um), dens

    def write(self, path, title: str = "") -> Path:
        """Write the scene as a LAMMPS data file."""
        return write_atoms(path, *self.arrays(), title=title or f"clayflow {self.kind} scene")

    def deck_values(self) -> dict:
        """Template values every pair-scene deck needs (blocks/measure.lmp, the rigid fix)."""
        flag = lambda on: "on" if on else "off"  # noqa: E731
        i, j = self.twist_atoms
        dy0, dz0 = self.twist_reference
        centre = self.small_centre
        return {"separation_offset_um": self.separation_offset_um,
                "small_y0_um": float(centre[1]), "small_z0_um": float(centre[2]),
                "free_force_yz": " ".join(flag(x) for x in self.free_force),
                "free_torque_xyz": " ".join(flag(x) for x in self.free_torque),
                "twist_i": i, "twist_j": j, "twist_dy0_um": dy0, "twist_dz0_um": dz0,
                "small_spheres": self.small.n_spheres}


def _within(points: np.ndarray, others: np.ndarray, reach: float) -> np.ndarray:
    """Mask of ``points`` within ``reach`` (um) of any of ``others`` (a KD-tree of ``others``)."""
    from scipy.spatial import cKDTree

    distance, _ = cKDTree(others).query(points, k=1, distance_upper_bound=reach * (1 + 1e-9))
    return distance <= reach
