"""What every assembly protocol shares: the start state, the laws, the plan and the deck.

An assembly protocol is one long LAMMPS run on many rigid platelets (``fix rigid/small
molecule``). It starts from ``source``: an :class:`~clayflow.scenes.assembly.AssemblySpec`
(built into ``deck/data/start.data``) or the run folder of an earlier assembly protocol (its
``raw/final.data``, or ``raw/final.restart`` where that run had tangential springs: a data file
cannot hold them, a restart file can, and the deck then starts with ``read_restart``). It
meets the protocol contract of :mod:`clayflow.protocols.base` with one case, named after its
kind: ``write_deck`` writes the standalone ``deck/in.<kind>.lmp`` (from
the data file, outputs in ``${out}``) and, when checkpoints are on, ``deck/in.<kind>.resume.lmp``
(the same deck from a checkpoint, ``run N upto``), both rendered from the one skeleton
``templates/assembly/run.lmp``; :mod:`.assembly_runner` runs them and resumes.

The plan (recorded in the statepoint with its reasons) resolves:

- the timestep: 0.4 x the critical step 2/omega of the stiffest mode, a platelet pressed face
  on between two others (twice the sheet stiffness of :mod:`.timestep`), for the lightest sphere;
- the neighbour skin: for a list rebuilt every ~15 steps at the stage's expected displacement
  per step (its drive, the start state's fastest sphere, a kinetic bound without drag), kept
  below twice the pairs within the cutoff (:mod:`.skin`); ``skin_um`` overrides it;
- the ghost cutoff for rigid/small: largest body extent + longest pair cutoff + skin, rounded up
  to 0.01 um (the extent alone is what LAMMPS checks, and it proved unsafe on 2 ranks);
- the drag: ``fix viscous`` with gamma = mean sphere mass / damping time;
- density (mass) scaling ``density_scale`` S: the platelets' masses and inertia are S x
  their true ones. The deck sets every sphere's mass right after reading the start state,
  before any fix and any run; the timestep and the drag above come from the scaled masses, so
  dt grows by sqrt(S) and the damping time stays. The data files a run writes (``final.data``,
  an oedometer's ``stage<k>.data``) and its checkpoints hold the masses it integrated, S x the
  true ones (LAMMPS 22Jul2025 crashed on ``set mass`` after a run with rigid/small, so a deck
  cannot put the true ones back for the write), and its statepoint records S. A later stage
  never compounds S: it reads the source's S from the source's statepoint
  (:attr:`StartState.density_scale`) and multiplies by its own S / the source's, so every
  stage runs at its own S x the true masses (the summary, ``assembly.json``, keeps the true
  ones). Refused with a body force (the weight would scale with S) and in protocols with no
  quasi-static loading to speed up (``density_scale_refused``);
- record, dump, thermo and checkpoint intervals from the run length; snapshots (after the
  first) and checkpoints on odd steps and the box changed on even steps only (``deform_every``
  = 2), so that every platelet written is on its rigid body, see docs/assembly.md.

Units: lengths um, time us, mass pg, stress kPa (= nN/um^2), acceleration um/us^2.
"""

from __future__ import annotations

import functools
import json
import math
import shutil
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from clayflow.deck import pair_values, render
from clayflow.engine.failures import INTERPENETRATION, LOST_ATOMS
from clayflow.errors import LawError, ParameterError, RunFolderError, require_positive
from clayflow.laws import BarrierWellLaw, SphereLaw, TangentialLaw, check_pair_tables, contact_spring
from clayflow.store import RunFolder, write_text
from clayflow.geometry.platelet import lattice_face_density
from clayflow.scenes.assembly import BOUNDARIES, AssemblySpec, build_assembly, owner_extent
from clayflow.scenes.datafile import file_sha256, read_data_state, read_speeds
from clayflow.protocols.assembly.records import SAMPLE_RECORD
from clayflow.protocols.backend import TangentialPairs, check_backend_name, plugin_file
from clayflow.protocols.assembly.checkpoints import CheckpointPruner, read_tail
from clayflow.protocols.assembly.skin import kinetic_bound, plan_skin
from clayflow.protocols.base import PairLaws, ProtocolBase
from clayflow.deck import record_values
from clayflow.protocols.timestep import (TIMESTEP_REFUSED_ABOVE, choose_timestep, stiffest_mode,
                                         tangential_spring)

