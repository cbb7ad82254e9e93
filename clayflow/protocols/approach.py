"""Face-to-face approach of two parallel platelets (paper Fig. 4a, 5).

The large platelet is fixed; the small one lies parallel to it, starts beyond the law's
range and is driven along the normal x, by a fixed velocity (strain control) or by a load
ramp (load control). It stays parallel: free to translate in y and z and to twist about x,
nothing else, with a drag on its free motion so the approach is quasi-static. The approach
is repeated at a list of rotations of the small platelet about the normal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path


from ..deck import pair_values, write_case_deck, write_loop_deck
from ..errors import ParameterError, require_positive
from ..geometry import PlateletSpec, build_platelet
from ..laws import BarrierWellLaw, SphereLaw, TangentialLaw, check_pair_laws
from ..runfolder import rotation_tag
from ..scenes import FaceFaceScene
from .base import TwoPlatelets
from .runner import RunResult, run_protocol

PAPER_ROTATIONS_DEG = tuple(15.0 * k for k in range(12))
CONTROLS = ("strain", "load")


@dataclass(frozen=True)
class ApproachProtocol(TwoPlatelets):
    """Parameters of the approach protocol (lengths um, time us, forces nN).

    Loop order of ``run``: check everything; write every rotation's deck first (so ``deck/`` is complete and
    standalone even if a run fails), then for each rotation not yet done: run it in-process
    in chunks, streaming LAMMPS's own ``forces.dat`` and dump; then analyse all rotations
    from the raw files into ``curves.csv``, ``summary.json``, figures and ``report.md``.
    """

    big: PlateletSpec = field(default_factory=lambda: PlateletSpec(diameter_um=2.0, seed=1))
    small: PlateletSpec = field(default_factory=lambda: PlateletSpec(diameter_um=1.0, seed=2))
    law: SphereLaw = field(default_factory=BarrierWellLaw)
    edge_face_law: SphereLaw | None = None  # None: same as law
    edge_edge_law: SphereLaw | None = None
    rotations_deg: tuple = PAPER_ROTATIONS_DEG
    control: str = "strain"
    start_separation_um: float | None = None  # None: just beyond the law's range
    end_separation_um: float = 0.0  # strain control: where the drive stops
    load_start_nN: float = -5.0  # load control: compressive load ramp, positive pushes in
    load_end_nN: float = 40.0
    n_steps: int = 20000
    timestep_us: float = 1.0e-4
    damping_time_us: float = 0.01
    sample_every: int = 100
    dump_every: int = 400
    table_points: int = 4000
    table_r_min_um: float | None = None  # None: half the sphere diameter
    skin_um: float = 0.005
    seed: int = 12345

    kind = "approach"

    def __post_init__(self):
        if self.control not in CONTROLS:
            raise ParameterError("control", self.control, "'strain' or 'load'")
        if not self.rotations_deg or not all(math.isfinite(float(a)) for a in self.rotations_deg):
            raise ParameterError("rotations_deg", self.rotations_deg, "a non-empty list of finite angles")
        if len({rotation_tag(float(a)) for a in self.rotations_deg}) != len(self.rotations_deg):
            raise ParameterError("rotations_deg", self.rotations_deg, "distinct angles (0.1 deg apart)")
        for name in ("n_steps", "sample_every", "dump_every"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value > 0):
                raise ParameterError(name, value, "an integer > 0")
        for name in ("timestep_us", "damping_time_us", "skin_um"):
            require_positive(name, getattr(self, name))
        self.check_same_thickness()
        reach = self.max_cutoff_um - self.thickness_um
        if self.start_separation_um is not None and self.start_separation_um < reach:
            raise ParameterError("start_separation_um", self.start_separation_um,
                                 f">= {reach:.6g} um (the law's cutoff minus the thickness), so the "
                                 "platelets start out of range")
        if self.control == "strain":
            if not self.end_separation_um < self.start_separation:
                raise ParameterError("end_separation_um", self.end_separation_um,
                                     f"< start separation {self.start_separation:.6g} um")
            if self.end_separation_um < -0.5 * self.thickness_um:
                raise ParameterError("end_separation_um", self.end_separation_um,
                                     f">= -thickness/2 ({-0.5 * self.thickness_um} um)")
        elif not self.load_end_nN >= self.load_start_nN:
            raise ParameterError("load_end_nN", self.load_end_nN,
                                 f">= load_start_nN ({self.load_start_nN} nN)")

    # ---------------------------------------------------------------- derived values
    @property
    def start_separation(self) -> float:
        """Start separation h (um): given, or 2 nm beyond the law's range."""
        if self.start_separation_um is not None:
            return self.start_separation_um
        return self.max_cutoff_um - self.thickness_um + 0.002

    @property
    def normal_velocity_um_per_us(self) -> float:
        """Strain control: drive velocity along x (negative: towards the fixed platelet)."""
        travel = self.start_separation - self.end_separation_um
        return -travel / (self.n_steps * self.timestep_us)

    @property
    def closest_centre_distance_um(self) -> float | None:
        """Closest sphere-centre distance the drive can impose (strain control), um."""
        if self.control == "strain":
            return self.end_separation_um + self.thickness_um
        return None

    @property
    def table_r_min(self) -> float:
        return self.table_r_min_um if self.table_r_min_um is not None else 0.5 * self.thickness_um

    # ---------------------------------------------------------------- checks
    def check(self) -> dict:
        """Every check that can be made before LAMMPS starts; returns what it measured."""
        return check_pair_laws(self.laws, TangentialLaw(), self.table_r_min, self.table_points,
                               self.closest_centre_distance_um,
                               build_platelet(self.small).sphere_mass_pg, self.timestep_us)

    def case_tags(self) -> list[str]:
        return [rotation_tag(float(a)) for a in self.rotations_deg]

    def with_(self, **changes) -> "ApproachProtocol":
        return replace(self, **changes)

    # ---------------------------------------------------------------- deck
    def write_deck(self, deck_dir: Path) -> list[Path]:
        """Write the standalone deck: data files, tables, one deck per rotation, the loop."""
        deck_dir = Path(deck_dir)
        big = build_platelet(self.big)
        values = {
            **pair_values(self.laws, TangentialLaw(), deck_dir / "tables", self.table_r_min,
                          self.table_points),
            "control": self.control, "skin_um": self.skin_um,
            "thickness_um": self.thickness_um,
            "timestep_us": self.timestep_us, "damping_time_us": self.damping_time_us,
            "seed": self.seed, "sample_every": self.sample_every, "dump_every": self.dump_every,
            "thermo_every": max(self.n_steps // 10, 1), "n_steps": self.n_steps,
            "normal_velocity_um_per_us": self.normal_velocity_um_per_us,
            "load_start_nN": float(self.load_start_nN), "load_end_nN": float(self.load_end_nN),
        }
        paths = []
        for angle, tag in zip(self.rotations_deg, self.case_tags()):
            small = build_platelet(replace(self.small,
                                           rotation_deg=self.small.rotation_deg + float(angle)))
            FaceFaceScene(big=big, small=small, separation_um=self.start_separation).write(
                deck_dir / "data" / f"{tag}.data", title=f"clayflow {tag}")
            paths.append(write_case_deck(
                deck_dir, "approach_rotation.lmp", tag,
                {**values, "data_name": tag, "rotation_deg": float(angle),
                 "small_spheres": small.n_spheres,
                 "small_y0_um": float(small.uv[:, 0].mean()),
                 "small_z0_um": float(small.uv[:, 1].mean())}))
        write_loop_deck(deck_dir, self.kind, self.case_tags())
        return paths

    # ---------------------------------------------------------------- run
    def run(self, run_dir, overwrite: bool = False, progress=None, chunk_steps: int = 2000,
            analyse: bool = True, figures: bool = True) -> RunResult:
        """Check, write the deck, run each rotation in-process, then analyse (class docstring).

        ``progress`` is a callable taking one line of text (default: print to stderr).
        Rotations already complete in this folder (same statepoint) are not rerun.
        """
        return run_protocol(self, run_dir, overwrite, progress, chunk_steps, analyse, figures)
