"""Many-platelet assemblies: N rigid platelets of spheres in a box, placed without overlap.

An assembly is built in three seeded steps (the same spec always gives the same assembly):

1. **Sizes**: N diameters (um) from a distribution: ``fixed`` (D,), ``uniform`` (lo, hi) or
   ``lognormal`` (median, sigma, lo, hi), the lognormal kept inside [lo, hi] by rejection. Each
   platelet is ``clayflow.geometry.build_platelet`` of the base PlateletSpec (thickness,
   spacing, arrangement, jitter, density) with its own diameter and seed.
2. **Orientations**: ``random`` (normals uniform on the sphere) or ``aligned`` (normals from a
   Fisher distribution about +z of concentration ``kappa``: 0 is random, large is a bedded
   fabric), each turned by a uniform random angle about its normal.
3. **Placement** by random sequential addition (RSA), largest platelet first, in a box whose
   volume gives the requested *initial* solids fraction, or in a box of given edge lengths. The
   solid volume of a platelet is the union of its spheres
   (:func:`clayflow.geometry.volume.platelet_union_volume_um3`), the one solid volume of every
   solids fraction and void ratio of every protocol; the nominal hexagon area x thickness
   (what the mass uses) is reported beside it (``nominal_solid_volume_um3``). A trial position is rejected when any
   sphere of it lies closer than ``min_centre_distance_um`` to a sphere of an earlier platelet
   (every periodic image is checked; bounding spheres only prune candidates) or, along a walled
   axis, closer than ``wall_clearance_um`` to a wall.

The no-overlap criterion: ``min_centre_distance_um = None`` (the default) means
``DEFAULT_MIN_DISTANCE_UM``, the default law's cutoff (0.064 um; the assembly protocols put
the longest cutoff of their laws there), so a built assembly starts with zero pair force and
zero pair energy. Giving the law's contact
distance (0.044 um) lets platelets start inside each other's wells, never in stiff contact.
RSA jams at a few per cent solids for randomly oriented platelets: dense samples come from the
compression protocols.

Boundaries: ``periodic`` (p p p), ``z-walls`` (periodic in x, y; a floor at z = 0 and a lid at
z = Lz: LAMMPS ``p p f``) and ``walls`` (walls on all six faces, ``f f f``: an oedometer cell).

Lengths um, masses pg, densities pg/um^3.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from clayflow.errors import ParameterError, require_positive
from clayflow.geometry import EDGE_TYPE, FACE_TYPE, PlateletSpec, build_platelet
from clayflow.geometry.volume import nominal_volume_um3, platelet_union_volume_um3
from clayflow.laws import BarrierWellLaw
from clayflow.scenes.datafile import sphere_volume_um3, write_box_atoms

DISTRIBUTIONS = {"fixed": 1, "uniform": 2, "lognormal": 4}  # name -> numbers it takes
FABRICS = ("random", "aligned")
BOUNDARIES = {"periodic": (True, True, True), "z-walls": (True, True, False),
              "walls": (False, False, False)}
#: the default sphere arrangement of assembly platelets: jitter 0.8 leaves no residual lattice
#: order (registry spread at the noise floor, benchmarks/results/jitter_sweep.md) at the
#: lattice's sphere count, and builds without a second RSA inside every platelet
ASSEMBLY_JITTER = 0.8
#: the default no-overlap distance between sphere centres of different platelets (um): the
#: cutoff of the default law
DEFAULT_MIN_DISTANCE_UM = BarrierWellLaw().cutoff_um


def default_platelet() -> PlateletSpec:
    """The base platelet of an assembly: 0.04 um thick, spacing 0.025 um, jitter 0.8."""
    return PlateletSpec(diameter_um=0.3, jitter=ASSEMBLY_JITTER)


@dataclass(frozen=True)
class AssemblySpec:
    """Everything that defines an assembly (lengths um).

    ``platelet`` gives thickness, spacing, arrangement, jitter and density (its diameter and
    seed are replaced per platelet). ``diameters_um``: (D,) for ``fixed``, (lo, hi) for
    ``uniform``, (median, sigma, lo, hi) for ``lognormal``. The box is ``box_um`` (edge
    lengths) if given, otherwise the volume at ``solids_fraction`` with edges in the ratio
    ``box_aspect``. ``min_centre_distance_um`` None: the default law's cutoff (see module).

    >>> spec = AssemblySpec(n_platelets=4, diameters_um=(0.2,), distribution="fixed")
    >>> a = build_assembly(spec)
    >>> a.n_platelets, round(a.solids_fraction, 6)
    (4, 0.02)
    """

    n_platelets: int = 200
    platelet: PlateletSpec = field(default_factory=default_platelet)
    distribution: str = "uniform"
    diameters_um: tuple = (0.2, 0.4)
    fabric: str = "random"
    kappa: float = 0.0
    boundary: str = "periodic"
    solids_fraction: float = 0.02
    box_aspect: tuple = (1.0, 1.0, 1.0)
    box_um: tuple | None = None
    min_centre_distance_um: float | None = None
    wall_clearance_um: float | None = None  # None: sphere radius + min_centre_distance_um
    max_attempts: int = 20000
    seed: int = 1

    def __post_init__(self):
        if not (isinstance(self.n_platelets, int) and self.n_platelets >= 1):
            raise ParameterError("n_platelets", self.n_platelets, "an integer >= 1")
        if self.distribution not in DISTRIBUTIONS:
            raise ParameterError("distribution", self.distribution, "one of " + ", ".join(DISTRIBUTIONS))
        need = DISTRIBUTIONS[self.distribution]
        values = tuple(self.diameters_um)
        if len(values) != need or not all(isinstance(v, (int, float)) and math.isfinite(v)
                                          and v > 0 for v in values):
            raise ParameterError("diameters_um", self.diameters_um,
                                 f"{need} positive numbers for {self.distribution} "
                                 "((D,), (lo, hi) or (median, sigma, lo, hi), um)")
        lo, hi = self.diameter_bounds
        if not lo <= hi:
            raise ParameterError("diameters_um", self.diameters_um, "lo <= hi")
        if self.distribution == "lognormal" and not lo <= values[0] <= hi:
            raise ParameterError("diameters_um", self.diameters_um, "a median inside [lo, hi]")
        if not self.platelet.spacing_um < lo:
            raise ParameterError("diameters_um", self.diameters_um,
                                 f"diameters above the sphere spacing ({self.platelet.spacing_um} um)")
        if self.fabric not in FABRICS:
            raise ParameterError("fabric", self.fabric, "one of " + ", ".join(FABRICS))
        if not (math.isfinite(self.kappa) and self.kappa >= 0):
            raise ParameterError("kappa", self.kappa, "a Fisher concentration >= 0")
        if self.boundary not in BOUNDARIES:
            raise ParameterError("boundary", self.boundary, "one of " + ", ".join(BOUNDARIES))
        if self.box_um is None:
            if not (isinstance(self.solids_fraction, (int, float)) and 0.0 < self.solids_fraction < 0.5):
                raise ParameterError("solids_fraction", self.solids_fraction,
                                     "in (0, 0.5): random sequential addition builds sparse "
                                     "assemblies; compress them in LAMMPS")
            if len(self.box_aspect) != 3:
                raise ParameterError("box_aspect", self.box_aspect, "three positive numbers")
            for value in self.box_aspect:
                require_positive("box_aspect", value)
        else:
            if len(self.box_um) != 3:
                raise ParameterError("box_um", self.box_um, "three positive edge lengths, um")
            for value in self.box_um:
                require_positive("box_um", value)
        if self.min_centre_distance_um is not None:
            require_positive("min_centre_distance_um", self.min_centre_distance_um)
        if self.wall_clearance_um is not None:
            require_positive("wall_clearance_um", self.wall_clearance_um)
        if not (isinstance(self.max_attempts, int) and self.max_attempts >= 1):
            raise ParameterError("max_attempts", self.max_attempts, "an integer >= 1")
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ParameterError("seed", self.seed, "an integer >= 0")

    @property
    def diameter_bounds(self) -> tuple[float, float]:
        """(smallest, largest) possible diameter, um."""
        d = tuple(float(v) for v in self.diameters_um)
        if self.distribution == "fixed":
            return d[0], d[0]
        return (d[0], d[1]) if self.distribution == "uniform" else (d[2], d[3])

    @property
    def periodic(self) -> tuple[bool, bool, bool]:
        return BOUNDARIES[self.boundary]

    @property
    def min_distance_um(self) -> float:
        """The no-overlap distance between sphere centres of different platelets (um)."""
        if self.min_centre_distance_um is not None:
            return float(self.min_centre_distance_um)
        return DEFAULT_MIN_DISTANCE_UM

    def to_dict(self) -> dict:
        data = asdict(self)
        data["platelet"] = self.platelet.to_dict()
        for key in ("diameters_um", "box_aspect", "box_um"):
            if data[key] is not None:
                data[key] = [float(v) for v in data[key]]
        return data


@dataclass(frozen=True)
class Assembly:
    """A built assembly: per-sphere arrays and per-platelet arrays (lengths um, masses pg).

    The box is orthogonal, [0, L]; sphere positions ``xyz`` are unwrapped (each platelet is
    contiguous); :meth:`write` wraps them into the box and writes image flags.
    """

    spec: AssemblySpec
    box_um: np.ndarray = field(repr=False)
    xyz: np.ndarray = field(repr=False)
    types: np.ndarray = field(repr=False)
    mol: np.ndarray = field(repr=False)  # 1..N
    density: np.ndarray = field(repr=False)
    centres: np.ndarray = field(repr=False)
    normals: np.ndarray = field(repr=False)
    platelet_diameters: np.ndarray = field(repr=False)
    platelet_volumes: np.ndarray = field(repr=False)  # union of its spheres, um^3
    platelet_nominal_volumes: np.ndarray = field(repr=False)  # hexagon area x thickness, um^3
    platelet_masses: np.ndarray = field(repr=False)
    n_spheres_per_platelet: np.ndarray = field(repr=False)
    attempts: int = 0

    @property
    def n_atoms(self) -> int:
        return int(self.xyz.shape[0])

    @property
    def n_platelets(self) -> int:
        return int(self.centres.shape[0])

    @property
    def thickness_um(self) -> float:
        return self.spec.platelet.thickness_um

    @property
    def solid_volume_um3(self) -> float:
        """The solid volume (um^3): the union of each platelet's spheres, summed."""
        return float(self.platelet_volumes.sum())

    @property
    def solids_fraction(self) -> float:
        return self.solid_volume_um3 / float(np.prod(self.box_um))

    @property
    def max_body_extent_um(self) -> float:
        """The largest body extent as ``fix rigid/small`` measures it (um): see
        :func:`owner_extent`."""
        return owner_extent(self.xyz, self.mol)

    def sphere_masses(self) -> np.ndarray:
        """Mass of each sphere (pg): its platelet's mass shared equally."""
        return np.repeat(self.platelet_masses / self.n_spheres_per_platelet,
                         self.n_spheres_per_platelet)

    def summary(self) -> dict:
        """What the decks and analyses need to know about the assembly (JSON-ready)."""
        masses = self.sphere_masses()
        return {"n_platelets": self.n_platelets, "n_spheres": self.n_atoms,
                "boundary": self.spec.boundary, "periodic": list(self.spec.periodic),
                "box_um": self.box_um.tolist(),
                # the floor wall's plane (walled z), fixed in the lab frame by every protocol
                "floor_z_um": 0.0,
                "solids_fraction": self.solids_fraction, "solid_volume_um3": self.solid_volume_um3,
                "solid_volume": "the union of each platelet's spheres",
                "nominal_solid_volume_um3": float(self.platelet_nominal_volumes.sum()),
                "union_over_nominal_volume": self.solid_volume_um3
                                             / float(self.platelet_nominal_volumes.sum()),
                "thickness_um": self.thickness_um, "spacing_um": self.spec.platelet.spacing_um,
                "diameter_um_min_mean_max": [float(self.platelet_diameters.min()),
                                             float(self.platelet_diameters.mean()),
                                             float(self.platelet_diameters.max())],
                "spheres_per_platelet_mean": float(self.n_spheres_per_platelet.mean()),
                "max_body_extent_um": self.max_body_extent_um,
                "total_mass_pg": float(self.platelet_masses.sum()),
                "sphere_mass_pg_min_mean": [float(masses.min()), float(masses.mean())],
                "rsa_attempts": self.attempts}

    def write(self, path, title: str = "clayflow platelet assembly") -> Path:
        """Write the LAMMPS data file (hybrid sphere molecular, one molecule per platelet)."""
        diameters = np.full(self.n_atoms, self.thickness_um)
        return write_box_atoms(path, self.xyz, self.types, self.mol, diameters, self.density,
                               np.zeros(3), self.box_um, self.spec.periodic,
                               title=f"{title}: {self.n_platelets} platelets, solids fraction "
                                     f"{self.solids_fraction:.6g}")


