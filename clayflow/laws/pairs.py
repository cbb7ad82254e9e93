"""Laws per sphere-type pair (face-face, edge-face, edge-edge) and the checks made on them."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError
from .normal import SphereLaw
from .tables import check_table, tabulate
from .tangential import TangentialLaw, WithoutContactSpring

#: LAMMPS atom-type pairs and the name of the law that acts between them (1 = face, 2 = edge)
TYPE_PAIRS = {"face-face": (1, 1), "edge-face": (1, 2), "edge-edge": (2, 2)}

#: accepted dt * omega for the stiffest sphere pair (velocity Verlet is stable below 2; this
#: keeps the oscillation resolved by about 20 steps a period)
TIMESTEP_STABILITY_LIMIT = 0.3


def pair_laws(law: SphereLaw, edge_face_law: SphereLaw | None = None,
              edge_edge_law: SphereLaw | None = None) -> dict[str, SphereLaw]:
    """The law of each sphere-type pair: face-face, edge-face, edge-edge (None: the first)."""
    return {"face-face": law, "edge-face": edge_face_law or law, "edge-edge": edge_edge_law or law}


def table_laws(laws: dict[str, SphereLaw], tangential: TangentialLaw) -> dict[str, SphereLaw]:
    """What the pair tables carry: the laws, or, with a tangential law on granular, each law
    minus its linear contact spring (granular's hooke force carries the spring)."""
    if not tangential.active:
        return dict(laws)
    return {pair: WithoutContactSpring(law) for pair, law in laws.items()}


def check_pair_laws(laws: dict[str, SphereLaw], tangential: TangentialLaw, r_min_um: float,
                    n_points: int, closest_r_um: float | None, sphere_mass_pg: float,
                    timestep_us: float) -> dict:
    """Table checks for every table LAMMPS will read, then the timestep against the stiffest
    sphere pair.

    A sphere pair is the stiffest oscillator: dt * sqrt(k / m) must stay below
    ``TIMESTEP_STABILITY_LIMIT``, with k the largest |dF/dr| of the full laws plus the
    tangential stiffness (nN/um), m in pg.
    """
    carried = table_laws(laws, tangential)
    checks = {pair: check_table(carried[pair], tabulate(carried[pair], r_min_um, n_points),
                                closest_r_um).to_dict() for pair in carried}
    k_t = tangential.stiffness_nN_per_um if tangential.active else 0.0
    stiffness = k_t + max(max_stiffness(law, r_min_um, n_points) for law in laws.values())
    omega = math.sqrt(stiffness / sphere_mass_pg)
    if timestep_us * omega > TIMESTEP_STABILITY_LIMIT:
        raise ParameterError("timestep_us", timestep_us,
                             f"<= {TIMESTEP_STABILITY_LIMIT / omega:.3g} us for the sphere "
                             f"stiffness ({stiffness:.3g} nN/um) and sphere mass "
                             f"({sphere_mass_pg:.3g} pg)")
    return {"tables": checks, "stiffness_nN_per_um": stiffness,
            "timestep_stability": timestep_us * omega}


def max_stiffness(law: SphereLaw, r_min_um: float, n_points: int) -> float:
    """Largest |dF/dr| (nN/um) of a law on its table grid."""
    table = tabulate(law, r_min_um, n_points)
    return float(np.abs(np.diff(table.force_nN) / np.diff(table.r_um)).max())
