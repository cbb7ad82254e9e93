"""Platelets made of spheres: hexagonal lattice, jitter, edge/face typing, rotation.

A platelet is a regular hexagon of maximum (vertex-to-vertex) diameter D, filled with one
layer of spheres of diameter d = thickness on a hexagonal lattice of spacing l. Lattice rows
run parallel to the hexagon's edges. A sphere is kept when its lattice site lies inside the
hexagon of circumradius D/2 + rim_offset; with the default rim_offset = l this is exactly
the centred hexagonal number 3m(m+1)+1 of sites, m = D/(2l) + 1 rings.

Paper counts (de Bono & McDowell 2022): 5219 and 1409 spheres for D = 2 and 1 um. Those two
counts fit N = 3m(m+1)+1 with l = 0.025 um and m = D/(2l) + 1.2 (so the paper's sphere-centre
hexagon reaches about 1.2 l beyond D/2). Whole rings give 5167 (-1.0 %) and 1387 (-1.6 %),
the closest a single spacing with straight rims allows; see ``docs/geometry.md``.

Arrangements: ``jitter`` moves each lattice sphere by a uniform random offset inside a square
of side j*l in the platelet plane (paper j = 0.4; j = 0 is the regular lattice), from a seeded
generator: the same spec gives the same platelet. ``poisson-disk`` keeps the rim row of the
lattice, jittered along the rim only (a straight edge: jitter across it would smear every edge
interaction over j l), and places the face spheres, as many as the lattice has, by random
sequential addition with no two closer than 0.6 l: the same density with no residual lattice
order (``clayflow.geometry.order``). ``blue-noise``, ``lloyd`` and ``spiral`` keep the same rim
row and face count: the Poisson disks made uniform in density by an equal-area transport, then
pushed at least 0.8 l apart or Lloyd-relaxed; or a golden-angle spiral (``docs/geometry.md``
has what each measures). Rim designs (:mod:`clayflow.geometry.rim`): ``fixed_rim_corners``
keeps the six corner spheres on their sites, ``rim_spheres_per_spacing`` K puts K rim spheres
per lattice spacing along the rim; the defaults keep the rim above. The rim is the outermost
row of sites, also where D/2 + rim_offset is not a whole number of rows. All lengths are in
um, masses in pg, densities in pg/um^3.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from clayflow.errors import ParameterError, require_positive
from clayflow.geometry.arrangements import (BLUE_NOISE_MIN_DISTANCE_FRACTION, POISSON_MIN_DISTANCE_FRACTION,
                                           equal_area_transport,
                                           golden_spiral, jitter_offsets, lattice_sites,
                                           lloyd_relaxed, poisson_disk, relaxed_apart)
from clayflow.geometry.rim import at_corner, denser_rim

ARRANGEMENTS = ("jitter", "poisson-disk", "blue-noise", "lloyd", "spiral")

KAOLINITE_DENSITY_PG_PER_UM3 = 2.6
PAPER_SPHERE_COUNTS = {2.0: 5219, 1.0: 1409}
MAX_SPHERES = 2_000_000

FACE_TYPE = 1  # LAMMPS atom type of face spheres
EDGE_TYPE = 2  # LAMMPS atom type of rim spheres



def lattice_face_density(spacing_um: float) -> float:
    """Spheres per um^2 of a hexagonal lattice of spacing l: 2 / (sqrt(3) l^2).

    >>> round(lattice_face_density(0.025), 1)
    1847.5
    """
    return 2.0 / (math.sqrt(3.0) * spacing_um ** 2)

@dataclass(frozen=True)
class PlateletSpec:
    """Everything that defines one platelet (lengths in um, density in pg/um^3).

    >>> spec = PlateletSpec(diameter_um=0.5, jitter=0.0)
    >>> build_platelet(spec).n_spheres
    397
    """

    diameter_um: float = 2.0
    thickness_um: float = 0.04
    spacing_um: float = 0.025
    jitter: float = 0.4
    arrangement: str = "jitter"
    seed: int = 1
    rotation_deg: float = 0.0
    rim_offset_um: float | None = None  # None: one lattice spacing
    density_pg_per_um3: float = KAOLINITE_DENSITY_PG_PER_UM3
    rim_spheres_per_spacing: int = 1  # rim spheres per lattice spacing along the rim row
    fixed_rim_corners: bool = False  # the rim's corner spheres stay on their sites (no jitter)

    def __post_init__(self):
        require_positive("diameter_um", self.diameter_um)
        require_positive("thickness_um", self.thickness_um)
        require_positive("spacing_um", self.spacing_um)
        require_positive("density_pg_per_um3", self.density_pg_per_um3)
        if not self.spacing_um < self.diameter_um:
            raise ParameterError("spacing_um", self.spacing_um,
                                 f"0 < spacing_um < diameter_um ({self.diameter_um})")
        if not (isinstance(self.jitter, (int, float)) and 0.0 <= self.jitter <= 1.0):
            raise ParameterError("jitter", self.jitter, "a fraction of the spacing in [0, 1]")
        if self.arrangement not in ARRANGEMENTS:
            raise ParameterError("arrangement", self.arrangement, "one of " + ", ".join(ARRANGEMENTS))
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError("seed", self.seed, "an integer >= 0")
        if not math.isfinite(self.rotation_deg):
            raise ParameterError("rotation_deg", self.rotation_deg, "a finite angle in degrees")
        if not (isinstance(self.rim_spheres_per_spacing, int) and 1 <= self.rim_spheres_per_spacing <= 8):
            raise ParameterError("rim_spheres_per_spacing", self.rim_spheres_per_spacing,
                                 "an integer from 1 to 8")
        if not isinstance(self.fixed_rim_corners, bool):
            raise ParameterError("fixed_rim_corners", self.fixed_rim_corners, "True or False")
        if self.rim_offset_um is not None and not (0.0 <= self.rim_offset_um < self.diameter_um / 2):
            raise ParameterError("rim_offset_um", self.rim_offset_um,
                                 f"0 <= rim_offset_um < diameter_um/2 ({self.diameter_um / 2})")
        rings = math.ceil((self.diameter_um / 2 + self.rim_offset) / self.spacing_um)
        if 3 * rings * (rings + 1) + 1 > MAX_SPHERES:  # centred hexagonal number of the sites
            raise ParameterError("spacing_um", self.spacing_um,
                                 f"a spacing giving fewer than {MAX_SPHERES} spheres per platelet")

    @property
    def rim_offset(self) -> float:
        """Rim offset in um (the default is one lattice spacing)."""
        return self.spacing_um if self.rim_offset_um is None else self.rim_offset_um

    @property
    def area_um2(self) -> float:
        """Area of the nominal hexagon of diameter D, in um^2."""
        return 3.0 * math.sqrt(3.0) / 2.0 * (self.diameter_um / 2.0) ** 2

    @property
    def face_density_per_um2(self) -> float:
        """Spheres per um^2 inside the platelet: the lattice's 2 / (sqrt(3) l^2), which every
        arrangement keeps (the rim ring beyond D/2 makes N / area a little larger)."""
        return lattice_face_density(self.spacing_um)

    @property
    def mass_pg(self) -> float:
        """Platelet mass rho * area * thickness, in pg (overlaps do not inflate it)."""
        return self.density_pg_per_um3 * self.area_um2 * self.thickness_um

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Platelet:
    """A built platelet: in-plane sphere centres (um) and their types.

    ``uv`` holds (u, v) coordinates in the platelet plane relative to its centre, after
    jitter and rotation. ``site_uv`` holds the lattice sites before jitter (rotated too).
    """

    spec: PlateletSpec
    uv: np.ndarray = field(repr=False)
    site_uv: np.ndarray = field(repr=False)
    is_edge: np.ndarray = field(repr=False)

    @property
    def n_spheres(self) -> int:
        return int(self.uv.shape[0])

    @property
    def sphere_density_per_um2(self) -> float:
        """All its spheres over the nominal hexagon's area (per um^2): what the whole platelet
        presents to a sphere facing it, the rim ring included (a little above
        :attr:`PlateletSpec.face_density_per_um2`)."""
        return self.n_spheres / self.spec.area_um2

    @property
    def n_edge(self) -> int:
        return int(self.is_edge.sum())

    @property
    def sphere_mass_pg(self) -> float:
        """Mass of each sphere, pg: the platelet mass shared equally."""
        return self.spec.mass_pg / self.n_spheres

    @property
    def types(self) -> np.ndarray:
        """LAMMPS atom types: FACE_TYPE or EDGE_TYPE per sphere."""
        return np.where(self.is_edge, EDGE_TYPE, FACE_TYPE)

    def positions(self, x_um: float, centre_yz_um=(0.0, 0.0)) -> np.ndarray:
        """Sphere centres in 3D (um) for the platelet lying in the plane x = x_um."""
        xyz = np.empty((self.n_spheres, 3))
        xyz[:, 0] = x_um
        xyz[:, 1] = self.uv[:, 0] + centre_yz_um[0]
        xyz[:, 2] = self.uv[:, 1] + centre_yz_um[1]
        return xyz


def hexagon_distance_inside(uv: np.ndarray, circumradius: float, rotation_rad: float) -> np.ndarray:
    """Distance (um) from each point to the hexagon boundary; negative outside.

    The hexagon has vertices at angles rotation + k*60 deg, so its edge normals lie at
    rotation + 30 + k*60 deg.
    """
    angles = rotation_rad + np.deg2rad(30.0 + 60.0 * np.arange(6))
    normals = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    apothem = circumradius * math.sqrt(3.0) / 2.0
    return apothem - (uv @ normals.T).max(axis=1)


def build_platelet(spec: PlateletSpec) -> Platelet:
    """Build the spheres of a platelet from its spec (deterministic for a given seed)."""
    uv, sites, is_edge = _layout(replace(spec, rotation_deg=0.0))
    theta = math.radians(spec.rotation_deg)
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    return Platelet(spec=spec, uv=_frozen(uv @ rot.T), site_uv=_frozen(sites @ rot.T),
                    is_edge=is_edge)


@functools.lru_cache(maxsize=64)
def _layout(spec: PlateletSpec):
    """(sphere centres, sites, is_edge) of an unrotated platelet; cached, as protocols build the
    same platelet once per case."""
    circumradius = spec.diameter_um / 2.0 + spec.rim_offset
    sites = lattice_sites(spec.spacing_um, circumradius)
    tol = 1e-9 * spec.spacing_um
    depth = hexagon_distance_inside(sites, circumradius, 0.0)
    keep = depth >= -tol
    sites, depth = sites[keep], depth[keep]
    # rim spheres: the outermost row of sites, within half a row spacing of it (the boundary
    # itself when D/2 + rim_offset is a whole number of rows; otherwise the row lies deeper,
    # and a band from the boundary would leave the platelet without a rim);
    # rim_spheres_per_spacing k puts k - 1 more spheres between neighbours along it (and
    # jitters them by 1/k as much, so they keep their order)
    rim_band = spec.spacing_um * math.sqrt(3.0) / 4.0
    outer = float(depth.min()) if depth.min() > tol else 0.0
    is_edge = depth < outer + rim_band
    circumradius -= 2.0 * outer / math.sqrt(3.0)  # the hexagon through the rim row
    k = spec.rim_spheres_per_spacing
    if k > 1:
        rim = denser_rim(sites[is_edge], k)
        sites = np.vstack([rim, sites[~is_edge]])
        is_edge = np.arange(sites.shape[0]) < rim.shape[0]
    offsets = jitter_offsets(sites.shape[0], spec.jitter * spec.spacing_um, spec.seed)
    offsets[is_edge] /= k
    if spec.arrangement != "jitter":
        offsets = _along_rim(sites, offsets)
    if spec.fixed_rim_corners:
        offsets[is_edge & at_corner(sites, spec.spacing_um)] = 0.0
    uv = sites + offsets
    if spec.arrangement == "jitter":
        return _frozen(uv), _frozen(sites), _frozen(is_edge)
    face = _face_spheres(spec, int((~is_edge).sum()), uv[is_edge], circumradius, rim_band)
    uv[~is_edge] = face
    sites = sites.copy()
    sites[~is_edge] = face  # no lattice sites on the face: the spheres are where they are
    return _frozen(uv), _frozen(sites), _frozen(is_edge)


def _face_spheres(spec: PlateletSpec, n: int, rim: np.ndarray, circumradius: float,
                  rim_band: float) -> np.ndarray:
    """The n face spheres (um) of a rim-row arrangement around the fixed ``rim`` spheres.

    Face spheres lie at least ``rim_band`` (um) inside the outline hexagon, as the lattice's
    do; the domain of the equal-area transport and of Lloyd's cells reaches ``rim_band``
    beyond the rim row, so the rim spheres' cells hold the strip of width l sqrt(3)/2 their
    lattice row holds and the face keeps the lattice's area.
    """
    def depth(p):
        return hexagon_distance_inside(p, circumradius, 0.0)

    if spec.arrangement == "spiral":
        return golden_spiral(n, lambda p: depth(p) - rim_band, spec.face_density_per_um2,
                             circumradius, spec.seed)
    start = poisson_disk(n, lambda p: depth(p) >= rim_band,
                         (-circumradius, circumradius, -circumradius, circumradius),
                         POISSON_MIN_DISTANCE_FRACTION * spec.spacing_um, spec.seed, fixed=rim)
    if spec.arrangement == "poisson-disk":
        return start
    reach = circumradius + spec.spacing_um
    uniform = equal_area_transport(start, depth, -rim_band, spec.spacing_um, reach, rim)
    if spec.arrangement == "blue-noise":
        return relaxed_apart(uniform, depth, rim_band,
                             BLUE_NOISE_MIN_DISTANCE_FRACTION * spec.spacing_um, rim)
    return lloyd_relaxed(uniform, depth, -rim_band, spec.spacing_um, reach, rim)


def _along_rim(sites: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Offsets projected on the direction of the hexagon edge nearest to each site."""
    angles = np.deg2rad(30.0 + 60.0 * np.arange(6))
    normals = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    nearest = normals[np.argmax(sites @ normals.T, axis=1)]
    tangents = np.stack([-nearest[:, 1], nearest[:, 0]], axis=1)
    return tangents * (offsets * tangents).sum(axis=1, keepdims=True)


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def count_report() -> list[dict]:
    """Sphere counts of the default platelets against the paper's counts."""
    rows = []
    for diameter, paper in PAPER_SPHERE_COUNTS.items():
        n = build_platelet(PlateletSpec(diameter_um=diameter, jitter=0.0)).n_spheres
        rows.append({"diameter_um": diameter, "spheres": n, "paper_spheres": paper,
                     "relative_difference": (n - paper) / paper})
    return rows