# ------------------------------------------------------------------ sampling

def sample_diameters(spec: AssemblySpec, rng: np.random.Generator) -> np.ndarray:
    """N platelet diameters (um), largest first (RSA places the largest first)."""
    n = spec.n_platelets
    if spec.distribution == "fixed":
        d = np.full(n, float(spec.diameters_um[0]))
    elif spec.distribution == "uniform":
        lo, hi = spec.diameters_um
        d = rng.uniform(lo, hi, n)
    else:
        median, sigma, lo, hi = spec.diameters_um
        d = np.empty(0)
        for _ in range(1000):  # rejection keeps the lognormal shape inside [lo, hi]
            draw = median * np.exp(sigma * rng.standard_normal(2 * n))
            d = np.concatenate([d, draw[(draw >= lo) & (draw <= hi)]])
            if d.size >= n:
                break
        else:
            raise ParameterError("diameters_um", spec.diameters_um, "a lognormal with mass inside [lo, hi]")
        d = d[:n]
    return np.sort(d)[::-1]


def sample_normals(n: int, kappa: float, rng: np.random.Generator) -> np.ndarray:
    """Unit normals: uniform on the sphere (kappa = 0) or Fisher about +z (kappa > 0)."""
    u = rng.uniform(0.0, 1.0, n)
    if kappa <= 0:
        w = 2.0 * u - 1.0
    else:  # inverse CDF of the Fisher distribution's cos(theta), stable for large kappa
        w = 1.0 + np.log(u + (1.0 - u) * np.exp(-2.0 * kappa)) / kappa
    phi = rng.uniform(0.0, 2.0 * math.pi, n)
    s = np.sqrt(np.clip(1.0 - w * w, 0.0, None))
    return np.stack([s * np.cos(phi), s * np.sin(phi), w], axis=1)


