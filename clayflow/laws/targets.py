"""Platelet-level target laws: what a modeller wants two platelets to feel.

A :class:`PlateletTarget` is a normal force (nN, + repulsive) against the separation h (um)
for one interaction (face-face, edge-face, edge-edge) of one pair of platelets, zero beyond
its last point. Three ways to state one:

- ``from_csv``: columns ``h_um`` and ``force_nN``, or ``pressure_nN_per_um2`` times an area;
- ``shape_target``: the paper's Fig. 5b family: stiff repulsion, zero force at a given h, an
  attraction minimum, a repulsive barrier, zero beyond a range (smooth (1 - u^2)^2 bumps);
- ``dlvo_target``: DLVO between plates (below).

DLVO (Israelachvili, *Intermolecular and Surface Forces*, 3rd ed. 2011, ch. 13-14), pressures
in Pa converted to nN/um^2 (1 nN/um^2 = 1 kPa), positive repulsive:

- van der Waals between two plates of thickness t, non-retarded:
  P_vdW(h) = -(A / 6 pi) [1/h^3 - 2/(h + t)^3 + 1/(h + 2t)^3]  (A: Hamaker constant, J);
- electrical double layer, weak overlap (valid for kappa h >~ 1), 1:1 electrolyte:
  P_edl(h) = 64 n0 kT gamma1 gamma2 exp(-kappa h), gamma = tanh(e psi0 / 4 kT), with the ion
  number density n0 = eps eps0 kT kappa^2 / (2 e^2) from the Debye length 1/kappa; a surface
  charge density sigma gives psi0 through the Grahame equation
  sigma = sqrt(8 n0 eps eps0 kT) sinh(e psi0 / 2 kT). Opposite signs of psi0 (a positive
  kaolinite edge against a negative face) make the double layer attractive;
- below a contact separation (a hydration layer) the sum is replaced by a stiff linear
  repulsion, and beyond the range where |P| falls below 1e-3 of its largest value the
  curve is tapered to zero (a sphere law needs a finite cutoff).

The force is the pressure times an interaction area: the small platelet's face for face-face,
its edge strip (edge length x thickness) for edge-face and coplanar edge-edge (a Derjaguin-type
estimate that treats the strip as a plate: say so when using it).
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from clayflow.errors import LawError, ParameterError, require_positive
from clayflow.store import atomic_path

BOLTZMANN_J_PER_K = 1.380649e-23
ELEMENTARY_CHARGE_C = 1.602176634e-19
VACUUM_PERMITTIVITY_F_PER_M = 8.8541878128e-12
PA_PER_NN_PER_UM2 = 1.0e3
INTERACTIONS = ("face-face", "edge-face", "edge-edge")


@dataclass(frozen=True)
class PlateletTarget:
    """A platelet-level normal law F(h) (h um ascending, F nN), zero beyond the last point."""

    interaction: str
    h_um: tuple
    force_nN: tuple
    source: str = "user"

    def __post_init__(self):
        if self.interaction not in INTERACTIONS:
            raise ParameterError("interaction", self.interaction, "one of " + ", ".join(INTERACTIONS))
        h, f = np.asarray(self.h_um, float), np.asarray(self.force_nN, float)
        if h.ndim != 1 or h.shape != f.shape or h.size < 4:
            raise LawError("a target needs at least 4 (h_um, force_nN) points")
        if not (np.all(np.isfinite(h)) and np.all(np.isfinite(f))) or np.any(np.diff(h) <= 0):
            raise LawError("target separations must be finite and strictly ascending, forces finite")
        if abs(f[-1]) > 1e-9 * max(np.abs(f).max(), 1e-300):
            raise LawError(f"the target force at its last separation ({h[-1]:g} um) must be 0: "
                           "extend it to where the interaction vanishes")

    @property
    def range_um(self) -> float:
        """The separation beyond which the target force is zero (um)."""
        return float(self.h_um[-1])

    def force(self, h_um):
        """Target force (nN) at separations h (um); zero beyond the range; below the first
        point the first segment is extended linearly (the contact branch)."""
        h = np.asarray(h_um, float)
        hh, ff = np.asarray(self.h_um, float), np.asarray(self.force_nN, float)
        slope = (ff[1] - ff[0]) / (hh[1] - hh[0])
        inside = np.interp(h, hh, ff, right=0.0)
        return np.where(h < hh[0], ff[0] + slope * (h - hh[0]), inside)

    def zero_force_um(self) -> float:
        """The innermost separation where the force turns from attraction to repulsion as h
        falls (NaN if it never attracts)."""
        from clayflow.laws.curves import curve_metrics

        return curve_metrics(self.h_um[::-1], self.force_nN[::-1])["zero_force_separation_um"]

    def smoothed(self, sigma_um: float) -> "PlateletTarget":
        """The target convolved with a Gaussian of standard deviation ``sigma_um``: a kink in
        F(h) would make the sphere law jump (F_sphere ~ -d/dD [F(D - t) / D])."""
        h0, h1 = self.h_um[0], self.h_um[-1]
        step = min(sigma_um / 4.0, (h1 - h0) / 2000.0)
        h = np.arange(h0 - 4 * sigma_um, h1 + 4 * sigma_um + step, step)
        kernel_h = np.arange(-4 * sigma_um, 4 * sigma_um + step / 2, step)
        kernel = np.exp(-0.5 * (kernel_h / sigma_um) ** 2)
        f = np.convolve(self.force(h), kernel / kernel.sum(), mode="same")
        keep = (h >= h0) & (h <= h1)
        out = f[keep]
        out[-1] = 0.0
        return PlateletTarget(self.interaction, tuple(h[keep]), tuple(out),
                              source=f"{self.source}, smoothed over {sigma_um:g} um")

    def to_dict(self) -> dict:
        return asdict(self) | {"h_um": list(self.h_um), "force_nN": list(self.force_nN)}

    def write_csv(self, path) -> Path:
        path = Path(path)
        with atomic_path(path) as tmp, tmp.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["h_um", "force_nN"])
            writer.writerows(zip((f"{x:.10g}" for x in self.h_um), (f"{x:.10g}" for x in self.force_nN)))
        return path

    @classmethod
    def from_csv(cls, path, interaction: str = "face-face", area_um2: float | None = None):
        """Columns ``h_um`` and ``force_nN`` (nN), or ``pressure_nN_per_um2`` with ``area_um2``."""
        from clayflow.laws.csvfile import read_columns

        columns = read_columns(path, ("h_um",), "target", ("force_nN", "pressure_nN_per_um2"))
        if "force_nN" in columns and "pressure_nN_per_um2" in columns:
            raise LawError(f"{path} gives both force_nN and pressure_nN_per_um2: keep the one "
                           "the target is")
        if "force_nN" in columns:
            force = columns["force_nN"]
        elif "pressure_nN_per_um2" in columns:
            if area_um2 is None:
                raise LawError(f"{path} gives a pressure: the target needs an area (um^2)")
            force = [p * area_um2 for p in columns["pressure_nN_per_um2"]]
        else:
            raise LawError(f"{path} needs a force_nN or a pressure_nN_per_um2 column")
        return cls(interaction=interaction, h_um=tuple(columns["h_um"]), force_nN=tuple(force),
                   source=str(path))


def _contact(h, h0, stiffness, blend):
    """Stiff linear repulsion below h0, joined with C1 continuity over ``blend`` (um):
    0 above h0, k (h0 - h)^2 / (2 w) within w below it, k (h0 - h - w/2) deeper."""
    x = h0 - np.asarray(h, float)
    return stiffness * np.where(x <= 0, 0.0, np.where(x < blend, x * x / (2 * blend), x - blend / 2))


def _bump(h, centre, halfwidth):
    u = (np.asarray(h, float) - centre) / halfwidth
    return np.where(np.abs(u) < 1.0, (1.0 - u ** 2) ** 2, 0.0)


def shape_target(interaction: str = "face-face", zero_force_um: float = 0.002,
                 attraction_nN: float = 34.0, attraction_um: float = 0.005,
                 barrier_nN: float = 15.5, barrier_um: float = 0.0165, range_um: float = 0.024,
                 contact_stiffness_nN_per_um: float = 30000.0, n_points: int = 481) -> PlateletTarget:
    """The Fig. 5b family. Defaults: what the default scene gives with jitter 0.8 (12-rotation
    mean of static scans: zero force at 0.0020 um, -33.8 nN at 0.0051 um, 15.5 nN at 0.0166 um,
    zero beyond 0.024 um).

    Contact: F = k (h0 - h) below the zero-force separation h0 (joined smoothly over 0.1 h0);
    the attraction is a bump of
    depth ``attraction_nN`` centred at ``attraction_um`` starting at h0; the barrier a bump of
    height ``barrier_nN`` centred at ``barrier_um`` ending at ``range_um``.
    """
    for name, value in (("zero_force_um", zero_force_um), ("attraction_nN", attraction_nN),
                        ("barrier_nN", barrier_nN), ("contact_stiffness_nN_per_um",
                                                     contact_stiffness_nN_per_um)):
        require_positive(name, value)
    well_half = attraction_um - zero_force_um
    barrier_half = range_um - barrier_um
    separate = attraction_um + well_half <= barrier_um - barrier_half + 1e-12
    if not (well_half > 0 and barrier_half > 0 and separate):
        raise ParameterError("attraction_um", attraction_um,
                             "zero_force_um < attraction_um, the attraction ending before the "
                             "barrier begins, barrier_um < range_um")
    h = np.linspace(min(0.0, zero_force_um) - 0.25 * zero_force_um, range_um, n_points)
    f = (_contact(h, zero_force_um, contact_stiffness_nN_per_um, 0.1 * zero_force_um)
         - attraction_nN * _bump(h, attraction_um, well_half)
         + barrier_nN * _bump(h, barrier_um, barrier_half))
    f[-1] = 0.0
    return PlateletTarget(interaction, tuple(h), tuple(f), source=(
        f"shape: zero force at {zero_force_um:g} um, attraction {attraction_nN:g} nN at "
        f"{attraction_um:g} um, barrier {barrier_nN:g} nN at {barrier_um:g} um, range {range_um:g} um"))


def dlvo_pressure(h_um, hamaker_J: float, debye_length_um: float, potentials_mV: tuple,
                  thickness_um: float, temperature_K: float = 298.15,
                  relative_permittivity: float = 78.5):
    """DLVO pressure (nN/um^2, + repulsive) between two plates at separations h (um);
    see the module docstring for the formulas and their validity."""
    h = np.asarray(h_um, float) * 1e-6
    t = thickness_um * 1e-6
    kT = BOLTZMANN_J_PER_K * temperature_K
    kappa = 1.0 / (debye_length_um * 1e-6)
    eps = relative_permittivity * VACUUM_PERMITTIVITY_F_PER_M
    n0 = eps * kT * kappa ** 2 / (2 * ELEMENTARY_CHARGE_C ** 2)
    gamma = [math.tanh(ELEMENTARY_CHARGE_C * psi * 1e-3 / (4 * kT)) for psi in potentials_mV]
    edl = 64.0 * n0 * kT * gamma[0] * gamma[1] * np.exp(-kappa * h)
    vdw = -(hamaker_J / (6 * math.pi)) * (1 / h ** 3 - 2 / (h + t) ** 3 + 1 / (h + 2 * t) ** 3)
    return (edl + vdw) / PA_PER_NN_PER_UM2


def grahame_potential_mV(charge_C_per_m2: float, debye_length_um: float,
                         temperature_K: float = 298.15, relative_permittivity: float = 78.5) -> float:
    """Surface potential (mV) of a surface charge density (C/m^2) by the Grahame equation."""
    kT = BOLTZMANN_J_PER_K * temperature_K
    eps = relative_permittivity * VACUUM_PERMITTIVITY_F_PER_M
    kappa = 1.0 / (debye_length_um * 1e-6)
    n0 = eps * kT * kappa ** 2 / (2 * ELEMENTARY_CHARGE_C ** 2)
    return 1e3 * (2 * kT / ELEMENTARY_CHARGE_C) * math.asinh(charge_C_per_m2 / math.sqrt(8 * n0 * eps * kT))


#: surface potential (mV) of each plate unless a DLVO target names it
DEFAULT_SURFACE_POTENTIAL_MV = -40.0


def dlvo_target(interaction: str, area_um2: float, hamaker_J: float = 2.2e-20,
                debye_length_um: float = 0.004,
                potentials_mV: tuple = (DEFAULT_SURFACE_POTENTIAL_MV, DEFAULT_SURFACE_POTENTIAL_MV),
                thickness_um: float = 0.04, contact_um: float = 0.0015,
                contact_stiffness_nN_per_um: float = 30000.0, temperature_K: float = 298.15,
                n_points: int = 601) -> PlateletTarget:
    """DLVO force (nN) for an interaction area (um^2), with a hydration contact below
    ``contact_um`` and the tail tapered to zero; see the module docstring."""
    for name, value in (("area_um2", area_um2), ("hamaker_J", hamaker_J),
                        ("debye_length_um", debye_length_um), ("contact_um", contact_um)):
        require_positive(name, value)
    far = np.geomspace(contact_um, contact_um + 40 * debye_length_um, 4000)
    p = dlvo_pressure(far, hamaker_J, debye_length_um, potentials_mV, thickness_um, temperature_K)
    significant = np.abs(p) > 1e-3 * np.abs(p).max()
    range_um = float(far[np.flatnonzero(significant)[-1]]) if significant.any() else far[-1]
    h = np.linspace(contact_um - 0.5 * contact_um, range_um, n_points)
    inside = np.maximum(h, contact_um)
    f = area_um2 * dlvo_pressure(inside, hamaker_J, debye_length_um, potentials_mV, thickness_um,
                                 temperature_K)
    f = f + _contact(h, contact_um, contact_stiffness_nN_per_um, 0.2 * contact_um)
    taper = np.clip((range_um - h) / (0.2 * (range_um - contact_um)), 0.0, 1.0)
    f = f * taper ** 2 * (3 - 2 * taper)  # smoothstep to zero over the last 20 % of the range
    f[-1] = 0.0
    return PlateletTarget(interaction, tuple(h), tuple(f), source=(
        f"DLVO: Hamaker {hamaker_J:g} J, Debye length {debye_length_um:g} um, surface potentials "
        f"{potentials_mV[0]:g}/{potentials_mV[1]:g} mV, plates {thickness_um:g} um thick, area "
        f"{area_um2:.4g} um^2, hydration contact at {contact_um:g} um"))


def target_from_option(text: str, interaction: str, params: dict, area_um2: float,
                       thickness_um: float) -> PlateletTarget:
    """The target named by ``--target``: ``shape`` (the Fig. 5b family), ``dlvo`` or a CSV
    file; ``params`` are its parameters (``potential_mV`` sets both plates' potential,
    ``potential_1_mV``/``potential_2_mV`` one each). A CSV target takes no parameters."""
    params = dict(params)
    if text == "shape":
        return shape_target(interaction, **params)
    if text == "dlvo":
        if "potential_mV" in params:
            params["potentials_mV"] = (params.pop("potential_mV"),) * 2
        if "potential_1_mV" in params or "potential_2_mV" in params:
            params["potentials_mV"] = (params.pop("potential_1_mV", DEFAULT_SURFACE_POTENTIAL_MV),
                                       params.pop("potential_2_mV", DEFAULT_SURFACE_POTENTIAL_MV))
        return dlvo_target(interaction, area_um2, thickness_um=thickness_um, **params)
    from pathlib import Path

    if not Path(text).is_file():
        raise ParameterError("--target", text, "shape, dlvo or an existing CSV file")
    if params:
        raise ParameterError("--target-param", ", ".join(sorted(params)),
                             "none for a CSV target (its curve is the file's)")
    return PlateletTarget.from_csv(text, interaction, area_um2)
