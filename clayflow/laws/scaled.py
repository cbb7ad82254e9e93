"""Laws derived from others: scaled in strength, or with wider features.

``ScaledLaw(law, c)`` is c F(r) (and c E(r)): what keeps the continuum platelet curve
2 pi n^2 D E(D) when the sphere density n changes by 1/sqrt(c). ``widened(law, w)`` stretches
a barrier-well law's well and barrier away from contact by w, with w times wider bumps of
1/w the height: every bump keeps its energy, so E(D) and the zero-force separation stay put
while the features get w times wider relative to the sphere spacing.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from clayflow.errors import ParameterError, require_positive
from clayflow.laws.normal import BarrierWellLaw, SphereLaw


@dataclass(frozen=True)
class ScaledLaw(SphereLaw):
    """``factor`` times another law (force nN and energy fJ; the cutoff is the base's)."""

    base: SphereLaw
    factor: float

    name = "scaled"

    def __post_init__(self):
        require_positive("factor", self.factor)

    @property
    def cutoff_um(self) -> float:
        return self.base.cutoff_um

    def force(self, r):
        return self.factor * self.base.force(r)

    def energy(self, r):
        return self.factor * self.base.energy(r)

    def to_dict(self) -> dict:
        return {"name": self.name, "factor": self.factor, "base": self.base.to_dict()}


def widened(law: SphereLaw, width_factor: float) -> SphereLaw:
    """A barrier-well law with features ``width_factor`` times wider (see module docstring);
    a scaled barrier-well law stays scaled by the same factor (the two commute)."""
    require_positive("law_width", width_factor)
    if isinstance(law, ScaledLaw):
        return ScaledLaw(widened(law.base, width_factor), law.factor)
    if not isinstance(law, BarrierWellLaw):
        raise ParameterError("law_width", width_factor,
                             f"only for barrier-well laws (this law is {law.name})")
    w, rc = width_factor, law.contact_distance_um
    return replace(law,
                   well_centre_um=rc + w * (law.well_centre_um - rc),
                   well_halfwidth_um=w * law.well_halfwidth_um, well_depth_nN=law.well_depth_nN / w,
                   barrier_centre_um=rc + w * (law.barrier_centre_um - rc),
                   barrier_halfwidth_um=w * law.barrier_halfwidth_um,
                   barrier_height_nN=law.barrier_height_nN / w)
