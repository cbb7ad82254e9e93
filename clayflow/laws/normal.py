"""Sphere-to-sphere normal laws F(r) and their energies.

A law gives the normal force F(r) between two spheres at centre distance r (um), in nN,
positive = repulsive, and its energy E(r) = integral of F from r to the cutoff (fJ), so that
E(cutoff) = 0 and F = -dE/dr. ``laws.tables`` writes them as LAMMPS ``pair_style table`` files.

Families:
- ``barrier-well`` (paper Fig. 4b shape): stiff linear contact repulsion below
  ``contact_distance_um``, a smooth attractive well, a smooth repulsive barrier further out,
  zero beyond the barrier. The bumps are (1 - u^2)^2 with u = (r - centre)/halfwidth.
- ``linear-spring``: F = k (r0 - r) for r < r0, zero beyond.
- ``tabulated``: any F(r) sampled from a CSV file (columns r_um, force_nN) or a callable.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np

from clayflow.errors import LawError, ParameterError, require_non_negative, require_positive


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

    Lengths in um, forces in nN, stiffness in nN/um. For a uniform sphere density the
    platelet pressure is 2 pi n^2 D E(D) (D = mid-plane distance), so parallel platelets feel
    no force where E(D) = 0. Unless ``contact_stiffness_nN_per_um`` is given, the contact
    stiffness is the one that makes E(``zero_energy_distance_um``) = 0: by default D = 0.042 um,
    i.e. zero platelet force at h = 0.002 um for 0.04 um thick platelets (``docs/laws.md``).
    Changing the well or barrier then keeps that zero and moves the stiffness instead.

    >>> round(BarrierWellLaw().contact_stiffness, 4)
    23.4667
    """

    contact_distance_um: float = 0.044
    contact_stiffness_nN_per_um: float | None = None  # None: from zero_energy_distance_um
    zero_energy_distance_um: float = 0.042
    well_depth_nN: float = 0.010
    well_centre_um: float = 0.050
    well_halfwidth_um: float = 0.006
    barrier_height_nN: float = 0.004
    barrier_centre_um: float = 0.060
    barrier_halfwidth_um: float = 0.004

    name = "barrier-well"

    def __post_init__(self):
        for key in ("contact_distance_um", "well_centre_um", "well_halfwidth_um",
                    "barrier_centre_um", "barrier_halfwidth_um"):
            require_positive(key, getattr(self, key))
        if self.contact_stiffness_nN_per_um is not None:
            require_positive("contact_stiffness_nN_per_um", self.contact_stiffness_nN_per_um)
        elif not 0 < self.zero_energy_distance_um < self.contact_distance_um:
            raise ParameterError("zero_energy_distance_um", self.zero_energy_distance_um,
                                 f"0 < zero_energy_distance_um < contact_distance_um "
                                 f"({self.contact_distance_um})")
        for key in ("well_depth_nN", "barrier_height_nN"):
            require_non_negative(key, getattr(self, key))
        if not self.well_centre_um - self.well_halfwidth_um > 0:
            raise ParameterError("well_halfwidth_um", self.well_halfwidth_um,
                                 f"< well_centre_um ({self.well_centre_um})")
        if not self.barrier_centre_um - self.barrier_halfwidth_um > 0:
            raise ParameterError("barrier_halfwidth_um", self.barrier_halfwidth_um,
                                 f"< barrier_centre_um ({self.barrier_centre_um})")
        if self.contact_stiffness <= 0:
            raise ParameterError("zero_energy_distance_um", self.zero_energy_distance_um,
                                 "a distance where the well outweighs the barrier (E < 0 without "
                                 "the contact spring), or give contact_stiffness_nN_per_um")

    @property
    def contact_stiffness(self) -> float:
        """Contact stiffness (nN/um): given, or the one that makes E(zero_energy_distance) = 0."""
        if self.contact_stiffness_nN_per_um is not None:
            return self.contact_stiffness_nN_per_um
        d = self.zero_energy_distance_um
        bumps = (_bump_energy(d, self.well_centre_um, self.well_halfwidth_um, self.well_depth_nN)
                 - _bump_energy(d, self.barrier_centre_um, self.barrier_halfwidth_um,
                                self.barrier_height_nN))
        return float(2.0 * bumps / (self.contact_distance_um - d) ** 2)

    def to_dict(self) -> dict:
        return {**super().to_dict(), "contact_stiffness": self.contact_stiffness}

    @property
    def cutoff_um(self) -> float:
        return max(self.contact_distance_um, self.well_centre_um + self.well_halfwidth_um,
                   self.barrier_centre_um + self.barrier_halfwidth_um)

    def force(self, r):
        r = np.asarray(r, float)
        contact = np.where(r < self.contact_distance_um,
                           self.contact_stiffness * (self.contact_distance_um - r), 0.0)
        return (contact
                - _bump_force(r, self.well_centre_um, self.well_halfwidth_um, self.well_depth_nN)
                + _bump_force(r, self.barrier_centre_um, self.barrier_halfwidth_um,
                              self.barrier_height_nN))

    def energy(self, r):
        r = np.asarray(r, float)
        overlap = np.clip(self.contact_distance_um - r, 0.0, None)
        return (0.5 * self.contact_stiffness * overlap ** 2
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
        from clayflow.laws.csvfile import read_columns

        columns = read_columns(path, ("r_um", "force_nN"), "law")
        return cls(r_um=tuple(columns["r_um"]), force_nN=tuple(columns["force_nN"]), source=str(path))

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