def plane_axes(normal: np.ndarray, angle: float) -> tuple[np.ndarray, np.ndarray]:
    """Two in-plane unit axes (e1, e2), e1 x e2 = normal, turned by ``angle`` (rad) about it."""
    n = normal / np.linalg.norm(normal)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    a = np.cross(n, helper)
    a /= np.linalg.norm(a)
    b = np.cross(n, a)
    e1 = math.cos(angle) * a + math.sin(angle) * b
    return e1, np.cross(n, e1)


# ------------------------------------------------------------------ building

def box_lengths(spec: AssemblySpec, solid_volume_um3: float) -> np.ndarray:
    """Box edge lengths (um): given, or the initial solids fraction at the requested aspect."""
    if spec.box_um is not None:
        return np.asarray(spec.box_um, float)
    aspect = np.asarray(spec.box_aspect, float)
    volume = solid_volume_um3 / spec.solids_fraction
    return aspect * (volume / np.prod(aspect)) ** (1.0 / 3.0)


def build_assembly(spec: AssemblySpec) -> Assembly:
    """Place the platelets by RSA (module docstring); a box too full to finish, or too small
    for the platelets, is a :class:`ParameterError` naming what to change."""
    rng = np.random.default_rng(spec.seed)
    diameters = sample_diameters(spec, rng)
    platelets = [build_platelet(replace(spec.platelet, diameter_um=float(d),
                                        seed=int(spec.seed * 100003 + k), rotation_deg=0.0))
                 for k, d in enumerate(diameters)]
    volumes = np.array([platelet_union_volume_um3(p.spec) for p in platelets])
    lengths = box_lengths(spec, float(volumes.sum()))
    if spec.box_um is not None and not volumes.sum() / np.prod(lengths) < 0.5:
        raise ParameterError("box_um", spec.box_um, "a box at least twice the solid volume "
                             f"({volumes.sum():.4g} um^3)")
    gap = spec.min_distance_um
    clearance = (0.5 * spec.platelet.thickness_um + gap if spec.wall_clearance_um is None
                 else spec.wall_clearance_um)
    periodic = np.array(spec.periodic)
    reach = np.array([np.linalg.norm(p.uv, axis=1).max() for p in platelets])
    # a platelet must fit, and must not meet its own periodic image
    room = np.where(periodic, lengths - gap, lengths - 2 * clearance)
    if not np.all(2 * reach.max() < room):
        raise ParameterError("solids_fraction" if spec.box_um is None else "box_um",
                             spec.solids_fraction if spec.box_um is None else spec.box_um,
                             f"a box larger than the platelets (box {lengths.round(3).tolist()} um, "
                             f"largest platelet {2 * reach.max():.3f} um across): lower the solids "
                             "fraction or add platelets")
    shifts = np.array([(i, j, k) for i in ((-1, 0, 1) if periodic[0] else (0,))
                       for j in ((-1, 0, 1) if periodic[1] else (0,))
                       for k in ((-1, 0, 1) if periodic[2] else (0,))], float) * lengths
    kappa = spec.kappa if spec.fabric == "aligned" else 0.0
    placed, centres, normals = [], np.zeros((0, 3)), []
    attempts = 0
    for k, p in enumerate(platelets):
        for _ in range(spec.max_attempts):
            attempts += 1
            n = sample_normals(1, kappa, rng)[0]
            e1, e2 = plane_axes(n, rng.uniform(0.0, 2.0 * math.pi))
            c = rng.uniform(0.0, 1.0, 3) * lengths
            xyz = c + p.uv[:, :1] * e1 + p.uv[:, 1:] * e2
            walled = ~periodic
            if walled.any() and (np.any(xyz[:, walled].min(axis=0) < clearance)
                                 or np.any(xyz[:, walled].max(axis=0) > lengths[walled] - clearance)):
                continue
            if centres.shape[0] and _overlaps(xyz, c, reach[k], placed, centres, reach[:k],
                                               shifts, gap):
                continue
            placed.append(xyz)
            centres = np.vstack([centres, c])
            normals.append(n)
            break
        else:
            raise ParameterError("solids_fraction" if spec.box_um is None else "box_um",
                                 spec.solids_fraction if spec.box_um is None else spec.box_um,
                                 f"a box random sequential addition can fill: placed only {k} of "
                                 f"{spec.n_platelets} platelets ({spec.max_attempts} attempts for "
                                 "the next); lower the solids fraction and compress in LAMMPS")
    counts = np.array([p.n_spheres for p in platelets])
    mol = np.repeat(np.arange(1, len(platelets) + 1), counts)
    types = np.concatenate([np.where(p.is_edge, EDGE_TYPE, FACE_TYPE) for p in platelets])
    masses = np.array([p.spec.mass_pg for p in platelets])
    sphere_volume = sphere_volume_um3(spec.platelet.thickness_um)
    return Assembly(spec=spec, box_um=lengths, xyz=np.vstack(placed), types=types, mol=mol,
                    density=np.repeat(masses / counts / sphere_volume, counts), centres=centres,
                    normals=np.array(normals), platelet_diameters=diameters,
                    platelet_volumes=volumes,
                    platelet_nominal_volumes=np.array([nominal_volume_um3(p.spec) for p in platelets]),
                    platelet_masses=masses,
                    n_spheres_per_platelet=counts, attempts=attempts)