#: LAMMPS boundary of each assembly boundary kind
LAMMPS_BOUNDARY = {"periodic": "p p p", "z-walls": "p p f", "walls": "f f f"}
#: the processor grid of each boundary kind, and why: a walled box has its bed on the floor
#: (settled, or compressed onto it), so a grid that cut along z would give it to the lowest
#: ranks (LAMMPS's own choice for a 1:1:2 box on 2 ranks is 1 x 1 x 2)
_WALLED_GRID = {"processor_grid": "* * 1",
                "processor_reason": "the box is split across gravity only (x and y), never "
                                    "along z, where the bed lies on the floor"}
PROCESSOR_GRIDS = {"periodic": {"processor_grid": "* * *",
                                "processor_reason": "LAMMPS's grid (a periodic sample fills its box)"},
                   "z-walls": _WALLED_GRID, "walls": _WALLED_GRID}
#: the box changes every this many steps, so that checkpoints (odd steps) never fall on a
#: step where fix deform remapped the atoms off their bodies
DEFORM_EVERY = 2
#: default number of record rows, snapshots and checkpoints over a run
RECORD_ROWS, SNAPSHOTS, CHECKPOINTS = 200, 10, 10
#: runs shorter than this write no checkpoints unless asked
CHECKPOINT_MIN_STEPS = 20000
#: stiffness factor of the stiffest mode: a platelet squeezed face on between two others
TWO_SIDED = 2.0


#: the motion of a built assembly: at rest, no stored energy (no initial overlap)
AT_REST = {"max_speed_um_per_us": 0.0, "rms_speed_um_per_us": 0.0, "kinetic_fJ": 0.0,
           "pair_energy_fJ": 0.0}


@dataclass(frozen=True)
class StartState:
    """The state an assembly protocol starts from (what its deck and plan need)."""

    summary: dict  # the assembly's summary (n_platelets, solid volume, extent, masses, ...)
    box_lo: tuple
    box_hi: tuple
    top_z_um: float  # highest sphere centre
    reference: dict  # JSON-ready: the spec, or the source run folder with ids and hashes
    assembly: object = None  # a built Assembly (spec source)
    data_file: Path | None = None  # the source folder's final.data
    #: the restart file beside ``data_file`` (the same state with the tangential springs), where
    #: the source run wrote one (runs with a tangential law do); None: start from the data file
    restart_file: Path | None = None
    motion: dict = field(default_factory=lambda: dict(AT_REST))  # speeds um/us, energies fJ
    #: the density scale of the data file's masses: the source run's density_scale (its data
    #: files hold S x the true masses); 1 for a built assembly
    density_scale: float = 1.0


@dataclass(frozen=True)
class AssemblyPlan:
    """Every method choice of an assembly run, resolved (lengths um, time us)."""

    timestep_us: float
    timestep: dict
    skin_um: float
    skin: dict
    ghost_cutoff_um: float
    pair_cutoff_um: float
    body_extent_um: float
    contact_distance_um: float
    viscous_gamma_pg_per_us: float
    record_every: int
    thermo_every: int
    dump_every: int
    checkpoint_every: int
    checkpoint_first: int
    reasons: dict

    def to_dict(self) -> dict:
        return asdict(self)


def ghost_cutoff(body_extent_um: float, pair_cutoff_um: float, skin_um: float) -> float:
    """``comm_modify cutoff`` for rigid/small (um): body extent + pair cutoff + skin, rounded up
    to 0.01 um, so that every atom sees its body's owner and room is left for motion.

    >>> ghost_cutoff(0.2115, 0.064, 0.005)
    0.29
    """
    return math.ceil(round((body_extent_um + pair_cutoff_um + skin_um) * 100.0, 9)) / 100.0


