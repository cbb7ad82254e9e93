"""Approach of two platelets (paper Fig. 4a, 5): face-face, edge-face or edge-edge.

The large platelet is fixed; the driven one starts beyond the law's range and approaches it
along x. Two methods measure the normal force against the separation h:

- ``dynamic``: a quasi-static drive by a fixed velocity (strain control) or a load ramp (load
  control); the driven platelet is one rigid body, free in what keeps the scene (face-face:
  translate in y, z, twist about x), with a drag on its free motion;
- ``static``: forces at set separations, the driven platelet moved between points with
  nothing integrated (optionally relaxed in-plane at each point).

The case list is every rotation about the approach axis times every lateral offset. With
``method="auto"`` (the default) each case is planned before anything runs, and the plan and
its reasons go into the statepoint:

- static for strain control: the curve of the unmoved configuration, exactly repeatable; a
  dynamic drive lets the underdamped free platelet wander in-plane, by more the slower it
  goes (2-3 % of max |F| on random surfaces, chaotic slides into and out of registry on
  ordered ones: docs/speed.md); dynamic for load control.
  Each case also records its registry index (the two layers' structure-factor coupling at the
  first reciprocal shell x the law's share of force at that wave vector x 6 shell vectors,
  :mod:`clayflow.geometry.order`): whether its normal force depends on the in-plane position,
  which the failure detectors use;
- the timestep from the stiffest mode with a safety factor (:mod:`.timestep`);
- the drive velocity so that in one drag time the platelet moves a small fraction of the
  narrowest feature of the continuum platelet curve;
- the fixed platelet cropped to the spheres the driven one can reach (the law's cutoff, the
  skin, and for dynamic runs a drift margin that the run itself enforces).
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from clayflow.deck import pair_values, render, write_case_deck, write_loop_deck
from clayflow.errors import ParameterError, SimulationError, require_positive
from clayflow.geometry import PlateletSpec, build_platelet
from clayflow.geometry.order import first_shell, registry_coupling
from clayflow.laws import BarrierWellLaw, SphereLaw, TangentialLaw, check_pair_tables, pair_tangential_laws
from clayflow.laws.continuum import registry_law_factor, sheet_force
from clayflow.laws.curves import narrowest_feature, scan_separations
from clayflow.store import rotation_tag
from clayflow.scenes import INTERACTIONS, PairScene, pair_scene
from clayflow.scenes.edge_edge import FLAT_EDGE_TURN_DEG  # noqa: F401 (the edge-edge scene turns both platelets so)
from clayflow.protocols.pair.base import TwoPlatelets
from clayflow.protocols.pair.records import APPROACH_RECORD
from clayflow.deck import record_values
from clayflow.protocols.timestep import TIMESTEP_REFUSED_ABOVE, choose_timestep, stiffest_mode

PAPER_ROTATIONS_DEG = tuple(15.0 * k for k in range(12))
CONTROLS = ("strain", "load")
METHODS = ("auto", "dynamic", "static")
#: registry index (relative force modulation by lattice registry) above which a case's normal
#: force counts as depending on the driven platelet's in-plane position
REGISTRY_TOLERANCE = 0.01
#: the drive moves the platelet by at most this fraction of the narrowest platelet-curve
#: feature during one drag time (quasi-static; measured in benchmarks/results/tradeoff-*/)
QUASI_STATIC_FRACTION = 1.0 / 30.0
#: samples along a dynamic approach, frames in its dump, points of a static scan (160 points
#: interpolate the default curve to 0.3 % of max |F| against 400, 80 points to 1.05 %)
DYNAMIC_SAMPLES, DYNAMIC_DUMP_FRAMES, STATIC_POINTS = 200, 25, 160
#: start this far (um) beyond the law's range
START_BEYOND_RANGE_UM = 0.002


@dataclass(frozen=True)
class CasePlan:
    """How one case (rotation, offset) is run, and why."""

    tag: str
    rotation_deg: float
    offset_um: float
    method: str
    registry_index: float | None  # None: not defined for the scene (edge scenes)
    registry_sensitive: bool  # the normal force depends on the in-plane position
    reason: str
    free_force: tuple  # translations y, z of the driven platelet
    free_twist: bool  # rotation about the approach axis x
    radius_um: float  # its extent about the approach axis


@dataclass(frozen=True)
class ApproachPlan:
    """Every method choice of an approach run, resolved (lengths um, times us)."""

    cases: tuple
    timestep_us: float
    timestep: dict
    drive_velocity_um_per_us: float | None
    n_steps: int
    sample_every: int
    dump_every: int
    separations_um: tuple
    crop_reach_um: float | None
    reasons: dict

    def to_dict(self) -> dict:
        return {"cases": [vars(c) for c in self.cases], "timestep_us": self.timestep_us,
                "timestep": self.timestep, "drive_velocity_um_per_us": self.drive_velocity_um_per_us,
                "n_steps": self.n_steps, "sample_every": self.sample_every,
                "dump_every": self.dump_every, "static_separations_um": list(self.separations_um),
                "crop_reach_um": self.crop_reach_um, "reasons": self.reasons}


@dataclass(frozen=True)
class ApproachProtocol(TwoPlatelets):
    """Parameters of the approach protocol (lengths um, time us, forces nN, angles deg).

    ``None`` means "choose for me" (see the module docstring); every choice is in ``plan``.
    Loop order of ``run``: check everything; write every case's deck first (so ``deck/`` is
    complete and standalone even if a run fails); then for each case not yet done: run it
    in-process (dynamic runs in chunks, watched for blow-ups and for drifting out of the
    cropped region), streaming LAMMPS's own ``forces.dat``; then analyse all cases from the
    raw files into ``curves.csv``, ``summary.json``, figures and ``report.md``.
    """

    big: PlateletSpec = field(default_factory=lambda: PlateletSpec(diameter_um=2.0, seed=1))
    small: PlateletSpec = field(default_factory=lambda: PlateletSpec(diameter_um=1.0, seed=2))
    law: SphereLaw = field(default_factory=BarrierWellLaw)
    edge_face_law: SphereLaw | None = None  # None: same as law
    edge_edge_law: SphereLaw | None = None
    interaction: str = "face-face"
    rotations_deg: tuple = PAPER_ROTATIONS_DEG
    offsets_um: tuple = (0.0,)
    control: str = "strain"
    method: str = "auto"
    crop: bool = True
    crop_margin_um: float = 0.1  # dynamic: how far the driven platelet may drift (um)
    start_separation_um: float | None = None  # None: just beyond the law's range
    end_separation_um: float = 0.0  # strain control and static: the closest separation
    load_start_nN: float = -5.0  # load control: compressive load ramp, positive pushes in
    load_end_nN: float = 40.0
    n_steps: int | None = None  # dynamic: None from the drive velocity
    drive_velocity_um_per_us: float | None = None  # strain control: None quasi-static
    timestep_us: float | None = None  # None: from the stiffest mode
    timestep_limit: float = TIMESTEP_REFUSED_ABOVE  # a given timestep above this x critical is refused
    damping_time_us: float = 0.01
    sample_every: int | None = None
    dump_every: int | None = None
    scan_points: int = STATIC_POINTS  # static: set separations, placed along the continuum curve
    separations_um: tuple | None = None  # static: the set separations themselves (um)
    relax_steps: int = 0  # static: damped in-plane relaxation steps at each point
    table_points: int = 4000
    table_r_min_um: float | None = None  # None: half the sphere diameter
    skin_um: float = 0.005
    seed: int = 12345

    kind = "approach"

    def __post_init__(self):
        if self.control not in CONTROLS:
            raise ParameterError("control", self.control, "'strain' or 'load'")
        if self.method not in METHODS:
            raise ParameterError("method", self.method, "one of " + ", ".join(METHODS))
        if self.interaction not in INTERACTIONS:
            raise ParameterError("interaction", self.interaction, "one of " + ", ".join(INTERACTIONS))
        if self.method == "static" and self.control == "load":
            raise ParameterError("method", self.method, "'dynamic' or 'auto' under load control "
                                 "(a static scan sets separations, not loads)")
        for name, values in (("rotations_deg", self.rotations_deg), ("offsets_um", self.offsets_um)):
            if not values or not all(math.isfinite(float(a)) for a in values):
                raise ParameterError(name, values, "a non-empty list of finite numbers")
        if len(set(self.case_tags())) != len(self.case_tags()):
            raise ParameterError("rotations_deg", self.rotations_deg,
                                 "distinct angles (0.1 deg apart) and offsets (1e-4 um apart)")
        for name in ("n_steps", "sample_every", "dump_every"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, int) and value > 0):
                raise ParameterError(name, value, "an integer > 0")
        if not (isinstance(self.scan_points, int) and self.scan_points >= 4):
            raise ParameterError("scan_points", self.scan_points, "an integer >= 4")
        lowest = -0.5 * self.thickness_um
        if self.separations_um is not None and not (
                len(self.separations_um) >= 2
                and all(lowest <= float(h) < self.max_cutoff_um for h in self.separations_um)):
            raise ParameterError("separations_um", self.separations_um,
                                 "two or more separations in [-thickness/2, cutoff) um")
        if not (isinstance(self.relax_steps, int) and self.relax_steps >= 0):
            raise ParameterError("relax_steps", self.relax_steps, "an integer >= 0")
        for name in ("damping_time_us", "skin_um", "crop_margin_um"):
            require_positive(name, getattr(self, name))
        for name in ("timestep_us", "drive_velocity_um_per_us"):
            if getattr(self, name) is not None:
                require_positive(name, getattr(self, name))
        self.check_same_thickness()
        reach = self.max_cutoff_um - self.thickness_um
        if self.start_separation_um is not None and self.start_separation_um < reach:
            raise ParameterError("start_separation_um", self.start_separation_um,
                                 f">= {reach:.6g} um (the law's cutoff minus the thickness), so the "
                                 "platelets start out of range")
        if self.control == "strain" or self.method == "static":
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
        """Start separation h (um): given, or just beyond the law's range."""
        if self.start_separation_um is not None:
            return self.start_separation_um
        return self.max_cutoff_um - self.thickness_um + START_BEYOND_RANGE_UM

    @property
    def closest_centre_distance_um(self) -> float | None:
        """Closest sphere-centre distance the drive imposes (strain control, static), um."""
        if self.control == "strain":
            return self.end_separation_um + self.thickness_um
        return None

    @property
    def table_r_min(self) -> float:
        return self.table_r_min_um if self.table_r_min_um is not None else 0.5 * self.thickness_um

    def case_tags(self) -> list[str]:
        return [self._tag(r, o) for r, o in itertools.product(self.rotations_deg, self.offsets_um)]

    def _tag(self, rotation: float, offset: float) -> str:
        if tuple(self.offsets_um) == (0.0,):
            return rotation_tag(float(rotation))
        return f"{rotation_tag(float(rotation))}_off{float(offset):+.4f}"

    def scene(self, rotation_deg: float = 0.0, offset_um: float = 0.0,
              separation_um: float | None = None) -> PairScene:
        """The pair scene of one case at a separation (default: the start), uncropped."""
        h = self.start_separation if separation_um is None else separation_um
        return pair_scene(self.interaction, self.big, self.small, h, rotation_deg, offset_um)

    # ---------------------------------------------------------------- plan
    @functools.cached_property
    def plan(self) -> ApproachPlan:
        """Every method choice, resolved with its reason (see the module docstring)."""
        small = build_platelet(self.small)
        big = build_platelet(self.big)
        n_big = big.sphere_density_per_um2
        mode = stiffest_mode(self.laws, n_big, self._closest_for_stiffness(small),
                             self.table_r_min, self.table_points)
        dt, dt_record = choose_timestep(mode, small.sphere_mass_pg, self.timestep_us,
                                        self.timestep_limit)
        h_curve, f_curve = self._continuum_curve(n_big)
        width = narrowest_feature(h_curve, f_curve)
        reasons = {"timestep": dt_record["reason"]}
        velocity, n_steps = None, self.n_steps
        travel = self.start_separation - self.end_separation_um
        if self.control == "strain":
            if self.drive_velocity_um_per_us is not None:
                velocity = self.drive_velocity_um_per_us
                reasons["drive_velocity"] = "given"
            elif self.n_steps is not None:
                velocity = travel / (self.n_steps * dt)
                reasons["drive_velocity"] = f"from n_steps = {self.n_steps}"
            else:
                velocity = QUASI_STATIC_FRACTION * width / self.damping_time_us
                reasons["drive_velocity"] = (
                    f"{QUASI_STATIC_FRACTION:.3g} x the narrowest feature of the continuum "
                    f"platelet curve ({width:.3g} um) per drag time ({self.damping_time_us:g} us)")
            if n_steps is None:
                n_steps = max(int(math.ceil(travel / (velocity * dt))), 10)
                velocity = travel / (n_steps * dt)  # end exactly at end_separation_um
        elif n_steps is None:
            n_steps = max(int(math.ceil(2.0 * travel / (QUASI_STATIC_FRACTION * width
                                                        / self.damping_time_us) / dt)), 10)
            reasons["n_steps"] = "load ramp over the time a quasi-static drive takes for twice the range"
        sample_every = self.sample_every or max(n_steps // DYNAMIC_SAMPLES, 1)
        # dump frames on sampled steps, so MDAnalysis and LAMMPS can be compared frame by frame
        dump_every = self.dump_every or sample_every * max(DYNAMIC_SAMPLES // DYNAMIC_DUMP_FRAMES, 1)
        cases = tuple(self._case_plan(r, o) for r, o in
                      itertools.product(self.rotations_deg, self.offsets_um))
        if self.separations_um is not None:
            separations = sorted((float(h) for h in self.separations_um), reverse=True)
            reasons["static_separations"] = "given"
        else:
            separations = scan_separations(h_curve, f_curve, self.start_separation,
                                            self.end_separation_um, self.scan_points)
            reasons["static_separations"] = (f"{self.scan_points} points spread along the arc "
                                             "length of the continuum platelet curve")
        reach = None
        if self.crop:
            dynamic = any(c.method == "dynamic" for c in cases) or self.relax_steps > 0
            reach = self.max_cutoff_um + self.skin_um + (self.crop_margin_um if dynamic else 0.0)
            reasons["crop"] = ("fixed spheres within the longest cutoff + skin"
                               + (f" + drift margin {self.crop_margin_um:g} um" if dynamic else "")
                               + " of the driven platelet at its closest approach")
        return ApproachPlan(cases=cases, timestep_us=dt, timestep=dt_record,
                            drive_velocity_um_per_us=velocity, n_steps=n_steps,
                            sample_every=sample_every, dump_every=dump_every,
                            separations_um=tuple(separations), crop_reach_um=reach, reasons=reasons)

    def _closest_for_stiffness(self, small) -> float:
        if self.control == "strain":
            return self.end_separation_um + self.thickness_um
        # load control: where the full load is carried by all spheres on a sheet
        n_big = build_platelet(self.big).sphere_density_per_um2
        d = np.linspace(self.table_r_min, self.max_cutoff_um, 2000)
        carried = small.n_spheres * sheet_force(self.law, d, n_big)
        inside = d[carried >= max(self.load_end_nN, 0.0)]
        return float(inside.max()) if inside.size else self.table_r_min

    def _continuum_curve(self, n_big: float):
        """Continuum face-face platelet curve of the face law over the approach (h um, F nN)."""
        h = np.linspace(self.end_separation_um, self.start_separation, 1200)
        f = build_platelet(self.small).n_spheres * sheet_force(self.law, h + self.thickness_um, n_big)
        return h, f

    def _case_plan(self, rotation: float, offset: float) -> CasePlan:
        scene = self.scene(rotation, offset)
        index = self.registry_index(rotation, offset)
        sensitive = index is None or index > REGISTRY_TOLERANCE
        common = dict(tag=self._tag(rotation, offset), rotation_deg=float(rotation),
                      offset_um=float(offset), registry_index=index, registry_sensitive=sensitive,
                      free_force=tuple(scene.free_force), free_twist=bool(scene.free_torque[0]),
                      radius_um=scene.small_extent_um)
        if self.method != "auto":
            return CasePlan(method=self.method, reason="given", **common)
        if self.control == "load":
            return CasePlan(method="dynamic", reason="load control needs the dynamic approach",
                            **common)
        note = ("" if index is None else
                f" (registry index {index:.3g}: the normal force "
                + ("depends" if sensitive else "does not depend") + " on the in-plane position)")
        return CasePlan(method="static", reason="a static scan: the curve of the unmoved "
                        "configuration, exactly repeatable; dynamic drives let the free platelet "
                        "wander in-plane (docs/speed.md)" + note, **common)

    def registry_index(self, rotation_deg: float = 0.0, offset_um: float = 0.0) -> float | None:
        """Relative force modulation by lattice registry for one case (0: none, ~0.3: lattice).

        Structure-factor coupling of the two interacting layers at the fixed platelet's first
        reciprocal shell, times the law's share of force at that wave vector, times the 6
        vectors of the shell. Face-face only: None for edge scenes (rows, not sheets).
        """
        if self.interaction != "face-face":
            return None
        scene = self.scene(rotation_deg, offset_um)
        coupling = registry_coupling(scene.big_xyz[:, 1:], scene.small_xyz[:, 1:],
                                     self.big.spacing_um, self.big.rotation_deg)
        g = float(np.linalg.norm(first_shell(self.big.spacing_um)[0]))
        d = np.linspace(self.thickness_um + max(self.end_separation_um, 0.0), self.law.cutoff_um, 61)
        return 6.0 * coupling * registry_law_factor(self.law, g, tuple(d))

    # ---------------------------------------------------------------- checks
    def check(self) -> dict:
        """Every check that can be made before LAMMPS starts; returns what it measured."""
        tables = check_pair_tables(self.laws, pair_tangential_laws(TangentialLaw()), "table",
                                   self.table_r_min, self.table_points,
                                   self.closest_centre_distance_um)
        return {"tables": tables, "plan": self.plan.to_dict()}

    def to_dict(self) -> dict:
        return {**super().to_dict(), "plan": self.plan.to_dict()}

    # ---------------------------------------------------------------- deck
    def write_deck(self, deck_dir: Path) -> list[Path]:
        """Write the standalone deck: data files, tables, one deck per case, the loop."""
        deck_dir = Path(deck_dir)
        plan = self.plan
        values = {
            **pair_values(self.laws, pair_tangential_laws(TangentialLaw()), "table",
                          deck_dir / "tables", self.table_r_min, self.table_points),
            **record_values(APPROACH_RECORD),
            "interaction": self.interaction, "control": self.control, "skin_um": self.skin_um,
            "timestep_us": plan.timestep_us, "damping_time_us": self.damping_time_us,
            "seed": self.seed, "sample_every": plan.sample_every, "dump_every": plan.dump_every,
            "thermo_every": max(plan.n_steps // 10, 1), "n_steps": plan.n_steps,
            "normal_velocity_um_per_us": -(plan.drive_velocity_um_per_us or 0.0),
            "load_start_nN": float(self.load_start_nN), "load_end_nN": float(self.load_end_nN),
        }
        paths = []
        for case in plan.cases:
            static = case.method == "static"
            start = plan.separations_um[0] if static else self.start_separation
            closest = self.end_separation_um if self.control == "strain" else 0.0
            scene = self.scene(case.rotation_deg, case.offset_um, start)
            if plan.crop_reach_um is not None:
                scene = scene.cropped(plan.crop_reach_um, closest)
            scene.write(deck_dir / "data" / f"{case.tag}.data", title=f"clayflow {case.tag}")
            case_values = {**values, **scene.deck_values(), "data_name": case.tag,
                           "rotation_deg": case.rotation_deg, "offset_um": case.offset_um}
            if static:
                scan = self._scan_values({**case_values, "tag": case.tag})
                paths.append(write_case_deck(deck_dir, "approach_static.lmp", case.tag,
                                             {**case_values, **scan}))
            else:
                paths.append(write_case_deck(deck_dir, "approach_rotation.lmp", case.tag, case_values))
        write_loop_deck(deck_dir, self.kind, self.case_tags())
        return paths

    def _scan_values(self, values: dict) -> dict:
        h = np.asarray(self.plan.separations_um)
        steps = np.concatenate([[0.0], np.diff(h)])
        relax = self.relax_steps > 0
        # the last point prints LAMMPS's run summary (timings, neighbour pairs) to the log
        points = "\n".join(render("blocks/scan_point.lmp", {
            **values, "dx_um": float(dx), "relax_steps": self.relax_steps,
            "post": "yes" if k == steps.size - 1 else "no"}).rstrip("\n")
            for k, dx in enumerate(steps))
        return {"scan_points": points, "n_points": h.size, "relax": "on" if relax else "off",
                "relax_note": f", after {self.relax_steps} steps of damped in-plane relaxation"
                if relax else "", "thermo_every": 0}

    # ---------------------------------------------------------------- run
    watch = ("sep", "fn", "dy", "dz", "twist")

    def reporters(self, tag: str, run_dir: Path) -> list:
        """A dynamic case on a cropped fixed platelet stops before it drifts out of the crop."""
        if self.plan.crop_reach_um is None:
            return []
        case = next(c for c in self.plan.cases if c.tag == tag)
        return [CropDrift(tag, case.radius_um, self.crop_margin_um, run_dir)]


@dataclass
class CropDrift:
    """Stops a dynamic case before the driven platelet leaves the cropped region: in-plane
    drift plus the twist's arc at its rim (um) must stay within the margin."""

    tag: str
    radius_um: float
    margin_um: float
    run_dir: Path

    def report(self, step: int, total_steps: int, watched: dict) -> None:
        moved = math.hypot(watched["dy"], watched["dz"]) \
            + self.radius_um * math.radians(abs(watched["twist"]))
        if moved > self.margin_um:
            raise SimulationError(
                f"{self.tag}: the driven platelet moved {moved:.3g} um in-plane, beyond the drift "
                f"margin of the cropped fixed platelet ({self.margin_um:g} um): forces "
                "from spheres left out would be missing", run_dir=self.run_dir,
                fix="rerun with a larger crop_margin_um (--crop-margin) or without cropping (--no-crop)")
