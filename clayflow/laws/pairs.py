"""Laws per sphere-type pair (face-face, edge-face, edge-edge) and the checks made on them."""

from __future__ import annotations

import numpy as np

from clayflow.laws.normal import SphereLaw
from clayflow.laws.tables import check_table, tabulate
from clayflow.laws.tangential import TangentialLaw, WithoutContactSpring

#: LAMMPS atom-type pairs and the name of the law that acts between them (1 = face, 2 = edge)
TYPE_PAIRS = {"face-face": (1, 1), "edge-face": (1, 2), "edge-edge": (2, 2)}


def pair_laws(law: SphereLaw, edge_face_law: SphereLaw | None = None,
              edge_edge_law: SphereLaw | None = None) -> dict[str, SphereLaw]:
    """The law of each sphere-type pair: face-face, edge-face, edge-edge (None: the first)."""
    return {"face-face": law, "edge-face": edge_face_law or law, "edge-edge": edge_edge_law or law}


def pair_tangential_laws(tangential: TangentialLaw, edge_face: TangentialLaw | None = None,
                         edge_edge: TangentialLaw | None = None) -> dict[str, TangentialLaw]:
    """The tangential law of each sphere-type pair (None: the face-face one)."""
    return {"face-face": tangential, "edge-face": edge_face or tangential,
            "edge-edge": edge_edge or tangential}


def table_laws(laws: dict[str, SphereLaw], tangential: dict[str, TangentialLaw],
               backend: str) -> dict[str, SphereLaw]:
    """What the pair tables carry: the laws, or, on the granular backend, each law with an
    active tangential law minus its linear contact spring (granular's hooke force carries it).
    """
    if backend != "granular":
        return dict(laws)
    return {pair: WithoutContactSpring(law) if tangential[pair].active else law
            for pair, law in laws.items()}


def check_pair_tables(laws: dict[str, SphereLaw], tangential: dict[str, TangentialLaw],
                      backend: str, r_min_um: float, n_points: int,
                      closest_r_um: float | None) -> dict:
    """:func:`check_table` on every table LAMMPS will read (see :func:`table_laws`)."""
    carried = table_laws(laws, tangential, backend)
    return {pair: check_table(carried[pair], tabulate(carried[pair], r_min_um, n_points),
                              closest_r_um).to_dict() for pair in carried}


def max_stiffness(law: SphereLaw, r_min_um: float, n_points: int) -> float:
    """Largest |dF/dr| (nN/um) of a law on its table grid."""
    table = tabulate(law, r_min_um, n_points)
    return float(np.abs(np.diff(table.force_nN) / np.diff(table.r_um)).max())
