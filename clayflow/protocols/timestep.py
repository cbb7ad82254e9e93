"""Timesteps from the stiffest mode a scene can excite, with a stated safety factor.

Velocity Verlet integrates an oscillator of angular frequency omega stably only while
omega * dt < 2, so the critical timestep is 2 / omega. In a platelet scene the stiffest mode is
a driven platelet pressed face-on into the other: every sphere sits on a sheet of density n and
the mode's stiffness per sphere is the sheet stiffness 2 pi n (D F(D) - E(D)) (nN/um), its mass
per sphere the sphere's share m (pg); a single sphere pair (|dF/dr|) bounds it from below when
few pairs are in range. A tangential spring k_t makes a second, tangential mode (sliding and
twisting the platelet in its plane): k_t times the number of sheet spheres within the spring's
reach, n pi (reach^2 - D^2) per sphere (at least one): the contact distance on the granular
backend; on the plugin the cutoff, except for a Coulomb law without offset, whose springs can
only hold mu_s F_N where F_N > 0: there the reach is the end of the law's repulsive core. A
repulsive barrier further out holds springs limited to mu_s times the barrier's force (0.0012
nN on the default law): they saturate and slide instead of storing energy, so they do not
set the step (measured: mu_p and the strength at zero load agree to 1e-5 at 1.75 x the step
that counts them, benchmarks/results/shear_travel.md). A flat interface does not couple the
two modes, so the stiffest mode is the larger of them. Times in us.
"""

from __future__ import annotations

import math

import numpy as np

from clayflow.errors import ParameterError
from clayflow.laws import SphereLaw, contact_spring
from clayflow.laws.continuum import sheet_stiffness
from clayflow.laws.pairs import max_stiffness

#: dt = TIMESTEP_SAFETY * critical timestep (omega dt = 0.8: about 8 steps per period of the
#: stiffest mode; the error against 0.2 x is in benchmarks/results/tradeoff-*/, where runs
#: really fail in benchmarks/results/stability/)
TIMESTEP_SAFETY = 0.4
#: a timestep above this fraction of the critical one is refused before LAMMPS starts
TIMESTEP_REFUSED_ABOVE = 0.5


def critical_timestep_us(stiffness_nN_per_um: float, mass_pg: float) -> float:
    """2 / omega with omega = sqrt(k / m): the largest stable velocity Verlet step (us).

    >>> round(critical_timestep_us(1.0, 1.0), 6)
    2.0
    """
    return 2.0 / math.sqrt(stiffness_nN_per_um / mass_pg)


def stiffest_mode(laws: dict[str, SphereLaw], sheet_density_per_um2: float,
                  closest_distance_um: float, r_min_um: float, table_points: int,
                  tangential_stiffness_nN_per_um: float = 0.0,
                  tangential_reach_um: float = 0.0) -> dict:
    """Stiffness per sphere (nN/um) of the stiffest mode over the reachable centre distances
    (from ``closest_distance_um`` to the longest cutoff), and which bound set it.

    ``tangential_stiffness_nN_per_um``: the largest k_t of the type pairs; it acts on pairs
    closer than ``tangential_reach_um`` (module docstring).
    """
    cutoff = max(law.cutoff_um for law in laws.values())
    closest = max(closest_distance_um, r_min_um)
    d = np.linspace(closest, cutoff, 400)
    sheet = max(float(np.max(sheet_stiffness(law, d, sheet_density_per_um2))) for law in laws.values())
    pair = max(max_stiffness(law, r_min_um, table_points) for law in laws.values())
    pairs = max(1.0, math.pi * sheet_density_per_um2 * (tangential_reach_um ** 2 - closest ** 2))
    tangential = tangential_stiffness_nN_per_um * pairs
    bounds = {"sheet": sheet, "sphere pair": pair, "tangential": tangential}
    return {"stiffness_nN_per_um": max(bounds.values()), "sheet_stiffness_nN_per_um": sheet,
            "pair_stiffness_nN_per_um": pair,
            "tangential_stiffness_nN_per_um": tangential_stiffness_nN_per_um,
            "tangential_pairs_per_sphere": pairs, "tangential_reach_um": tangential_reach_um,
            "set_by": max(bounds, key=bounds.get)}


def choose_timestep(mode: dict, sphere_mass_pg: float, given_us: float | None,
                    refused_above: float = TIMESTEP_REFUSED_ABOVE) -> tuple[float, dict]:
    """(timestep us, the record of why): the given one (refused above ``refused_above`` x the
    critical one: a stability map raises it to find where runs really fail) or the safe one."""
    critical = critical_timestep_us(mode["stiffness_nN_per_um"], sphere_mass_pg)
    record = {**mode, "sphere_mass_pg": sphere_mass_pg, "critical_timestep_us": critical,
              "safety": TIMESTEP_SAFETY}
    if given_us is None:
        dt = TIMESTEP_SAFETY * critical
        record["reason"] = (f"{TIMESTEP_SAFETY:g} x the critical timestep 2/omega = "
                            f"{critical:.3g} us of the stiffest mode ({mode['set_by']}, "
                            f"{mode['stiffness_nN_per_um']:.3g} nN/um per {sphere_mass_pg:.3g} pg)")
        return dt, record
    if given_us > refused_above * critical:
        raise ParameterError("timestep_us", given_us,
                             f"<= {refused_above * critical:.3g} us ({refused_above:g} x "
                             f"the critical timestep {critical:.3g} us of the stiffest mode: "
                             f"{mode['stiffness_nN_per_um']:.3g} nN/um per sphere of "
                             f"{sphere_mass_pg:.3g} pg)")
    record["reason"] = f"given ({given_us / critical:.3g} x the critical timestep)"
    return given_us, record


def tangential_spring(laws: dict[str, SphereLaw], tangential: dict, backend: str,
                      closest_distance_um: float) -> tuple[float, float]:
    """(k_t nN/um, reach um) of the stiffest tangential spring among the type pairs: the
    granular backend's springs act in contact only (up to the law's contact distance), the
    plugin's on every pair within the cutoff, or within the repulsive core for a Coulomb law
    without offset (module docstring; the core is searched outward from
    ``closest_distance_um``); (0, 0) without a tangential law."""
    active = [p for p, t in tangential.items() if t.active]
    if not active:
        return 0.0, 0.0
    k_t = max(tangential[p].stiffness_nN_per_um for p in active)
    if backend == "granular":
        reach = max(contact_spring(laws[p])[1] for p in active)
    else:
        reach = max(_plugin_reach(laws[p], tangential[p], closest_distance_um) for p in active)
    return k_t, reach


def _plugin_reach(law: SphereLaw, tangential, closest_distance_um: float) -> float:
    """Where the plugin's spring for this pair can hold a force: the cutoff, or for a Coulomb
    law without offset the first distance beyond ``closest_distance_um`` where F_N <= 0 (um)."""
    if tangential.kind != "coulomb" or tangential.offset_nN > 0:
        return law.cutoff_um
    r = np.linspace(closest_distance_um, law.cutoff_um, 4001)
    tensile = np.flatnonzero(np.asarray(law.force(r)) <= 0.0)
    return float(r[tensile[0]]) if tensile.size else law.cutoff_um