@dataclass(frozen=True)
class AssemblyProtocol(TangentialPairs, PairLaws, ProtocolBase):
    """Fields every assembly protocol has (lengths um, time us, stresses kPa).

    ``source``: an AssemblySpec, or the path of a completed assembly run folder. ``None``
    means "choose for me" (the plan, see the module docstring). ``checkpoint_every`` 0: none;
    None: 10 per run for runs of 20 000 steps or more. ``dump_every`` 0: no snapshots; both
    even (they go on odd steps: docs/assembly.md).
    """

    source: AssemblySpec | str = field(default_factory=AssemblySpec)
    law: SphereLaw = field(default_factory=BarrierWellLaw)
    edge_face_law: SphereLaw | None = None  # None: same as law
    edge_edge_law: SphereLaw | None = None
    tangential: TangentialLaw = field(default_factory=TangentialLaw)
    edge_face_tangential: TangentialLaw | None = None  # None: same as tangential
    edge_edge_tangential: TangentialLaw | None = None
    tangential_backend: str = "auto"  # auto, granular or plugin (protocols/backend.py)
    n_steps: int = 10000
    timestep_us: float | None = None
    damping_time_us: float = 0.005
    skin_um: float | None = None  # None: planned from the stage's motion (module docstring)
    table_points: int = 2000
    table_r_min_um: float | None = None  # None: half the sphere diameter
    record_every: int | None = None
    thermo_every: int | None = None
    dump_every: int | None = None
    checkpoint_every: int | None = None
    density_scale: float = 1.0  # S: every sphere's mass x S (module docstring)
    seed: int = 4242

    kind = "assembly"
    structured_fields = ("source", "law", "edge_face_law", "edge_edge_law", "tangential",
                         "edge_face_tangential", "edge_edge_tangential")
    #: picks of the deck skeleton (templates/assembly/run.lmp) that differ per protocol
    body_force = "none"
    drag = "viscous"
    load = "none"
    finish = "static"
    prepare = "none"
    #: run keywords when resuming: fix deform (trate, erate) restores its initial box from the
    #: checkpoint and needs the run counted from step 0; fix deform/pressure must not (it
    #: restarts its servo from the box it finds): see docs/assembly.md
    resume_run_options = " upto start 0"
    #: boundaries this protocol accepts for its start state
    boundaries = tuple(BOUNDARIES)
    #: why this protocol refuses density_scale != 1 (None: it accepts it)
    density_scale_refused = None

    def __post_init__(self):
        if not isinstance(self.source, (AssemblySpec, str, Path)):
            raise ParameterError("source", self.source, "an AssemblySpec or a run folder path")
        if not (isinstance(self.n_steps, int) and self.n_steps >= 0):
            raise ParameterError("n_steps", self.n_steps, "an integer >= 0")
        for name in ("record_every", "thermo_every"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, int) and value > 0):
                raise ParameterError(name, value, "an integer > 0")
        for name in ("dump_every", "checkpoint_every"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, int) and value >= 0):
                raise ParameterError(name, value, "an integer >= 0 (0: none)")
        for name in ("dump_every", "checkpoint_every"):
            if getattr(self, name) and getattr(self, name) % 2:
                raise ParameterError(name, getattr(self, name),
                                     "an even number of steps (snapshots and checkpoints go on "
                                     "odd steps, the box changes on even ones)")
        require_positive("damping_time_us", self.damping_time_us)
        for name in ("timestep_us", "skin_um"):
            if getattr(self, name) is not None:
                require_positive(name, getattr(self, name))
        if not (isinstance(self.table_points, int) and self.table_points >= 100):
            raise ParameterError("table_points", self.table_points, "an integer >= 100")
        if not (isinstance(self.seed, int) and 0 < self.seed < 900_000_000):
            raise ParameterError("seed", self.seed, "an integer in 1..9e8 (LAMMPS seeds)")
        check_backend_name(self.tangential_backend)
        require_positive("density_scale", self.density_scale)
        if self.density_scale != 1.0:
            if self.body_force != "none":
                raise ParameterError(
                    "density_scale", self.density_scale,
                    f"1 for {self.kind}: its body force ({self.body_force}) acts on the masses, "
                    "so with S x the mass the weight would be S x too, a different bed and not "
                    "the same one run with a larger timestep; settle at 1 and scale the "
                    "quasi-static stages after it")
            if self.density_scale_refused:
                raise ParameterError("density_scale", self.density_scale,
                                     f"1 for {self.kind}: {self.density_scale_refused}")

    # ---------------------------------------------------------------- start state
    @functools.cached_property
    def start(self) -> StartState:
        """The start state: the built assembly, or the source run folder's final state."""
        if isinstance(self.source, AssemblySpec):
            spec = self.source
            if spec.min_centre_distance_um is None and self.max_cutoff_um > spec.min_distance_um:
                spec = replace(spec, min_centre_distance_um=self.max_cutoff_um)
            assembly = build_assembly(spec)
            xyz = assembly.xyz
            return StartState(summary=assembly.summary(), box_lo=(0.0, 0.0, 0.0),
                              box_hi=tuple(float(v) for v in assembly.box_um),
                              top_z_um=float(xyz[:, 2].max()),
                              reference={"assembly": spec.to_dict()}, assembly=assembly)
        return run_source(Path(self.source))

    @property
    def boundary(self) -> str:
        return self.start.summary["boundary"]

    # ---------------------------------------------------------------- plan
    @functools.cached_property
    def plan(self) -> AssemblyPlan:
        """Every method choice, resolved with its reason (module docstring)."""
        summary = self.start.summary
        r_min = self.table_r_min
        scale = self.density_scale
        mass_min, mass_mean = (scale * m for m in summary["sphere_mass_pg_min_mean"])
        n_face = lattice_face_density(summary["spacing_um"])
        k_t, reach = tangential_spring(self.laws, self.tangential_laws, self.backend.backend,
                                       r_min)
        mode = stiffest_mode(self.laws, n_face, r_min, r_min, self.table_points, k_t, reach)
        mode = {**mode, "stiffness_nN_per_um": TWO_SIDED * mode["stiffness_nN_per_um"],
                "set_by": f"{mode['set_by']}, a platelet squeezed between two (x{TWO_SIDED:g})"}
        dt, dt_record = choose_timestep(mode, mass_min, self.timestep_us, TIMESTEP_REFUSED_ABOVE)
        extent = summary["max_body_extent_um"]
        skin, skin_record = self.planned_skin(dt)
        ghost = ghost_cutoff(extent, self.max_cutoff_um, skin)
        n = max(self.n_steps, 1)
        record = self.record_every or _even(n / RECORD_ROWS)
        dump = self.dump_every if self.dump_every is not None else _even(n / SNAPSHOTS)
        if self.checkpoint_every is not None:
            every = self.checkpoint_every
        else:
            every = _even(n / CHECKPOINTS) if self.n_steps >= CHECKPOINT_MIN_STEPS else 0
        reasons = {
            "timestep": dt_record["reason"],
            "skin": skin_record["reason"],
            "ghost_cutoff": f"body extent {extent:.4g} + pair cutoff {self.max_cutoff_um:.4g} + "
                            f"skin {skin:g} um, rounded up to 0.01 um",
            "drag": f"fix viscous, gamma = mean sphere mass {mass_mean:.4g} pg / damping time "
                    f"{self.damping_time_us:g} us",
            **self.density_scale_reasons(),
            "checkpoints": (f"every {every} steps from step {every + 1} (odd steps; the box "
                            f"changes every {DEFORM_EVERY} steps)" if every else "none"),
        }
        reasons["contact_distance"] = ("where the face-face law's repulsive core ends: platelet "
                                       "contacts are counted within it")
        return AssemblyPlan(timestep_us=dt, timestep=dt_record, skin_um=skin, skin=skin_record,
                            ghost_cutoff_um=ghost,
                            pair_cutoff_um=self.max_cutoff_um, body_extent_um=extent,
                            contact_distance_um=contact_distance(self.law, r_min),
                            viscous_gamma_pg_per_us=mass_mean / self.damping_time_us,
                            record_every=record, thermo_every=self.thermo_every or _even(n / 10),
                            dump_every=dump, checkpoint_every=every, checkpoint_first=every + 1,
                            reasons=reasons)

    def density_scale_reasons(self) -> dict:
        """The plan's ``density_scale`` reason, left out where nothing is scaled (S = 1 on true
        masses), so that run folders written before the knob keep their ids and are kept."""
        if self.density_scale == 1.0 and self.start.density_scale == 1.0:
            return {}
        return {"density_scale": self.density_scale_reason()}

    def density_scale_reason(self) -> str:
        """What ``density_scale`` did to the plan (the plan's reasons)."""
        scale, source = self.density_scale, self.start.density_scale
        start = ("" if source == 1.0 else
                 f" (set from the start state's data file, which holds {source:g} x the true "
                 "masses)")
        if scale == 1.0:
            return "1: the true masses" + start
        return (f"every sphere's mass {scale:g} x its true one in the deck{start} (platelet "
                f"masses and inertia x {scale:g}): the timestep and the drag above are from the "
                f"scaled masses (dt x sqrt(S) = x {math.sqrt(scale):.4g}, the same damping "
                "time); loading rates are the physical ones, so inertia counts sqrt(S) x more "
                "(the inertial number with the scaled density); the data files this run "
                "writes hold the scaled masses")

    def planned_skin(self, timestep_us: float) -> tuple[float, dict]:
        """The neighbour skin (um) and its record: ``skin_um`` if given, else planned from the
        stage's list speed (:func:`.skin.plan_skin`)."""
        summary, motion = self.start.summary, self.start.motion
        speeds = {**self.drive_speeds(), "start state's fastest sphere": motion["max_speed_um_per_us"]}
        if self.drag == "none":
            mass = summary["sphere_mass_pg_min_mean"][1] * summary["n_spheres"]
            speeds["kinetic bound (no drag)"] = kinetic_bound(
                motion, mass, self.kick_temperature_K, summary["sphere_mass_pg_min_mean"][0])
        skin, record = plan_skin(speeds, timestep_us, self.max_cutoff_um)
        if self.skin_um is not None:
            interval = record["expected_rebuild_steps"]
            interval = interval and interval * self.skin_um / skin
            skin, record = self.skin_um, {**record, "expected_rebuild_steps": interval,
                                          "planned_um": skin,
                                          "reason": f"given (skin_um); the plan's: {skin:g} um"}
        return skin, record

    def platelet_density_pg_per_um3(self) -> float:
        """rho_s: the platelets' mass over their solid volume (the union of their spheres)."""
        return self.start.summary["total_mass_pg"] / self.start.summary["solid_volume_um3"]

    def inertial_number(self, rate_per_us: float, stress_kPa: float,
                        scaled: bool = False) -> float:
        """I = rate x d sqrt(rho_s / sigma) of a strain rate at a stress (kPa = nN/um^2, so
        sqrt(sigma / rho_s) is in um/us; d the mean platelet diameter), with the true density
        rho_s, or with ``scaled`` the density the run integrates, density_scale x rho_s."""
        d_mean = self.start.summary["diameter_um_min_mean_max"][1]
        rho = self.platelet_density_pg_per_um3() * (self.density_scale if scaled else 1.0)
        return rate_per_us * d_mean * math.sqrt(rho / stress_kPa)

    def rate_at_inertial_number(self, inertial: float, stress_kPa: float) -> float:
        """The strain rate (1/us) whose inertial number at ``stress_kPa`` is ``inertial`` (the
        true density): the inverse of :meth:`inertial_number`."""
        return inertial / self.inertial_number(1.0, stress_kPa)

    def drive_speeds(self) -> dict:
        """What the stage's drive adds to the list speed (name -> um/us; :mod:`.skin`)."""
        return {}

    #: the temperature of a velocity kick at the start (K; nve)
    kick_temperature_K = 0.0

    @property
    def table_r_min(self) -> float:
        if self.table_r_min_um is not None:
            return self.table_r_min_um
        return 0.5 * self.start.summary["thickness_um"]

    # ---------------------------------------------------------------- contract
    def case_tags(self) -> list[str]:
        """One case: the run itself."""
        return [self.kind]

    def check(self) -> dict:
        """Every check that can be made before LAMMPS starts; returns what it measured."""
        if self.boundary not in self.boundaries:
            raise ParameterError("source", str(self.source),
                                 f"a start state with boundary {' or '.join(self.boundaries)} "
                                 f"for {self.kind} (this one is {self.boundary})")
        self.check_parameters()
        tables = check_pair_tables(self.laws, self.tangential_laws, self.backend.backend,
                                   self.table_r_min, self.table_points, None)
        return {"tables": tables, "plan": self.plan.to_dict(), "start": self.start.summary,
                "tangential_backend": self.backend.to_dict()}

    def check_parameters(self) -> None:
        """Protocol-specific checks (subclasses)."""

    def to_dict(self) -> dict:
        """Every input, JSON-ready (the statepoint), with the resolved plan; ``density_scale``
        only where it is not 1 (run folders from before the knob keep their ids)."""
        inputs = super().to_dict()
        if inputs.get("density_scale") == 1.0:
            del inputs["density_scale"]
        return {**inputs, "source": self.start.reference, **self.laws_dict(),
                "plan": self.plan.to_dict()}

    def resolved(self) -> dict:
        """The tangential backend this machine uses, and why (not part of the id)."""
        return {"backend": self.backend.to_dict()}

    # ---------------------------------------------------------------- deck
    @property
    def title(self) -> str:
        return self.kind

    def record(self) -> list[tuple[str, str]]:
        """The record columns (subclasses add theirs)."""
        return list(SAMPLE_RECORD)

    @property
    def walls(self) -> str:
        """Wall block: none (periodic), z (floor and lid) or all (an oedometer cell)."""
        return {"periodic": "none", "z-walls": "z", "walls": "all"}[self.boundary]

    def deck_values(self) -> dict:
        """Template values of this protocol (subclasses add theirs)."""
        return {}

    def common_values(self, deck_dir: Path) -> dict:
        """Template values every assembly deck needs; writes the tables."""
        plan, summary = self.plan, self.start.summary
        (deck_dir / "tables").mkdir(parents=True, exist_ok=True)
        values = {
            **pair_values(self.laws, self.tangential_laws, self.backend.backend, deck_dir / "tables",
                          self.table_r_min, self.table_points,
                          plugin_file=plugin_file(self.backend, deck_dir)),
            **record_values(self.record()),
            "kind": self.kind, "title": self.title, "boundary": LAMMPS_BOUNDARY[self.boundary],
            **PROCESSOR_GRIDS[self.boundary],
            "prepare": self.prepare, "skin_um": plan.skin_um,
            "body_extent_um": round(plan.body_extent_um, 6), "pair_cutoff_um": plan.pair_cutoff_um,
            "ghost_cutoff_um": plan.ghost_cutoff_um, "body_force": self.body_force,
            "walls": self.walls, "wall_cutoff_um": 0.5 * summary["thickness_um"],
            "drag": self.drag, "viscous_gamma": plan.viscous_gamma_pg_per_us,
            "damping_time_us": self.damping_time_us, "solid_volume_um3": summary["solid_volume_um3"],
            "volume": "box" if self.walls == "none" else "bed", "floor_z_um": summary["floor_z_um"],
            "sphere_radius_um": 0.5 * summary["thickness_um"],
            "thermo_every": plan.thermo_every, "record_every": plan.record_every,
            "dump_every": plan.dump_every, "checkpoint": "on" if plan.checkpoint_every else "off",
            "checkpoint_every": plan.checkpoint_every, "checkpoint_first": plan.checkpoint_first,
            "deform_every": DEFORM_EVERY, "timestep_us": plan.timestep_us, "load": self.load,
            "halt": "none", "run": "plain", "lid_position": "zhi", "n_steps": self.n_steps, "finish": self.finish, "seed": self.seed,
            "final_springs": self.springs_restart("final"),
        }
        values.update(self.deck_values())
        return values

    def density_scale_lines(self, mode: str) -> str:
        """The deck lines that put every sphere's mass at density_scale x its true one, from the
        masses of the start state's data file (``mode`` data: density_scale / the source's S,
        see :attr:`StartState.density_scale`); nothing when that factor is 1 (so a deck at
        S = 1 from an unscaled source does not change) or from a checkpoint (``mode`` restart:
        it holds this run's masses already). ``mode`` state (the source's restart file) is as
        data: that file holds the source run's masses too."""
        factor = self.density_scale / self.start.density_scale
        if mode == "restart" or factor == 1.0:
            return ""
        source = ("" if self.start.density_scale == 1.0 else
                  f" (the start state's data file holds its run's masses, "
                  f"{self.start.density_scale:.12g} x the true ones)")
        return "\n".join([
            f"# --- density scaling S = {self.density_scale:.12g}: every sphere's mass x "
            f"{factor:.12g}{source}, so that the platelets'",
            "# masses and inertia are S x the true ones (the plan's timestep, x sqrt(S), and "
            "drag are from them); before any fix and",
            "# any run (rigid/small sets its bodies up from these masses; `set mass` after a "
            "run with rigid/small crashed LAMMPS) ---",
            f"variable        mass_scaled atom mass*{factor:.12g}",
            "set             group all mass v_mass_scaled"]) + "\n"

    @property
    def has_springs(self) -> bool:
        """Does the pair style keep tangential springs (a history a data file cannot hold)?"""
        return self.backend.backend != "table"

    def springs_restart(self, state: str) -> str:
        """The deck line that writes ``${out}/<state>.restart`` beside ``<state>.data`` when
        the pair style has springs (a later protocol starts from it, springs and all); nothing
        without them."""
        if not self.has_springs:
            return ""
        return ("# the same state with the tangential springs, which the data file cannot hold: "
                "the start of a later protocol\n"
                f"write_restart   ${{out}}/{state}.restart\n")

    def write_deck(self, deck_dir: Path) -> list[Path]:
        """Write the standalone deck: start data (and the source's restart file, where it has
        one: the deck then starts from it), tables, ``assembly.json``, the deck (and its resume
        deck when checkpoints are on), and ``batch.sh``, which runs it unchanged under a batch
        scheduler (``sbatch batch.sh``) or ``NP=N bash batch.sh`` (docs/assembly.md)."""
        deck_dir = Path(deck_dir)
        (deck_dir / "data").mkdir(parents=True, exist_ok=True)
        start = self.start
        if start.assembly is not None:
            start.assembly.write(deck_dir / "data" / "start.data")
        else:
            shutil.copyfile(start.data_file, deck_dir / "data" / "start.data")
        if start.restart_file is not None:
            shutil.copyfile(start.restart_file, deck_dir / "data" / "start.restart")
        write_text(deck_dir / "assembly.json", json.dumps(start.summary, indent=1) + "\n")
        values = self.common_values(deck_dir)
        paths = []
        for resume in ((False, True) if self.plan.checkpoint_every else (False,)):
            name = f"in.{self.kind}{'.resume' if resume else ''}.lmp"
            path = deck_dir / name
            mode = "restart" if resume else ("state" if start.restart_file else "data")
            outputs = "restart" if resume else "data"  # record and snapshots: appended or new
            note = (f"\n# Resumes from the newest checkpoint in ${{out}} (or -var ckpt FILE) and "
                    f"stops at step {self.n_steps}, as the deck in.{self.kind}.lmp does."
                    if resume else "")
            write_text(path, render("assembly/run.lmp", {
                **values, "deck_name": name, "start": mode, "resume_note": note,
                "record": outputs,
                "density_scale_lines": self.density_scale_lines(mode),
                "springs_handover": (render("assembly/blocks/springs_handover.lmp", values)
                                     if mode == "state" else ""),
                "dump": outputs if self.plan.dump_every else "none",
                "run_options": self.resume_run_options if resume else ""}))
            paths.append(path)
        batch = deck_dir / "batch.sh"
        write_text(batch, render("assembly/batch.sh", {
            "kind": self.kind, "deck_name": f"in.{self.kind}.lmp",
            "resume_deck": f"in.{self.kind}.resume.lmp"}))
        batch.chmod(0o755)
        return paths

    # ---------------------------------------------------------------- run
    watch = ("phi", "p")
    resumable = True

    def case_deck(self, deck_dir: Path, tag: str) -> Path:
        return Path(deck_dir) / f"in.{self.kind}.lmp"

    def resume_deck(self, deck_dir: Path, tag: str) -> Path | None:
        return Path(deck_dir) / f"in.{self.kind}.resume.lmp"

    def case_output(self, raw_dir: Path, tag: str) -> Path:
        """An assembly run writes straight into ``raw/``."""
        return Path(raw_dir)

    def case_finished(self, output_dir: Path) -> bool:
        """``final.data`` written and the newest log closed by LAMMPS (a run killed after
        LAMMPS ended, before the status said so)."""
        if not (Path(output_dir) / "final.data").exists():
            return False
        logs = sorted(Path(output_dir).glob("log*.lammps"), key=lambda p: p.stat().st_mtime)
        return bool(logs) and "Total wall time" in read_tail(logs[-1])

    def reporters(self, tag: str, run_dir: Path) -> list:
        return [CheckpointPruner(Path(run_dir) / "raw")]

    def describe(self, watched: dict) -> str:
        return f"solids fraction {watched['phi']:.4f}  p = {watched['p']:.4g} kPa"

    def blowup(self) -> tuple[str, str]:
        return ("the sample stress or solids fraction",
                "lower timestep_us (or let clayflow choose it), the strain rate or the body force")

    def failure_fix(self, cause: str) -> str | None:
        """Platelets pushed through each other: load more slowly; atoms lost from a walled
        box: a sphere went through a wall (fix wall/harmonic holds with 2 epsilon nN/um)."""
        if cause == INTERPENETRATION:
            return ("the loading pushed platelets through each other, faster than their "
                    "contacts could push back: load more slowly (a lower strain rate, body "
                    "force or max rate), or in stress-controlled stages held to equilibrium "
                    "(assembly run oedometer, whose lid rate is capped by an inertial number); "
                    "tabulating the law from a smaller r_min_um only hides it")
        epsilon = getattr(self, "wall_epsilon_fJ_per_um2", None)
        if cause == LOST_ATOMS and self.walls != "none" and epsilon:
            return (f"in a walled box a sphere most likely went through a wall (fix "
                    f"wall/harmonic, epsilon {epsilon:g} fJ/um^2, stiffness {2 * epsilon:g} "
                    "nN/um): raise --wall-epsilon (wall_epsilon_fJ_per_um2; the plan's "
                    "timestep holds up to about the stiffest mode's stiffness), lower the "
                    "stress, or load more slowly")
        return None


