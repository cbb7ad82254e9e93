"""Sphere-to-sphere normal laws, their tables and the checks run before any simulation.

A law gives the normal force F(r) between two spheres at centre distance r (um), in nN,
positive = repulsive, and its energy E(r) = integral of F from r to the cutoff (fJ), so that
E(cutoff) = 0 and F = -dE/dr. Laws are written as LAMMPS ``pair_style table`` files.

Families:
- ``barrier-well`` (paper Fig. 4b shape): stiff linear contact repulsion below
  ``contact_distance_um``, a smooth attractive well, a smooth repulsive barrier further out,
  zero beyond the barrier. The bumps are (1 - u^2)^2 with u = (r - centre)/halfwidth.
- ``linear-spring``: F = k (r0 - r) for r < r0, zero beyond.
- ``tabulated``: any F(r) sampled from a CSV file (columns r_um, force_nN) or a callable.
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .errors import LawError, ParameterError, require_non_negative, require_positive

TABLE_KEYWORD = "CLAYFLOW"


def _bump_energy(r, centre, halfwidth, amplitude):
    """Energy (fJ) integral_r^inf of amplitude*(1-u^2)^2 dr', u = (r'-centre)/halfwidth."""
    u = np.clip((np.asarray(r, float) - centre) / halfwidth, -1.0, 1.0)
    g = lambda x: x - 2.0 * x ** 3 / 3.0 + x ** 5 / 5.0  # noqa: E731
    return amplitude * halfwidth * (g(1.0) - g(u))


def _bump_force(r, centre, halfwidth, amplitude):
    u = (np.asarray(r, float) - centre) / halfwidth
    return np.where(np.abs(u) < 1.0, amplitude * (1.0 - u ** 2) ** 2, 0.0)


class SphereLaw:
    """Base class: a named, parameterised normal law F(r) with energy E(r)."""

    name = "law"
    cutoff_um: float

    def force(self, r):
        """Normal force (nN, positive repulsive) at centre distance r (um)."""
        raise NotImplementedError

    def energy(self, r):
        """Pair energy (fJ) at centre distance r (um); zero at and beyond the cutoff."""
        raise NotImplementedError

    def to_dict(self) -> dict:
        return {"name": self.name, **asdict(self)}


@dataclass(frozen=True)
class BarrierWellLaw(SphereLaw):
    """Repulsive barrier far out, attractive well, stiff contact repulsion (paper Fig. 4b).

    Lengths in um, forces in nN, stiffness in nN/um. The default is tuned so that parallel
    jittered platelets of the default scene have zero normal force at h = 0.002 um (see
    ``docs/laws.md``): for a uniform sphere density the platelet pressure is
    2 pi n^2 D E(D), so the contact stiffness is chosen to make E(0.042 um) = 0.
    """

    contact_distance_um: float = 0.044
    contact_stiffness_nN_per_um: float = 23.466666666666665
    well_depth_nN: float = 0.010
    well_centre_um: float = 0.050
    well_halfwidth_um: float = 0.006
    barrier_height_nN: float = 0.004
    barrier_centre_um: float = 0.060
    barrier_halfwidth_um: float = 0.004

    name = "barrier-well"

    def __post_init__(self):
        for key in ("contact_distance_um", "contact_stiffness_nN_per_um", "well_centre_um",
                    "well_halfwidth_um", "barrier_centre_um", "barrier_halfwidth_um"):
            require_positive(key, getattr(self, key))
        for key in ("well_depth_nN", "barrier_height_nN"):
            require_non_negative(key, getattr(self, key))
        if not self.well_centre_um - self.well_halfwidth_um > 0:
            raise ParameterError("well_halfwidth_um", self.well_halfwidth_um,
                                 f"< well_centre_um ({self.well_centre_um})")
        if not self.barrier_centre_um - self.barrier_halfwidth_um > 0:
            raise ParameterError("barrier_halfwidth_um", self.barrier_halfwidth_um,
                                 f"< barrier_centre_um ({self.barrier_centre_um})")

    @property
    def cutoff_um(self) -> float:
        return max(self.contact_distance_um, self.well_centre_um + self.well_halfwidth_um,
                   self.barrier_centre_um + self.barrier_halfwidth_um)

    def force(self, r):
        r = np.asarray(r, float)
        contact = np.where(r < self.contact_distance_um,
                           self.contact_stiffness_nN_per_um * (self.contact_distance_um - r), 0.0)
        return (contact
                - _bump_force(r, self.well_centre_um, self.well_halfwidth_um, self.well_depth_nN)
                + _bump_force(r, self.barrier_centre_um, self.barrier_halfwidth_um,
                              self.barrier_height_nN))

    def energy(self, r):
        r = np.asarray(r, float)
        overlap = np.clip(self.contact_distance_um - r, 0.0, None)
        return (0.5 * self.contact_stiffness_nN_per_um * overlap ** 2
                - _bump_energy(r, self.well_centre_um, self.well_halfwidth_um, self.well_depth_nN)
                + _bump_energy(r, self.barrier_centre_um, self.barrier_halfwidth_um,
                               self.barrier_height_nN))


@dataclass(frozen=True)
class LinearSpringLaw(SphereLaw):
    """Purely repulsive linear spring: F = k (r0 - r) for r < r0 (um, nN/um)."""

    contact_distance_um: float = 0.044
    stiffness_nN_per_um: float = 20.0

    name = "linear-spring"

    def __post_init__(self):
        require_positive("contact_distance_um", self.contact_distance_um)
        require_positive("stiffness_nN_per_um", self.stiffness_nN_per_um)

    @property
    def cutoff_um(self) -> float:
        return self.contact_distance_um

    def force(self, r):
        r = np.asarray(r, float)
        return np.where(r < self.contact_distance_um,
                        self.stiffness_nN_per_um * (self.contact_distance_um - r), 0.0)

    def energy(self, r):
        overlap = np.clip(self.contact_distance_um - np.asarray(r, float), 0.0, None)
        return 0.5 * self.stiffness_nN_per_um * overlap ** 2


@dataclass(frozen=True)
class TabulatedLaw(SphereLaw):
    """A user law F(r) given at points (r_um ascending, force_nN); zero beyond the last r.

    Force is interpolated linearly between the points; energy is the exact integral of
    that piecewise-linear force from r to the cutoff (the last point), so F = -dE/dr holds.
    The last force value must be zero (no jump at the cutoff).
    """

    r_um: tuple
    force_nN: tuple
    source: str = "user"

    name = "tabulated"

    def __post_init__(self):
        r = np.asarray(self.r_um, float)
        f = np.asarray(self.force_nN, float)
        if r.ndim != 1 or r.shape != f.shape or r.size < 4:
            raise LawError("a tabulated law needs at least 4 (r_um, force_nN) points")
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(f))):
            raise LawError("a tabulated law holds NaN or infinite values")
        if np.any(r <= 0) or np.any(np.diff(r) <= 0):
            raise LawError("r_um must be > 0 and strictly ascending")
        if abs(f[-1]) > 1e-12 * max(1.0, np.abs(f).max()):
            raise LawError(f"the force at the cutoff r = {r[-1]} um must be 0, got {f[-1]} nN: "
                           "extend the points to where the force vanishes")

    @classmethod
    def from_csv(cls, path) -> "TabulatedLaw":
        """Read columns ``r_um, force_nN`` (a header row is required)."""
        path = Path(path)
        try:
            with path.open(newline="") as handle:
                rows = list(csv.DictReader(handle))
        except OSError as exc:
            raise LawError(f"cannot read law CSV {path}: {exc.strerror}") from exc
        if not rows or not {"r_um", "force_nN"} <= set(rows[0]):
            raise LawError(f"{path} needs a header with columns r_um and force_nN")
        try:
            r = tuple(float(row["r_um"]) for row in rows)
            f = tuple(float(row["force_nN"]) for row in rows)
        except ValueError as exc:
            raise LawError(f"{path}: a value is not a number ({exc})") from exc
        return cls(r_um=r, force_nN=f, source=str(path))

    @classmethod
    def from_callable(cls, force: Callable, r_min_um: float, cutoff_um: float,
                      n_points: int = 4001) -> "TabulatedLaw":
        """Sample a Python callable F(r) (nN, r in um) on [r_min_um, cutoff_um]."""
        r = np.linspace(r_min_um, cutoff_um, n_points)
        f = np.asarray([float(force(x)) for x in r])
        return cls(r_um=tuple(r), force_nN=tuple(f), source=getattr(force, "__name__", "callable"))

    @property
    def cutoff_um(self) -> float:
        return float(self.r_um[-1])

    def force(self, r):
        return np.interp(r, self.r_um, self.force_nN, left=np.nan, right=0.0)

    def energy(self, r):
        rr = np.asarray(self.r_um, float)
        ff = np.asarray(self.force_nN, float)
        # cumulative integral from the cutoff inwards, exact for piecewise-linear F
        segment = 0.5 * (ff[1:] + ff[:-1]) * np.diff(rr)
        e_nodes = np.concatenate([np.cumsum(segment[::-1])[::-1], [0.0]])
        r = np.asarray(r, float)
        idx = np.clip(np.searchsorted(rr, r, side="right") - 1, 0, rr.size - 2)
        f_at = np.interp(r, rr, ff)
        # energy from r to the next node plus the node's energy
        partial = 0.5 * (f_at + ff[idx + 1]) * (rr[idx + 1] - r)
        e = e_nodes[idx + 1] + partial
        return np.where(r >= rr[-1], 0.0, np.where(r < rr[0], np.nan, e))

    def to_dict(self) -> dict:
        return {"name": self.name, "source": self.source,
                "r_um": list(self.r_um), "force_nN": list(self.force_nN)}


LAW_FAMILIES = {"barrier-well": BarrierWellLaw, "linear-spring": LinearSpringLaw}


def make_law(name: str, **params) -> SphereLaw:
    """Build a law by family name with named parameters (units in the names)."""
    if name not in LAW_FAMILIES:
        raise ParameterError("law", name, "one of " + ", ".join(sorted(LAW_FAMILIES))
                             + " (or a CSV file of r_um, force_nN)")
    family = LAW_FAMILIES[name]
    allowed = {f for f in family.__dataclass_fields__}
    unknown = set(params) - allowed
    if unknown:
        raise ParameterError("law parameter", sorted(unknown)[0],
                             f"parameters of {name}: " + ", ".join(sorted(allowed)))
    return family(**params)


# ---------------------------------------------------------------- tables

@dataclass(frozen=True)
class Table:
    """A law sampled for ``pair_style table linear`` (r in um, energy fJ, force nN)."""

    r_um: np.ndarray
    energy_fJ: np.ndarray
    force_nN: np.ndarray
    keyword: str = TABLE_KEYWORD

    @property
    def r_min_um(self) -> float:
        return float(self.r_um[0])

    @property
    def cutoff_um(self) -> float:
        return float(self.r_um[-1])

    @property
    def n_points(self) -> int:
        return int(self.r_um.size)


def tabulate(law: SphereLaw, r_min_um: float, n_points: int = 4000) -> Table:
    """Sample a law on an even grid from r_min_um to its cutoff."""
    if not (0 < r_min_um < law.cutoff_um):
        raise ParameterError("table r_min_um", r_min_um, f"0 < r_min_um < cutoff ({law.cutoff_um} um)")
    if not (isinstance(n_points, int) and 10 <= n_points <= 1_000_000):
        raise ParameterError("table n_points", n_points, "an integer in [10, 1000000]")
    r = np.linspace(r_min_um, law.cutoff_um, n_points)
    return Table(r_um=r, energy_fJ=np.asarray(law.energy(r), float),
                 force_nN=np.asarray(law.force(r), float))


def write_table(table: Table, path, header: str = "") -> Path:
    """Write a table file that ``pair_style table linear N`` reads (keyword CLAYFLOW)."""
    path = Path(path)
    lines = ["# clayflow sphere normal law, units micro (r um, energy fJ, force nN)"]
    lines += [f"# {line}" for line in header.splitlines()]
    lines += ["", table.keyword,
              f"N {table.n_points} R {table.r_min_um:.12g} {table.cutoff_um:.12g}", ""]
    for i, (r, e, f) in enumerate(zip(table.r_um, table.energy_fJ, table.force_nN), start=1):
        lines.append(f"{i} {r:.12g} {e:.12e} {f:.12e}")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
    return path


def read_table(path, keyword: str = TABLE_KEYWORD) -> Table:
    """Read a table file written by :func:`write_table` (or by LAMMPS ``pair_write``)."""
    lines = Path(path).read_text().splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == keyword)
    except StopIteration:
        raise LawError(f"{path} has no section {keyword}") from None
    n = int(lines[start + 1].split()[1])
    rows = [line.split() for line in lines[start + 2:] if line.strip() and not line.startswith("#")]
    data = np.array([[float(x) for x in row[1:4]] for row in rows[:n]])
    return Table(r_um=data[:, 0], energy_fJ=data[:, 1], force_nN=data[:, 2], keyword=keyword)


@dataclass(frozen=True)
class TableCheck:
    """What :func:`check_table` measured (forces nN, lengths um)."""

    max_force_nN: float
    consistency_error: float  # max |F + dE/dr| / max |F|
    interpolation_error: float  # max |F_lin - F| at bin midpoints / max |F|
    cutoff_force_nN: float
    cutoff_energy_fJ: float

    def to_dict(self) -> dict:
        return asdict(self)


def check_table(law: SphereLaw, table: Table, closest_r_um: float | None = None,
                consistency_tol: float = 1e-3, interpolation_tol: float = 1e-3) -> TableCheck:
    """Check a table before a run; raise :class:`LawError` naming what is wrong.

    - no NaN or infinity;
    - F = -dE/dr: central differences of the tabulated energy against the tabulated force;
    - resolution: linear interpolation at bin midpoints against the law itself;
    - cutoff: force and energy vanish at the last point (no jump where pairs leave range);
    - range: the table starts below the closest centre distance the protocol can reach.
    """
    if not (np.all(np.isfinite(table.energy_fJ)) and np.all(np.isfinite(table.force_nN))):
        bad = table.r_um[~(np.isfinite(table.energy_fJ) & np.isfinite(table.force_nN))][0]
        raise LawError(f"the table holds NaN or infinity (first at r = {bad:.6g} um): "
                       "the law is not defined there; raise the table's r_min_um")
    scale = max(float(np.abs(table.force_nN).max()), 1e-300)
    dr = np.diff(table.r_um)
    de_dr = np.diff(table.energy_fJ) / dr
    f_mid = 0.5 * (table.force_nN[1:] + table.force_nN[:-1])
    consistency = float(np.abs(f_mid + de_dr).max() / scale)
    mid = 0.5 * (table.r_um[1:] + table.r_um[:-1])
    interpolation = float(np.abs(f_mid - law.force(mid)).max() / scale)
    result = TableCheck(max_force_nN=scale, consistency_error=consistency,
                        interpolation_error=interpolation,
                        cutoff_force_nN=float(table.force_nN[-1]),
                        cutoff_energy_fJ=float(table.energy_fJ[-1]))
    if interpolation > interpolation_tol:
        raise LawError(f"table too coarse: linear interpolation error {interpolation:.2e} of the "
                       f"largest force (accepted <= {interpolation_tol:g}); raise n_points "
                       f"(now {table.n_points})")
    if consistency > consistency_tol:
        raise LawError(f"energy and force disagree: max |F + dE/dr| = {consistency:.2e} of the "
                       f"largest force (accepted <= {consistency_tol:g}); check the law's energy")
    if abs(result.cutoff_force_nN) > 1e-9 * scale or abs(result.cutoff_energy_fJ) > 1e-9 * scale:
        raise LawError(f"the law does not vanish at its cutoff {table.cutoff_um} um "
                       f"(F = {result.cutoff_force_nN:.3g} nN, E = {result.cutoff_energy_fJ:.3g} fJ)")
    if closest_r_um is not None and table.r_min_um > closest_r_um:
        raise LawError(f"the table starts at r = {table.r_min_um:.6g} um but the protocol can bring "
                       f"sphere centres to {closest_r_um:.6g} um: lower the table's r_min_um "
                       "or stop the approach earlier (end_separation_um)")
    return result


def continuum_pressure(law: SphereLaw, midplane_distance_um, density_per_um2: float):
    """Continuum estimate of the platelet pressure (nN/um^2) between two uniform sphere sheets.

    p(D) = 2 pi n^2 D E(D), D = mid-plane distance (um), n = spheres per um^2 on each face.
    Positive = repulsive.
    """
    d = np.asarray(midplane_distance_um, float)
    return 2.0 * math.pi * density_per_um2 ** 2 * d * law.energy(d)


# ---------------------------------------------------------------- tangential laws

TANGENTIAL_KINDS = ("none", "spring", "coulomb")
#: the "unlimited" spring's Coulomb coefficient: large, but not so large that granular stops
#: re-projecting the spring into the contact plane (see LAMMPS_NOTES.md: 1e10 leaks)
UNLIMITED_MU = 1.0e7


@dataclass(frozen=True)
class TangentialLaw:
    """Sphere tangential law (paper Fig. 8a): a linear spring on the tangential displacement.

    kind ``none``: no tangential force; ``spring``: F_s = k_t * s, no limit; ``coulomb``:
    F_s = min(k_t * s, F_s0 + mu_s * F_N), zero for tensile F_N. Stiffness in nN/um, F_s0 in nN.
    On LAMMPS it acts through ``pair_style granular`` while spheres are in contact
    (r < the normal law's contact distance): see ``docs/tangential.md`` for what that means.
    """

    kind: str = "none"
    stiffness_nN_per_um: float = 0.0
    mu_s: float = 0.0
    offset_nN: float = 0.0

    def __post_init__(self):
        if self.kind not in TANGENTIAL_KINDS:
            raise ParameterError("tangential kind", self.kind, "one of " + ", ".join(TANGENTIAL_KINDS))
        if self.kind != "none":
            require_positive("tangential stiffness_nN_per_um", self.stiffness_nN_per_um)
        if self.kind == "coulomb":
            require_non_negative("mu_s", self.mu_s)
        if self.offset_nN != 0.0:
            raise ParameterError("offset_nN", self.offset_nN,
                                 "0 only: pair granular's Coulomb limit has no cohesive offset "
                                 "F_s0 (see docs/tangential.md)")

    @property
    def active(self) -> bool:
        return self.kind != "none"

    @property
    def granular_mu(self) -> float:
        """The Coulomb coefficient handed to granular (UNLIMITED_MU for an unlimited spring)."""
        return UNLIMITED_MU if self.kind == "spring" else self.mu_s

    def paper_limit(self, normal_force_nN):
        """The paper's limit on |F_s| (nN) for a sphere normal force F_N (positive compressive)."""
        f = np.asarray(normal_force_nN, float)
        if self.kind == "spring":
            return np.full_like(f, np.inf)
        if self.kind == "none":
            return np.zeros_like(f)
        return np.where(f > 0, self.offset_nN + self.mu_s * f, 0.0)

    def to_dict(self) -> dict:
        return asdict(self)


def contact_spring(law: SphereLaw) -> tuple[float, float]:
    """(stiffness nN/um, contact distance um) of a law's linear contact spring.

    A tangential law needs one: granular's normal force k*(r_c - r) then carries exactly the
    law's contact part, so its Coulomb limit sees the paper's F_N in contact.
    """
    if isinstance(law, BarrierWellLaw):
        return law.contact_stiffness_nN_per_um, law.contact_distance_um
    if isinstance(law, LinearSpringLaw):
        return law.stiffness_nN_per_um, law.contact_distance_um
    raise LawError(f"a tangential law needs a normal law with a linear contact spring "
                   f"(barrier-well or linear-spring), not {law.name}")


@dataclass(frozen=True)
class WithoutContactSpring(SphereLaw):
    """A law minus its linear contact spring: the part the table carries when granular is on."""

    base: SphereLaw

    name = "without-contact"

    @property
    def cutoff_um(self) -> float:
        return self.base.cutoff_um

    def force(self, r):
        k, rc = contact_spring(self.base)
        r = np.asarray(r, float)
        return self.base.force(r) - k * np.clip(rc - r, 0.0, None)

    def energy(self, r):
        k, rc = contact_spring(self.base)
        r = np.asarray(r, float)
        return self.base.energy(r) - 0.5 * k * np.clip(rc - r, 0.0, None) ** 2

    def to_dict(self) -> dict:
        return {"name": self.name, "base": self.base.to_dict()}


# ---------------------------------------------------------------- per type pair

def pair_laws(law: SphereLaw, edge_face_law: SphereLaw | None = None,
              edge_edge_law: SphereLaw | None = None) -> dict[str, SphereLaw]:
    """The law of each sphere-type pair: face-face, edge-face, edge-edge (None: the first)."""
    return {"face-face": law, "edge-face": edge_face_law or law, "edge-edge": edge_edge_law or law}


def check_pair_laws(laws: dict[str, SphereLaw], r_min_um: float, n_points: int,
                    closest_r_um: float | None, sphere_mass_pg: float, timestep_us: float,
                    extra_stiffness_nN_per_um: float = 0.0) -> dict:
    """Table checks for every pair law, then the timestep against the stiffest sphere pair.

    A sphere pair is the stiffest oscillator: dt * sqrt(k / m) must stay below 0.3, with k the
    largest |dF/dr| of the tabulated laws plus any tangential stiffness (nN/um), m in pg.
    """
    tables = {pair: tabulate(law, r_min_um, n_points) for pair, law in laws.items()}
    checks = {pair: check_table(laws[pair], tables[pair], closest_r_um).to_dict() for pair in tables}
    stiffness = extra_stiffness_nN_per_um + max(
        float(np.abs(np.diff(t.force_nN) / np.diff(t.r_um)).max()) for t in tables.values())
    omega = math.sqrt(stiffness / sphere_mass_pg)
    if timestep_us * omega > 0.3:
        raise ParameterError("timestep_us", timestep_us,
                             f"<= {0.3 / omega:.3g} us for the sphere stiffness "
                             f"({stiffness:.3g} nN/um) and sphere mass ({sphere_mass_pg:.3g} pg)")
    return {"tables": checks, "stiffness_nN_per_um": stiffness,
            "timestep_stability": timestep_us * omega}