def _overlaps(xyz, c, r, placed, centres, reaches, shifts, gap) -> bool:
    """True when the trial platelet comes within ``gap`` of a placed platelet or an image."""
    d = np.linalg.norm(centres[:, None, :] + shifts[None, :, :] - c, axis=2)  # (k, images)
    for j, s in zip(*np.nonzero(d < reaches[:, None] + r + gap)):
        other = placed[j] + shifts[s]
        close = xyz[np.linalg.norm(xyz - (centres[j] + shifts[s]), axis=1) < reaches[j] + gap]
        if close.size and ((close[:, None, :] - other[None, :, :]) ** 2).sum(axis=2).min() < gap * gap:
            return True
    return False


def owner_extent(xyz_unwrapped: np.ndarray, mol: np.ndarray) -> float:
    """Largest distance (um) from a body's owner sphere to its other spheres, as ``fix
    rigid/small`` prints it ("max distance from body owner to body atom"): the owner is the
    sphere nearest the centre of the body's bounding box (in the lab frame, so it can change
    when a platelet turns). The ghost cutoff must exceed it."""
    mol = np.asarray(mol).astype(np.int64)
    order = np.argsort(mol, kind="stable")
    bounds = np.flatnonzero(np.r_[True, np.diff(mol[order]) != 0, True])
    best = 0.0
    for start, stop in zip(bounds[:-1], bounds[1:]):
        p = xyz_unwrapped[order[start:stop]]
        centre = 0.5 * (p.min(axis=0) + p.max(axis=0))
        owner = p[np.argmin(((p - centre) ** 2).sum(axis=1))]
        best = max(best, float(np.sqrt(((p - owner) ** 2).sum(axis=1).max())))
    return best