def contact_distance(law: SphereLaw, r_min_um: float) -> float:
    """Where a law's repulsive core ends (um): its contact spring's distance, or the first r
    beyond ``r_min_um`` where the force is no longer repulsive (the cutoff if it always is)."""
    try:
        return float(contact_spring(law)[1])
    except LawError:
        r = np.linspace(r_min_um, law.cutoff_um, 4001)
        beyond = np.flatnonzero(np.asarray(law.force(r)) <= 0.0)
        return float(r[beyond[0]]) if beyond.size else float(law.cutoff_um)


def _even(x: float) -> int:
    """The nearest even integer >= 2."""
    return max(2, 2 * int(round(x / 2.0)))


def run_source(path: Path, state_file: str = "final.data") -> StartState:
    """The final state of a completed assembly run folder (or another state it wrote:
    ``state_file`` in its raw/, e.g. an oedometer stage's ``stage<k>.data``), with the restart
    file beside it (``final.restart``, ``stage<k>.restart``: the springs) where there is one."""
    folder = RunFolder(path)
    statepoint = folder.statepoint  # RunFolderError when it is not a run folder
    kind = statepoint.get("inputs", {}).get("protocol", "?")
    if not str(kind).startswith("assembly"):
        raise RunFolderError(f"{path} holds a {kind} run, not an assembly run")
    final = folder.raw / state_file
    summary_file = folder.deck / "assembly.json"
    if folder.status.get("state") != "complete" or not final.is_file() or not summary_file.is_file():
        raise RunFolderError(f"{path} is not a completed assembly run with raw/{state_file}: "
                             "finish it first (rerun its command to resume)")
    summary = json.loads(summary_file.read_text())
    state = read_data_state(final)
    lo, hi = state["box_lo"], state["box_hi"]
    # folders written before the floor was fixed in the lab frame had it at the box's zlo
    summary.setdefault("floor_z_um", lo[2])
    top = float(state["xyz"][:, 2].max()) if not summary["periodic"][2] else hi[2]
    # rigid/small picks each body's owner afresh from the lab-frame positions: its extent
    # moves a little as platelets turn
    summary = {**summary, "box_um": [h - low for low, h in zip(lo, hi)],
               "max_body_extent_um": owner_extent(state["xyz"], state["mol"])}
    reference = {"run_folder": str(path.resolve()), "statepoint_id": statepoint.get("id"),
                 "kind": kind, "final_data_sha256": file_sha256(final)}
    if state_file != "final.data":
        reference["state_file"] = state_file
    restart = final.with_suffix(".restart")
    if restart.is_file():
        reference["restart_sha256"] = file_sha256(restart)
    scale = float(statepoint["inputs"].get("density_scale", 1.0))  # runs before it: 1
    return StartState(summary=summary, box_lo=lo, box_hi=hi, top_z_um=top, reference=reference,
                      data_file=final, density_scale=scale,
                      restart_file=restart if restart.is_file() else None,
                      motion=_start_motion(final, folder.raw / "record.dat", scale))


