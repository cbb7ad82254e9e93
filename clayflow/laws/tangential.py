"""Sphere tangential laws (paper Fig. 8a) and what ``pair_style granular`` can express of them.

Stiffness in nN/um, forces in nN. Two backends run them on LAMMPS (docs/tangential.md): the
clayflow/table plugin, which is the paper's law over the whole interaction range, and the
granular mapping (table + ``pair_style granular``), which acts only in contact and has no
offset. :func:`granular_fit` says, per type pair, whether and how exactly granular expresses
a law.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from clayflow.errors import LawError, ParameterError, require_non_negative, require_positive
from clayflow.laws.normal import BarrierWellLaw, LinearSpringLaw, SphereLaw

#: tangential stiffness (nN/um) used when none is given: "suitably high" for the default scene
#: (mobilises the strength within one sphere spacing of travel, docs/shear.md)
DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM = 20.0
TANGENTIAL_KINDS = ("none", "spring", "coulomb")
#: how a tensile contact limits a Coulomb law with an offset: ``offset`` (F_s0 + mu_s max(F_N,
#: 0): it keeps F_s0, the default) or ``lowers`` (max(F_s0 + mu_s F_N, 0): the paper's
#: F_S,0 + mu F_n read literally, tension lowers the limit). Without an offset they agree.
TENSION_CONVENTIONS = ("offset", "lowers")
#: the "unlimited" spring's Coulomb coefficient on granular: large, but not so large that
#: granular stops re-projecting the spring into the contact plane (docs/lammps-notes.md)
UNLIMITED_MU = 1.0e7


#: the sphere friction coefficient of the paper's Fig. 8a (giving mu_p = 0.20 there)
PAPER_MU_S = 0.18


@dataclass(frozen=True)
class TangentialLaw:
    """Sphere tangential law (paper Fig. 8a): a linear spring on the tangential displacement.

    s is the tangential displacement accumulated while the pair interacts (r < cutoff).
    kind ``none``: no tangential force; ``spring``: F_s = k_t * s, no limit; ``coulomb``:
    |F_s| = min(k_t * |s|, F_s0 + mu_s * max(F_N, 0)): zero limit for tensile F_N, or F_s0
    alone with an offset (``offset_nN`` = F_s0 >= 0, coulomb only). ``tension``: with
    ``lowers`` the limit is max(F_s0 + mu_s F_N, 0) instead, so tension lowers it (the paper's
    formula read literally; TENSION_CONVENTIONS). Stiffness in nN/um, forces in nN. Which backend runs it, and what granular misses: ``docs/tangential.md``.
    """

    kind: str = "none"
    stiffness_nN_per_um: float = 0.0
    mu_s: float = 0.0
    offset_nN: float = 0.0
    tension: str = "offset"

    def __post_init__(self):
        if self.kind not in TANGENTIAL_KINDS:
            raise ParameterError("tangential kind", self.kind, "one of " + ", ".join(TANGENTIAL_KINDS))
        if self.kind != "none":
            require_positive("tangential stiffness_nN_per_um", self.stiffness_nN_per_um)
        if self.kind == "coulomb":
            require_non_negative("mu_s", self.mu_s)
        require_non_negative("offset_nN", self.offset_nN)
        if self.offset_nN != 0.0 and self.kind != "coulomb":
            raise ParameterError("offset_nN", self.offset_nN,
                                 "0 unless kind is coulomb (F_s0 is part of the Coulomb limit)")
        if self.tension not in TENSION_CONVENTIONS:
            raise ParameterError("tension", self.tension, " or ".join(TENSION_CONVENTIONS))
        if self.tension != "offset" and self.kind != "coulomb":
            raise ParameterError("tension", self.tension, "offset unless kind is coulomb (it "
                                 "says how tension changes the Coulomb limit)")

    @property
    def active(self) -> bool:
        return self.kind != "none"

    @property
    def granular_mu(self) -> float:
        """The Coulomb coefficient handed to granular (UNLIMITED_MU for an unlimited spring)."""
        return UNLIMITED_MU if self.kind == "spring" else self.mu_s

    def paper_limit(self, normal_force_nN):
        """The paper's limit on |F_s| (nN) for a sphere normal force F_N (positive compressive):
        F_s0 + mu_s max(F_N, 0) for coulomb (max(F_s0 + mu_s F_N, 0) with tension ``lowers``),
        unlimited for spring, 0 for none.

        >>> float(TangentialLaw("coulomb", 20.0, 0.2, offset_nN=0.01).paper_limit(-0.5))
        0.01
        >>> float(TangentialLaw("coulomb", 20.0, 0.2, 0.01, "lowers").paper_limit(-0.02))
        0.006
        """
        f = np.asarray(normal_force_nN, float)
        if self.kind == "spring":
            return np.full_like(f, np.inf)
        if self.kind == "none":
            return np.zeros_like(f)
        if self.tension == "lowers":
            return np.clip(self.offset_nN + self.mu_s * f, 0.0, None)
        return self.offset_nN + self.mu_s * np.clip(f, 0.0, None)

    def to_dict(self) -> dict:
        return asdict(self)


def contact_spring(law: SphereLaw) -> tuple[float, float]:
    """(stiffness nN/um, contact distance um) of a law's linear contact spring.

    The granular mapping needs one: granular's normal force k*(r_c - r) then carries exactly
    the law's contact part, so its Coulomb limit sees the paper's F_N in contact.
    """
    if isinstance(law, BarrierWellLaw):
        return law.contact_stiffness, law.contact_distance_um
    if isinstance(law, LinearSpringLaw):
        return law.stiffness_nN_per_um, law.contact_distance_um
    raise LawError(f"the granular mapping of a tangential law needs a normal law with a linear "
                   f"contact spring (barrier-well or linear-spring), not {law.name}")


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


def granular_fit(law: SphereLaw, tangential: TangentialLaw) -> tuple[str | None, list[str]]:
    """How ``pair_style granular`` expresses one type pair: (why it cannot, what it misses).

    Granular acts only while r < r_c (the law's contact distance) and limits the spring by
    its own hooke force, so it is the paper's law exactly only for a Coulomb law with F_s0 = 0
    on a normal law that has a linear contact spring and no repulsion beyond r_c. It cannot
    express an offset F_s0 or a law without a linear contact branch (first item); it misses
    the friction of the repulsion beyond contact (the barrier) and, for the unlimited spring,
    the spring beyond contact and the exact re-projection (second item).
    """
    if not tangential.active:
        return None, []
    try:
        _, rc = contact_spring(law)
    except LawError:
        return f"the normal law {law.name} has no linear contact spring to split off", []
    if tangential.offset_nN > 0:
        return (f"F_s0 = {tangential.offset_nN:g} nN: granular's Coulomb limit has no cohesive "
                "offset"), []
    if tangential.kind == "spring":
        missed = [f"the spring beyond contact ({rc:.4g} to {law.cutoff_um:.4g} um)"] \
            if law.cutoff_um > rc else []
        return None, missed + [f"an exact unlimited spring (granular's is mu = {UNLIMITED_MU:g}: "
                               "the normal force is off by up to 1e-3 relative)"]
    r = np.linspace(rc, law.cutoff_um, 2001)[1:-1]
    f = law.force(r) if r.size else np.zeros(1)
    if f.max() <= 0:
        return None, []
    k = int(np.argmax(f))
    return None, [f"the friction of the repulsion beyond contact (F_N up to {f[k]:.3g} nN at "
                  f"r = {r[k]:.4g} um > r_c = {rc:.4g} um)"]
