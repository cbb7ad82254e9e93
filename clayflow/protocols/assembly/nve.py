"""Free rigid-body dynamics of a periodic assembly: no drag, no walls, no body force.

What the checks need: with ``temperature_K`` > 0 the spheres get random velocities with zero
total momentum (``velocity create``), which rigid/small turns into body velocities and spins;
the record holds the total momentum (pg um/us) and energy (fJ) at full precision.
"""

from __future__ import annotations

from dataclasses import dataclass

from clayflow.errors import require_non_negative
from clayflow.protocols.assembly.base import AssemblyProtocol
from clayflow.protocols.assembly.records import MOMENTUM_RECORD


@dataclass(frozen=True)
class FreeDynamics(AssemblyProtocol):
    """NVE rigid-body dynamics (temperature K of the initial sphere velocities).

    Loop order of ``run``: check; write the deck; run it; analyse.
    """

    n_steps: int = 2000
    temperature_K: float = 0.0

    kind = "assembly-nve"
    drag = "none"
    density_scale_refused = ("free dynamics has no quasi-static loading to speed up: S x the "
                             "mass only slows its clock by sqrt(S) (and its kick's speeds)")
    boundaries = ("periodic",)

    @property
    def prepare(self) -> str:
        return "kick" if self.temperature_K > 0 else "none"

    @property
    def title(self) -> str:
        return f"free rigid-body dynamics (NVE), initial velocities at {self.temperature_K:g} K"

    def check_parameters(self) -> None:
        require_non_negative("temperature_K", self.temperature_K)

    @property
    def kick_temperature_K(self) -> float:
        return float(self.temperature_K)

    def record(self):
        return super().record() + MOMENTUM_RECORD

    def deck_values(self) -> dict:
        return {"temperature_K": float(self.temperature_K)}