def stage_source(source, start_stage) -> StartState:
    """The end state of stage ``start_stage`` of an oedometer run folder ``source``
    (``raw/stage<k>.data``): what ``start_stage`` means for the oedometer and the shear."""
    if not (isinstance(start_stage, int) and not isinstance(start_stage, bool)
            and start_stage >= 0):
        raise ParameterError("start_stage", start_stage, "None or a stage index >= 0")
    if not isinstance(source, (str, Path)):
        raise ParameterError("source", type(source).__name__,
                             "an oedometer run folder, with start_stage")
    return run_source(Path(source), f"stage{start_stage}.data")


def _start_motion(final: Path, record: Path, density_scale: float = 1.0) -> dict:
    """How a source run ended (:data:`AT_REST` keys): its spheres' fastest and rms speeds
    (``final.data``), its kinetic and pair energies (the last row of ``record.dat``; the
    kinetic energy of the true masses: the record's over the run's ``density_scale``)."""
    speeds = read_speeds(final)
    motion = dict(AT_REST)
    if speeds.size:
        motion.update(max_speed_um_per_us=float(speeds.max()),
                      rms_speed_um_per_us=float(np.sqrt(np.mean(speeds ** 2))))
    if record.is_file():
        lines = [line for line in record.read_text().splitlines() if line.strip()]
        names = lines[0].lstrip("# ").split()
        last = dict(zip(names, lines[-1].split()))
        if len(last) == len(names):
            motion.update(kinetic_fJ=(float(last["ke_trans_fJ"]) + float(last["ke_rot_fJ"]))
                          / density_scale,
                          pair_energy_fJ=float(last["pe_fJ"]))
    return motion
