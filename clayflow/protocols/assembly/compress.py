"""Compression of an assembly: isotropic (periodic box) and one-dimensional (walled box).

Both are strain or stress controlled. Strain control is ``fix deform`` at a set rate; stress
control is ``fix deform/pressure``, a servo on the virial stress with rigid bodies (``compute
pressure NULL virial``, through ``fix_modify press``) whose box rate is k (P - P_target),
capped by ``max/rate``. A stress target rises in stages: ``stress_start_kPa`` x
``stress_ratio``^stage, one stage every ``stage_steps`` steps, up to ``stress_max_kPa``
(ratio 2: the oedometer's load-increment ratio of 1). The box changes every 2 steps, so that
checkpoints on odd steps hold every atom on its body.

- **isotropic**: a periodic sample; every edge at the true strain rate (``trate``), or the
  three edges coupled to the mean stress. ``remap x``: fix deform moves the platelets' centres
  affinely with the box (rigid/small's body centres included).
- **one-dimensional** (oedometric): a walled sample (``z-walls``: periodic in x, y, so zero
  lateral strain; ``walls``: side walls too, whose forces give the lateral stress directly).
  The floor is a wall fixed in the lab frame (the build's floor plane); the lid is the box's
  top face. fix deform changes an edge about the box centre, so the box reaches one
  lid-to-floor height H below the floor: its edge is 2 H, and the lid moves at the box's
  engineering rate of H while the floor stays (the drag, in the lab frame, is then in the
  floor's frame too). The lid first comes down to just above the sample (``lid_gap_um``), then
  the z edge shortens at the engineering rate (``erate``), or is servoed to the target P_zz of
  the sample; ``remap none``: the lid pushes the spheres. The curve, ``stop_stress_kPa``
  (``fix halt``) and the compression index use the lid stress (the applied vertical stress);
  the floor stress is recorded beside it, and the two differ only by the bed's inertia and
  drag (no body force here).

Rates 1/us (negative compresses), stresses kPa, gain 1/(kPa us), lengths um.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from clayflow.errors import ParameterError, require_positive
from clayflow.protocols.assembly.base import DEFORM_EVERY, AssemblyProtocol
from clayflow.protocols.assembly.records import LATERAL_WALL_RECORD, TARGET_RECORD, WALL_RECORD
from clayflow.protocols.assembly.settle import WALL_EPSILON_FJ_PER_UM2

CONTROLS = ("strain", "stress")


def _check_stress_stages(p) -> None:
    for name in ("stress_start_kPa", "stress_max_kPa", "gain_per_kPa_us", "max_rate_per_us"):
        require_positive(name, getattr(p, name))
    if not p.stress_ratio >= 1.0:
        raise ParameterError("stress_ratio", p.stress_ratio, ">= 1 (stages never unload)")
    if not (isinstance(p.stage_steps, int) and p.stage_steps > 0):
        raise ParameterError("stage_steps", p.stage_steps, "an integer > 0")
    if p.stress_max_kPa < p.stress_start_kPa:
        raise ParameterError("stress_max_kPa", p.stress_max_kPa,
                             f">= stress_start_kPa ({p.stress_start_kPa})")


def _stage_values(p) -> dict:
    """The stress stages' template values; fix deform/pressure moves the box by dt x its rate
    once every DEFORM_EVERY steps, so it is given DEFORM_EVERY x the gain and the cap."""
    return {"stress_start_kPa": float(p.stress_start_kPa), "stress_ratio": float(p.stress_ratio),
            "stress_max_kPa": float(p.stress_max_kPa), "stage_steps": p.stage_steps,
            "gain": float(p.gain_per_kPa_us), "max_rate_per_us": float(p.max_rate_per_us),
            "lammps_gain": float(DEFORM_EVERY * p.gain_per_kPa_us),
            "lammps_max_rate": float(DEFORM_EVERY * p.max_rate_per_us)}


@dataclass(frozen=True)
class IsotropicCompression(AssemblyProtocol):
    """Isotropic compression of a periodic assembly (rates 1/us, stresses kPa).

    Loop order of ``run``: check; write the deck; run it, resuming from the newest checkpoint
    of an unfinished run; analyse (compression curve, fabric, contacts by FF/EF/EE).
    """

    n_steps: int = 12000
    control: str = "strain"
    strain_rate_per_us: float = -0.2
    stress_start_kPa: float = 0.5
    stress_ratio: float = 2.0
    stress_max_kPa: float = 4.0
    stage_steps: int = 6000
    gain_per_kPa_us: float = 1.0
    max_rate_per_us: float = 0.1

    kind = "assembly-compress-iso"
    boundaries = ("periodic",)
    finish = "deform"

    @property
    def load(self) -> str:
        return f"iso_{self.control}"

    @property
    def resume_run_options(self) -> str:
        return " upto start 0" if self.control == "strain" else " upto"

    @property
    def title(self) -> str:
        if self.control == "strain":
            return f"isotropic compression at the true strain rate {self.strain_rate_per_us:g} /us"
        return (f"isotropic compression to {self.stress_start_kPa:g} kPa x {self.stress_ratio:g}"
                f"^stage (<= {self.stress_max_kPa:g} kPa), {self.stage_steps} steps per stage")

    def check_parameters(self) -> None:
        if self.control not in CONTROLS:
            raise ParameterError("control", self.control, "strain or stress")
        if self.control == "strain":
            if not self.strain_rate_per_us < 0:
                raise ParameterError("strain_rate_per_us", self.strain_rate_per_us,
                                     "a negative true strain rate (1/us): compression")
        else:
            _check_stress_stages(self)

    def drive_speeds(self) -> dict:
        """A corner of the box, and the spheres there, at sqrt(3)/2 |rate| L each (um/us)."""
        rate = abs(self.strain_rate_per_us) if self.control == "strain" else self.max_rate_per_us
        edge = max(h - lo for lo, h in zip(self.start.box_lo, self.start.box_hi))
        return {"box corners": math.sqrt(3.0) * rate * edge}

    def record(self):
        return super().record() + (TARGET_RECORD if self.control == "stress" else [])

    def deck_values(self) -> dict:
        return {"strain_rate_per_us": float(self.strain_rate_per_us), **_stage_values(self)}


class LidOnBed:
    """The lid of a walled stage (a ``lid_gap_um`` field, a ``start`` state): it starts just
    above the bed, over the fixed floor (um)."""

    @property
    def lid_start_um(self) -> float:
        """Where the lid starts: the top sphere surface of the start state + ``lid_gap_um``."""
        return self.start.top_z_um + 0.5 * self.start.summary["thickness_um"] + self.lid_gap_um

    @property
    def lid_height_um(self) -> float:
        """The lid-to-floor height H at the start (um)."""
        return self.lid_start_um - self.start.summary["floor_z_um"]


@dataclass(frozen=True)
class OedometricCompression(LidOnBed, AssemblyProtocol):
    """One-dimensional compression of a walled assembly between its floor and lid (rates 1/us,
    stresses kPa, lengths um, wall stiffness nN/um).

    Loop order of ``run``: check; write the deck (the lid start from the start state's top
    sphere); run it, resuming from the newest checkpoint of an unfinished run; analyse
    (void ratio against lid stress, lateral stress ratio, fabric, contacts by FF/EF/EE).
    """

    n_steps: int = 30000
    control: str = "strain"
    strain_rate_per_us: float = -0.02
    stop_stress_kPa: float | None = None
    stress_start_kPa: float = 1.0
    stress_ratio: float = 2.0
    stress_max_kPa: float = 16.0
    stage_steps: int = 6000
    gain_per_kPa_us: float = 1.0
    max_rate_per_us: float = 0.05
    lid_gap_um: float = 0.005
    wall_epsilon_fJ_per_um2: float = WALL_EPSILON_FJ_PER_UM2

    kind = "assembly-compress-1d"
    boundaries = ("z-walls", "walls")
    prepare = "lid"
    finish = "deform"

    @property
    def load(self) -> str:
        return f"oedo_{self.control}"

    @property
    def resume_run_options(self) -> str:
        return " upto start 0" if self.control == "strain" else " upto"

    @property
    def title(self) -> str:
        lateral = "side walls" if self.walls == "all" else "periodic sides"
        if self.control == "strain":
            stop = f", stopping at a lid stress of {self.stop_stress_kPa:g} kPa" \
                if self.stop_stress_kPa else ""
            return (f"1-D compression ({lateral}) at the engineering strain rate "
                    f"{self.strain_rate_per_us:g} /us{stop}")
        return (f"1-D compression ({lateral}) to P_zz = {self.stress_start_kPa:g} kPa x "
                f"{self.stress_ratio:g}^stage (<= {self.stress_max_kPa:g} kPa)")

    def check_parameters(self) -> None:
        if self.control not in CONTROLS:
            raise ParameterError("control", self.control, "strain or stress")
        require_positive("lid_gap_um", self.lid_gap_um)
        require_positive("wall_epsilon_fJ_per_um2", self.wall_epsilon_fJ_per_um2)
        if self.control == "strain":
            if not -1.0 < self.strain_rate_per_us * self.n_steps * self.plan.timestep_us < 0:
                raise ParameterError("strain_rate_per_us", self.strain_rate_per_us,
                                     "a negative engineering rate (1/us) with a total strain "
                                     "above -1 over n_steps")
            if self.stop_stress_kPa is not None:
                require_positive("stop_stress_kPa", self.stop_stress_kPa)
        else:
            _check_stress_stages(self)

    def drive_speeds(self) -> dict:
        """The z faces of the 2H box at |rate| H each, the spheres at the lid as fast (um/us)."""
        rate = abs(self.strain_rate_per_us) if self.control == "strain" else self.max_rate_per_us
        return {"box faces and lid": 2.0 * rate * self.lid_height_um}

    def record(self):
        lateral = LATERAL_WALL_RECORD if self.walls == "all" else []
        return super().record() + WALL_RECORD + lateral + TARGET_RECORD

    def deck_values(self) -> dict:
        return {"strain_rate_per_us": float(self.strain_rate_per_us), **_stage_values(self),
                "wall_epsilon_fJ_per_um2": self.wall_epsilon_fJ_per_um2, "lid_gap_um": self.lid_gap_um,
                "lid_start_um": self.lid_start_um, "lid_height_um": self.lid_height_um,
                "box_bottom_um": self.start.summary["floor_z_um"] - self.lid_height_um,
                "box_gain": 2.0 * float(self.gain_per_kPa_us),
                "lammps_box_gain": DEFORM_EVERY * 2.0 * float(self.gain_per_kPa_us),
                "halt": "stress" if self.control == "strain" and self.stop_stress_kPa else "none",
                "halt_stress_kPa": float(self.stop_stress_kPa or 0.0)}
