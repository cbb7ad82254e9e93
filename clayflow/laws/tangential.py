"""Sphere tangential laws (paper Fig. 8a) and how they map onto ``pair_style granular``.

Stiffness in nN/um, forces in nN. See ``docs/tangential.md`` for the mapping and what it
cannot express.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import LawError, ParameterError, require_non_negative, require_positive
from .normal import BarrierWellLaw, LinearSpringLaw, SphereLaw

#: tangential stiffness (nN/um) used when none is given: "suitably high" for the default scene
#: (mobilises the strength within one sphere spacing of travel, docs/shear.md)
DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM = 20.0
TANGENTIAL_KINDS = ("none", "spring", "coulomb")
#: the "unlimited" spring's Coulomb coefficient: large, but not so large that granular stops
#: re-projecting the spring into the contact plane (docs/lammps-notes.md: 1e10 leaks)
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
        return law.contact_stiffness, law.contact_distance_um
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
