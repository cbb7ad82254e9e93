"""Simple shear of a periodic assembly: the box tilts in xz (x displacement grows with z).

``fix deform xz erate`` at a constant engineering shear rate, ``remap x``, no flip; at
constant volume, or with the z edge servoed to a normal stress (``fix deform/pressure``, on the
virial stress with rigid bodies). Shear strain gamma = xz / lz; shear stress tau = -P_xz (kPa).
The tilt must stay within half the x edge (LAMMPS's limit without flips): checked before the
run.

The shear rate is given (``shear_rate_per_us``), or, with ``shear_rate_per_us=None`` at a
normal stress, planned from the same inertial-number bound as the oedometer's stages:
rate = ``inertial_max`` x sqrt(sigma_n / rho_s) / d (d the mean platelet diameter, rho_s the
platelets' mass over their solid volume). ``start_stage`` k starts from the end state of
stage k of a periodic oedometer run (``raw/stage<k>.data``), e.g. its peak stress. The
analysis gives the stress ratio tau / sigma_n (sigma_n = P_zz, the normal stress on the
shearing plane) and the friction angles phi'_peak = atan(max tau / sigma_n) and phi'_cs (the
mean ratio over the last quarter of the strain): :mod:`clayflow.analysis.assembly`.
Rates 1/us, stresses kPa, gain 1/(kPa us), density pg/um^3.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from clayflow.errors import ParameterError, require_positive
from clayflow.protocols.assembly.base import DEFORM_EVERY, AssemblyProtocol, stage_source
from clayflow.protocols.assembly.oedometer import INERTIAL_NUMBER_MAX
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
    shear_rate_per_us: float | None = 0.1  # None: planned from inertial_max (normal stress)
    normal_stress_kPa: float = 1.0
    gain_per_kPa_us: float = 1.0
    max_rate_per_us: float = 0.05
    # plans the rate when shear_rate_per_us is None: the oedometer stages' bound
    inertial_max: float = INERTIAL_NUMBER_MAX
    start_stage: int | None = None  # start from this stage's end state of the source oedometer

    kind = "assembly-shear"
    boundaries = ("periodic",)
    prepare = "triclinic"
    finish = "deform"

    @functools.cached_property
    def start(self):
        """The source's final state, or with ``start_stage`` k the end state of stage k of
        the source oedometer run (``raw/stage<k>.data``)."""
        if self.start_stage is None:
            return AssemblyProtocol.start.func(self)
        return stage_source(self.source, self.start_stage)

    @property
    def rate_per_us(self) -> float:
        """The engineering shear rate (1/us): given, or planned from ``inertial_max``."""
        if self.shear_rate_per_us is not None:
            return self.shear_rate_per_us
        return self.rate_at_inertial_number(self.inertial_max, self.normal_stress_kPa)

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
        return f"simple shear (xz) at {self.rate_per_us:.4g} /us, {at}"

    @property
    def final_shear_strain(self) -> float:
        return self.rate_per_us * self.n_steps * self.plan.timestep_us

    def check_parameters(self) -> None:
        if self.control not in CONTROLS:
            raise ParameterError("control", self.control, "volume or normal-stress")
        if self.shear_rate_per_us is None:
            if self.control != "normal-stress":
                raise ParameterError("shear_rate_per_us", None, "a rate (1/us) at constant "
                                     "volume: a planned rate needs a normal stress")
            require_positive("inertial_max", self.inertial_max)
        else:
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
        speeds = {"tilting corners": 2.0 * self.rate_per_us * lz}
        if self.control == "normal-stress":
            speeds["z faces at the servo's cap"] = self.max_rate_per_us * lz
        return speeds

    @functools.cached_property
    def plan(self):
        """The assembly plan, with the shear rate and its inertial number among its reasons."""
        from dataclasses import replace

        plan = AssemblyProtocol.plan.func(self)
        if self.control != "normal-stress":
            return plan
        rate = self.rate_per_us
        how = ("given" if self.shear_rate_per_us is not None else
               f"planned for an inertial number of {self.inertial_max:g}")
        why = (f"{rate:.4g} /us ({how}): I = rate x d sqrt(rho_s / sigma_n) = "
               f"{self.inertial_number(rate, self.normal_stress_kPa):.3g} at "
               f"{self.normal_stress_kPa:g} kPa")
        return replace(plan, reasons={**plan.reasons, "shear_rate": why})

    def record(self):
        extra = TARGET_RECORD if self.control == "normal-stress" else []
        return super().record() + SAMPLE_SHEAR_RECORD + extra

    def deck_values(self) -> dict:
        return {"shear_rate_per_us": float(self.rate_per_us),
                "normal_stress_kPa": float(self.normal_stress_kPa),
                "gain": float(self.gain_per_kPa_us), "max_rate_per_us": float(self.max_rate_per_us),
                # fix deform/pressure moves the box by dt x its rate once every DEFORM_EVERY steps
                "lammps_gain": float(DEFORM_EVERY * self.gain_per_kPa_us),
                "lammps_max_rate": float(DEFORM_EVERY * self.max_rate_per_us)}
