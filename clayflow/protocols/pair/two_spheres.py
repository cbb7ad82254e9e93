"""Two spheres sliding past each other: what tangential law LAMMPS really applies.

Sphere 1 is held still; sphere 2 slides along y at a fixed centre distance r. For each r the
run records the normal force and the tangential resistance against the tangential
displacement, to compare with the paper's law F_s = min(k_t s, F_s0 + mu_s max(F_N, 0)).
This is how ``docs/tangential.md`` measures both backends (granular mapping, clayflow/table
plugin) against the law, in every region of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from clayflow.deck import pair_values, write_case_deck, write_loop_deck
from clayflow.errors import ParameterError
from clayflow.laws import TYPE_PAIRS, BarrierWellLaw, SphereLaw, TangentialLaw, pair_laws
from clayflow.protocols.backend import TangentialPairs, check_backend_name, plugin_file
from clayflow.protocols.base import ProtocolBase

DEFAULT_DISTANCES_UM = (0.040, 0.042, 0.0435, 0.046, 0.050, 0.060)
#: mass of each sphere (pg): irrelevant to the measured forces (sphere 2's motion is imposed)
SPHERE_MASS_PG = 1.0e-4
#: the default law checked: a stiff spring whose Coulomb limit is reached within the slide
CHECK_STIFFNESS_NN_PER_UM, CHECK_MU_S = 50.0, 0.3


@dataclass(frozen=True)
class TwoSphereCheck(TangentialPairs, ProtocolBase):
    """Parameters: the laws, centre distances r (um), slide travel (um) and steps.

    ``type_pair`` names which type pair the two spheres form (face-face: types 1 1,
    edge-face: 1 2, edge-edge: 2 2); ``edge_face_tangential``, ``edge_edge_tangential`` set
    those pairs' tangential laws (default: ``tangential``), so a run can show that each pair
    gets its own. ``tangential_backend`` as for the shear protocol.
    """

    law: SphereLaw = field(default_factory=BarrierWellLaw)
    tangential: TangentialLaw = field(default_factory=lambda: TangentialLaw(
        "coulomb", CHECK_STIFFNESS_NN_PER_UM, CHECK_MU_S))
    distances_um: tuple = DEFAULT_DISTANCES_UM
    travel_um: float = 0.002
    n_steps: int = 2000
    sample_every: int = 20
    timestep_us: float = 1.0e-4
    table_points: int = 4000
    tangential_backend: str = "auto"
    type_pair: str = "face-face"
    edge_face_tangential: TangentialLaw | None = None
    edge_edge_tangential: TangentialLaw | None = None

    kind = "two-spheres"
    structured_fields = ("law", "tangential", "edge_face_tangential", "edge_edge_tangential")

    def __post_init__(self):
        if not all(0 < d < self.law.cutoff_um for d in self.distances_um):
            raise ParameterError("distances_um", self.distances_um,
                                 f"centre distances in (0, {self.law.cutoff_um}) um")
        check_backend_name(self.tangential_backend)
        if self.type_pair not in TYPE_PAIRS:
            raise ParameterError("type_pair", self.type_pair, "one of " + ", ".join(TYPE_PAIRS))

    @property
    def laws(self) -> dict[str, SphereLaw]:
        """The same normal law on every type pair."""
        return pair_laws(self.law)

    @property
    def pair_law(self) -> TangentialLaw:
        """The tangential law acting between the two spheres."""
        return self.tangential_laws[self.type_pair]

    def case_tags(self) -> list[str]:
        return [f"r_{r:.4f}" for r in self.distances_um]

    def check(self) -> dict:
        return {"backend": self.backend.to_dict()}

    def to_dict(self) -> dict:
        return {**super().to_dict(), "law": self.law.to_dict(),
                "tangential": {pair: t.to_dict() for pair, t in self.tangential_laws.items()}}

    def resolved(self) -> dict:
        return {"backend": self.backend.to_dict()}

    def write_deck(self, deck_dir: Path) -> list[Path]:
        """One deck per distance, the loop deck."""
        deck_dir = Path(deck_dir)
        type_i, type_j = TYPE_PAIRS[self.type_pair]
        values = {**pair_values(pair_laws(self.law), self.tangential_laws, self.backend.backend,
                                deck_dir / "tables", 0.5 * min(self.distances_um),
                                self.table_points, masses={"all": SPHERE_MASS_PG},
                                plugin_file=plugin_file(self.backend, deck_dir)),
                  "timestep_us": self.timestep_us, "n_steps": self.n_steps,
                  "sample_every": self.sample_every, "type_i": type_i, "type_j": type_j,
                  "velocity_um_per_us": self.travel_um / (self.n_steps * self.timestep_us),
                  # a box around both spheres, the whole slide and the law's range
                  "box_um": 2 * self.law.cutoff_um + self.travel_um}
        paths = [write_case_deck(deck_dir, "two_spheres.lmp", tag, {**values, "distance_um": r})
                 for r, tag in zip(self.distances_um, self.case_tags())]
        write_loop_deck(deck_dir, self.kind, self.case_tags())
        return paths

    def compare_all(self, analysis) -> dict:
        """:meth:`compare` for every distance of a :class:`~clayflow.analysis.two_spheres.
        TwoSphereAnalysis` of this check's run, by case tag."""
        return {tag: self.compare(r, analysis.records[tag])
                for r, tag in zip(self.distances_um, self.case_tags()) if tag in analysis.records}

    def compare(self, r: float, data: dict) -> dict:
        """Measured curve against the paper's law along the slide (forces nN, lengths um).

        Sphere 2 slides by y at x = r0, so the centre line turns and the distance grows
        (r = sqrt(r0^2 + y^2)): the tangential displacement the spring accumulates is the path
        length across the centre line, s = r0 asinh(y / r0), and the paper's normal force and
        limit are taken at the actual distance of each sample. The limit only falls along
        these slides, so F_s = min(k_t s, limit) is the law's exact response.
        """
        law = self.pair_law
        y = data["tangential_displacement_um"]
        s = r * np.arcsinh(y / r)
        normal = self.law.force(data["distance_um"])
        limit = law.paper_limit(normal)
        paper = np.minimum(law.stiffness_nN_per_um * s, limit) if law.active else np.zeros_like(s)
        measured = data["tangential_force_nN"]
        scale = max(np.abs(paper).max(), np.abs(measured).max(), 1e-12)
        return {"distance_um": r, "backend": self.backend.backend,
                "paper_normal_force_nN": float(normal[-1]),
                "measured_normal_force_nN": float(data["normal_force_nN"][-1]),
                "normal_deviation_nN": float(np.abs(data["normal_force_nN"] - normal).max()),
                "paper_limit_nN": float(limit[-1]) if math.isfinite(limit[-1]) else None,
                "paper_final_tangential_nN": float(paper[-1]),
                "measured_final_tangential_nN": float(measured[-1]),
                "max_deviation_nN": float(np.abs(measured - paper).max()),
                "relative_deviation": float(np.abs(measured - paper).max() / scale),
                "out_of_plane_nN": float(np.abs(data["out_of_plane_force_nN"]).max()),
                "curve": {"tangential_displacement_um": y.tolist(),
                          "tangential_force_nN": measured.tolist(), "paper_nN": paper.tolist()}}
