"""Simple shear of a periodic assembly: the box tilts in xz (x displacement grows with z).

``fix deform xz erate`` at a constant engineering shear rate, ``remap x``, no flip; at
constant volume, or with the z edge servoed to a normal stress (``fix deform/pressure``, on the
virial stress with rigid bodies). Shear strain gamma = xz / lz; shear stress tau = -P_xz (kPa).
The tilt must stay within half the x edge (LAMMPS's limit without flips): checked before the
run. Rates 1/us, stresses kPa, gain 1/(kPa us).
"""

from __future__ import annotations

from dataclasses import dataclass

from clayflow.errors import ParameterError, require_positive
from clayflow.protocols.assembly.base import AssemblyProtocol
from clayflow.protocols.assembly.records import SAMPLE_SHEAR_RECORD, TARGET_RECORD

CONTROLS = ("volume", "normal-stress")


@dataclass(frozen=True)
class SampleShear(AssemblyProtocol):
    """Shear a periodic assembly (rates 1/us, stresses kPa).

    Loop order of ``run``: check (the tilt limit); write the deck; run it, resuming from the
    newest checkpoint of an unfinished run; analyse (tau against gamma, fabric, contacts).
    """

    n_steps: int = 10000
    control: str = "volume"
    shear_rate_per_us: float = 0.1
    normal_stress_kPa: float = 1.0
    gain_per_kPa_us: float = 1.0
    max_rate_per_us: float = 0.05

    kind = "assembly-shear"
    boundaries = ("periodic",)
    prepare = "triclinic"
    finish = "deform"

    @property
    def load(self) -> str:
        return "shear_volume" if self.control == "volume" else "shear_normal_stress"

    @property
    def resume_run_options(self) -> str:
        return " upto start 0" if self.control == "volume" else " upto"

    @property
    def title(self) -> str:
        at = "constant volume" if self.control == "volume" else \
            f"constant normal stress {self.normal_stress_kPa:g} kPa"
        return f"simple shear (xz) at {self.shear_rate_per_us:g} /us, {at}"

    @property
    def final_shear_strain(self) -> float:
        return self.shear_rate_per_us * self.n_steps * self.plan.timestep_us

    def check_parameters(self) -> None:
        if self.control not in CONTROLS:
            raise ParameterError("control", self.control, "volume or normal-stress")
        require_positive("shear_rate_per_us", self.shear_rate_per_us)
        require_positive("gain_per_kPa_us", self.gain_per_kPa_us)
        require_positive("max_rate_per_us", self.max_rate_per_us)
        if self.control == "normal-stress":
            require_positive("normal_stress_kPa", self.normal_stress_kPa)
        lx, _, lz = self.start.summary["box_um"]
        if self.final_shear_strain * lz >= 0.5 * lx:
            raise ParameterError("n_steps", self.n_steps,
                                 f"a run whose final shear strain ({self.final_shear_strain:.3g}) "
                                 f"keeps the tilt below half the x edge (gamma < {0.5 * lx / lz:.3g})")

    def drive_speeds(self) -> dict:
        """The top box corners at rate x lz, the spheres there as fast, and with the normal
        stress servo the z faces at its rate cap (um/us)."""
        lz = self.start.summary["box_um"][2]
        speeds = {"tilting corners": 2.0 * self.shear_rate_per_us * lz}
        if self.control == "normal-stress":
            speeds["z faces at the servo's cap"] = self.max_rate_per_us * lz
        return speeds

    def record(self):
        extra = TARGET_RECORD if self.control == "normal-stress" else []
        return super().record() + SAMPLE_SHEAR_RECORD + extra

    def deck_values(self) -> dict:
        return {"shear_rate_per_us": float(self.shear_rate_per_us),
                "normal_stress_kPa": float(self.normal_stress_kPa),
                "gain": float(self.gain_per_kPa_us), "max_rate_per_us": float(self.max_rate_per_us)}
