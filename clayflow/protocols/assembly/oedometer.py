"""The oedometer: stress-controlled stages of 1-D compression, each held to equilibrium.

A walled sample (``z-walls``: periodic sides; ``walls``: side walls too) between a floor fixed
in the lab frame and a lid, a wall inside a box that does not change (so no atom is ever
remapped). The lid is servoed on the **lid stress** (the lid wall's force over the box's xy
area), not on the virial P_zz, which misses most of the walls' forces: it moves at the
engineering rate of its stage-start height

    rate = gain x (lid stress - target) / target,   capped at +- the stage's cap,

its position the integral of that rate (``fix ave/time ... ave running``; fix deform's variable
style on the box's top face let the box stall in LAMMPS 22Jul2025), so a stage relaxes at the
same relative pace whatever its target.

**Quasi-static by construction**: each stage's cap is planned from a bound on the inertial
number I = rate x d sqrt(rho_s / sigma) (d the mean platelet diameter, rho_s the platelets'
mass over their solid volume, sigma the stage's target):

    max_rate_k = inertial_max x sqrt(sigma_k / rho_s) / d,

so a stage at 16 kPa may move 5.7x faster than one at 0.5 kPa, and no stage's loading exceeds
the bound (``max_rate_per_us`` given instead: one cap for every stage, the user's choice, each
stage's I at that cap reported). ``rate_scale`` multiplies every cap and the gain: the rate
check (:mod:`clayflow.campaigns.rate_check`) reruns each stage at 0.5 and 0.98, starting it
(``start_stage``) from the state the stage before ended in: every stage writes its end state
(``raw/stage<k>.data``; with a tangential law also ``raw/stage<k>.restart``, the same state
with its springs, which a later start reads instead) and its lid position
(``raw/stage<k>.lid``). The targets
``stresses_kPa`` are loading, unloading and reloading stages in any order. Each stage is one
``run`` of at most ``stage_max_steps`` steps, ended early by ``fix halt`` once the
**equilibrium criterion** has held at ``checks`` consecutive checks, one every
``check_every`` steps:

- |lid stress - target| < ``stress_tolerance`` x target, and the same for the floor stress
  (lid and floor agree: inertia and drag carry almost nothing, the oedometer's unbalanced
  force);
- kinetic energy of the platelets (translation + rotation) < ``kinetic_ratio_max`` x target x
  solid volume (rho v^2 / (2 sigma): a squared inertial number of the velocity fluctuations);
- the **lid has stopped**: its mean rate over the last ``checks`` x ``check_every`` steps, as
  an inertial number, below ``creep_inertial_max`` (the same physical rate for the planned and
  the half-rate stages). Without it a bed that still crept, its lid stress a fraction of a
  per cent below the target and the servo pushing at a quarter of its cap, passed the first two
  (a 60-platelet bed at 20 and 50 kPa), and the same stage at half the rate crept on to a void
  ratio 1.6 % lower.

**Density scaling** (``density_scale`` S, :mod:`.base`): the caps keep the physical loading
rate, planned from the true rho_s as above, and the run takes the timestep of the S x heavier
platelets, sqrt(S) x larger: a ramp takes sqrt(S) x fewer steps (the DEM habit). Planning the
caps from the scaled density instead would divide them by sqrt(S) and cancel the gain exactly.
So the inertial number that governs the dynamics, the one with the scaled density, is sqrt(S)
x the planned bound: the analysis reports it per stage (``inertial_number_scaled``) beside the
true one. The kinetic-energy criterion measures LAMMPS's kinetic energy, that of the scaled
masses: it bounds the squared inertial number of the velocity fluctuations with the scaled
density (S rho v^2 / (2 sigma)), so at the same velocities it is S x harder to meet; it is
not relaxed by S (it asks that the heavy bed be as still, in its own dynamics, as the true
one). Measured in benchmarks/results/density_scaling.md.

A stage that reaches ``stage_max_steps`` without it is recorded as not in equilibrium
(``raw/stages.dat``: one line per stage with its first and last step and the flag, written by
LAMMPS after the stage's run). Rejected before LAMMPS starts: an empty list, a stress that is
not positive, or one above what the lid wall or the face-face contact law can carry (see
:meth:`OedometerStages.stress_capacity_kPa`).

Each stage's end state goes to ``raw/stage<k>.lammpstrj`` (its fabric) and
``raw/stage<k>.data``. No checkpoints: the deck is a sequence of runs, and the lid servo
integrates its rate from each stage's start.

**Periodic oedometer** (a ``periodic`` start, e.g. compress-iso's end state): no walls; each
stage servoes the box's z edge on the virial P_zz with rigid bodies (``fix deform/pressure``
on ``compute pressure NULL virial``, the box changed on even steps only, ``remap x``) at the
same relative law, rate = gain x (P_zz - target) / target capped at the stage's planned cap
(the gain passed to LAMMPS as gain / target, 1/(kPa us)); x and y stay (zero lateral strain),
so K0 = (P_xx + P_yy) / (2 P_zz), all three from the one virial. The equilibrium test is
|P_zz - target| < ``stress_tolerance`` x target and the kinetic criterion. Each stage ends
with one step with the box fixed (every atom back on its body) before its end state is
written; the box is in the data file, so no lid file. Sheared afterwards by
:class:`~clayflow.protocols.assembly.shear.SampleShear` (``start_stage`` too), which flat
walls would not allow: they carry no shear traction.

Stresses kPa, rates 1/us, gain 1/us, lengths um, energies fJ.
"""

from __future__ import annotations

import functools
import logging
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from clayflow.deck import render
from clayflow.engine.failures import INTERPENETRATION
from clayflow.errors import ParameterError, RunFolderError, require_positive
from clayflow.geometry.platelet import lattice_face_density
from clayflow.protocols.assembly.base import (DEFORM_EVERY, AssemblyPlan, AssemblyProtocol,
                                              StartState, stage_source)
from clayflow.protocols.assembly.compress import LidOnBed
from clayflow.protocols.assembly.records import (LATERAL_WALL_RECORD, OEDOMETER_RECORD,
                                                 TARGET_RECORD, WALL_RECORD)
from clayflow.protocols.assembly.settle import WALL_EPSILON_FJ_PER_UM2

#: the default stages (kPa): loading to 16, unloading to an eighth of it, reloading
OEDOMETER_STRESSES_KPA = (1.0, 2.0, 4.0, 8.0, 16.0, 8.0, 4.0, 2.0, 4.0, 8.0, 16.0)
#: the share of a full layer's wall capacity a lid may be asked for: with epsilon 10 fJ/um^2
#: a sphere went through a wall at 32 kPa, 4.3 % of the 739 kPa a full layer of face spheres
#: pressed to the wall plane would carry; with epsilon 50, 200 platelets, as the 100 kPa stage
#: began, 2.7 % of 3700 kPa (benchmarks/results/oedometer_large.md); with epsilon 150, 60
#: platelets with stiff edge cores, at a lid stress of 188 kPa, 1.7 % of 11 100 kPa: 1.5 %
WALL_LOAD_FRACTION = 0.015
#: edge contacts: a platelet's share of the lid stress (stress x its mean face area) in units
#: of what one edge sphere pair carries at the table's inner end. Beds of the default laws
#: (0.563 nN a pair) pushed an edge pair through the table's end at 2.2 and 4.0 pairs (200
#: platelets at 20 kPa, half rate; 60 platelets at 37 kPa), and one with a 4x edge core (2.26
#: nN) carried 5.0 (docs/assembly.md, "Edge contacts"): warned above the first, refused above
#: this much more than any bed carried
EDGE_PAIRS_WARNED = 2.0
EDGE_PAIRS_REFUSED = 8.0
#: room above the lid's start for it to rise on unloading, a fraction of its start height
LID_RISE = 0.5
#: the inertial number a stage's loading may reach (rate x d sqrt(rho_s / sigma_target)).
#: Measured with the rate check on a 30-platelet bed (benchmarks/results/oedometer_rate.md),
#: whose lid moved at half the planned rate (a sample count, fixed since): halving the rate
#: from I = 0.01 changed K0 by up to 0.6, from 0.005 by at most 0.08 on the unloading and
#: reloading stages, and from 0.0025 no less than from 0.005 (the bed's own path then
#: dominates), so 0.005; dense granular flow is quasi-static below about 1e-3 with the grain
#: size for d (GDR MiDi 2004), and d here is the platelet diameter, 5x its thickness
INERTIAL_NUMBER_MAX = 0.005
#: the lid's mean rate over the equilibrium checks' window, as an inertial number, below which
#: a stage may end (module docstring: the bed no longer creeps); measured in docs/assembly.md
CREEP_INERTIAL_MAX = 1e-4
#: the rate check (clayflow.campaigns.rate_check): a stage passes when its reruns at 0.5 and
#: at 0.98 x the planned rates end at void ratios at most this volumetric strain apart,
#: |e_half - e_near| / (1 + e_near)
RATE_CHECK_TOLERANCE = 0.005
#: the share of the lid stress error one lid step may close against the lid's wall springs (a
#: step that closes more overshoots; at 2 and above the servo flips sign every step)
SERVO_STEP_FRACTION = 0.5
#: snapshots over the longest run the stages can take (when dump_every is not given)
SNAPSHOTS_PER_RUN = 20
#: what a stage after the first removes of the one before (the last stage's servo is removed
#: by the finishing block)
UNFIX_PREVIOUS = ("unfix           halt\nunfix           okwin\nunfix           ratewin\n"
                  "unfix           load\n")


_log = logging.getLogger("clayflow")


def edge_core_fix(laws: dict, pairs_at_max_stress: float) -> str:
    """How to give the edge contacts the capacity the largest stage needs: each edge law's
    contact stiffness scaled by pairs / EDGE_PAIRS_WARNED (a linear core's capacity grows with
    it), or a stiffer core for laws without one. Not a guarantee: a 100-platelet bed with the
    cores this asked for (2.0 pairs' worth at 100 kPa) still failed near 90 kPa, a collapse
    pushing one edge-edge pair through, and so did it with a 85 kPa stage before the 100
    (docs/assembly.md)."""
    scale = max(pairs_at_max_stress / EDGE_PAIRS_WARNED, 1.0)
    options = []
    for name in ("edge-face", "edge-edge"):
        k = getattr(laws[name], "contact_stiffness", None)
        if k is None:
            return ("give the edge laws a stiffer contact core, or stop at a lower stress (a "
                    "stiffer core lowers the plan's timestep)")
        options.append(f"--{name}-param contact_stiffness_nN_per_um={math.ceil(k * scale)}")
    return (f"stiffen the edge laws' contact core ({' '.join(options)}, {scale:.2g}x theirs; "
            f"the plan's timestep falls as 1/sqrt of it; at that load a collapse can still "
            f"push one edge pair through, docs/assembly.md), or stop at a lower stress")


def pair_capacity_nN(law, r_min_um: float) -> float:
    """The largest repulsive force (nN) of one sphere pair between ``r_min_um`` (the table's
    inner end) and the cutoff: what the pair carries before LAMMPS stops on the table's end.

    >>> from clayflow.laws import BarrierWellLaw
    >>> round(pair_capacity_nN(BarrierWellLaw(), 0.02), 3)
    0.563
    """
    return float(np.max(law.force(np.linspace(r_min_um, law.cutoff_um, 2001))))


def face_contact_pressure_kPa(law, face_density_per_um2: float, r_min_um: float) -> float:
    """The largest face-on pressure the law can give (kPa): p(D) = 2 pi n^2 D Phi(D) between
    two parallel sheets of n spheres per um^2 at mid-plane distance D (Phi with Phi(rc) = 0,
    DESIGN.md), over D from ``r_min_um`` (the table's inner end) to the cutoff.

    >>> from clayflow.laws import BarrierWellLaw
    >>> round(face_contact_pressure_kPa(BarrierWellLaw(), 1847.52, 0.02))
    2879
    """
    n = 2001
    best = 0.0
    for k in range(n):
        d = r_min_um + (law.cutoff_um - r_min_um) * k / (n - 1)
        best = max(best, 2.0 * math.pi * face_density_per_um2 ** 2 * d * float(law.energy(d)))
    return best


@dataclass(frozen=True)
class OedometerStages(LidOnBed, AssemblyProtocol):
    """Oedometer stages on a walled assembly (module docstring; stresses kPa, gain and rates
    1/us, wall epsilon fJ/um^2, lengths um).

    Loop order of ``run``: check (stresses against the wall and contact capacity); write the
    deck (the lid start from the start state's top sphere, one run per stage); run it; analyse
    (per stage: void ratio, lid, floor and side stresses, K0, steps, equilibrium, inertial
    number; Cc, Cs, fabric).
    """

    stresses_kPa: tuple = OEDOMETER_STRESSES_KPA
    stage_max_steps: int = 100000
    check_every: int = 100
    checks: int = 5
    stress_tolerance: float = 0.02
    kinetic_ratio_max: float = 1e-4
    creep_inertial_max: float = CREEP_INERTIAL_MAX
    gain_per_us: float = 2.0
    max_rate_per_us: float | None = None  # None: planned per stage from inertial_max
    inertial_max: float = INERTIAL_NUMBER_MAX
    rate_scale: float = 1.0  # multiplies every rate cap and the gain (the rate check: 0.5)
    start_stage: int | None = None  # start from this stage's end state of the source oedometer
    lid_gap_um: float = 0.005
    wall_epsilon_fJ_per_um2: float = WALL_EPSILON_FJ_PER_UM2
    n_steps: int = 0  # set from the stages: len(stresses_kPa) x stage_max_steps, the most they take

    kind = "assembly-oedometer"
    boundaries = ("z-walls", "walls", "periodic")
    finish = "static"
    resumable = False

    @property
    def periodic(self) -> bool:
        """A periodic oedometer: the box's z edge servoed on the virial (module docstring)."""
        return self.boundary == "periodic"

    @property
    def prepare(self) -> str:
        return "none" if self.periodic else "oedometer"

    @property
    def load(self) -> str:
        return "oedometer_periodic" if self.periodic else "oedometer"

    def __post_init__(self):
        if isinstance(self.stresses_kPa, list):
            object.__setattr__(self, "stresses_kPa", tuple(self.stresses_kPa))
        if isinstance(self.stresses_kPa, tuple) and isinstance(self.stage_max_steps, int):
            most = len(self.stresses_kPa) * self.stage_max_steps
            if self.n_steps not in (0, most):
                raise ParameterError("n_steps", self.n_steps, f"0 or {most}: the stages set it "
                                     "(stresses x stage_max_steps)")
            object.__setattr__(self, "n_steps", most)
        super().__post_init__()

    @property
    def max_steps(self) -> int:
        """The most steps the stages can take (record, snapshot intervals follow from it)."""
        return self.n_steps

    @property
    def title(self) -> str:
        if self.periodic:
            return ("periodic oedometer (z edge servoed on the virial P_zz, x and y fixed): "
                    "stages " + ", ".join(f"{s:g}" for s in self.stresses_kPa)
                    + f" kPa, each to equilibrium or {self.stage_max_steps} steps")
        lateral = "side walls" if self.walls == "all" else "periodic sides"
        return (f"oedometer ({lateral}): lid stress stages "
                + ", ".join(f"{s:g}" for s in self.stresses_kPa)
                + f" kPa, each to equilibrium or {self.stage_max_steps} steps")

    def stress_capacity_kPa(self) -> dict:
        """What the lid and the contacts can carry (kPa), and why: the lid wall (stiffness 2
        epsilon, acting over one sphere radius) pressing a full layer of face spheres to its
        plane, times WALL_LOAD_FRACTION; the face-face law's largest face-on pressure (a
        necessary bound: a bed carries the stress on a fraction of its area). A periodic
        oedometer has no wall: its limit is the contacts'."""
        n_face = lattice_face_density(self.start.summary["spacing_um"])
        radius = 0.5 * self.start.summary["thickness_um"]
        wall = (math.inf if self.periodic else
                WALL_LOAD_FRACTION * 2.0 * self.wall_epsilon_fJ_per_um2 * radius * n_face)
        contact = face_contact_pressure_kPa(self.law, n_face, self.table_r_min)
        edge = self.edge_capacity()
        return {"wall_kPa": wall, "contact_kPa": contact,
                "edge_refused_kPa": edge["refused_kPa"],
                "limit_kPa": min(wall, contact, edge["refused_kPa"]), "edge": edge}

    def edge_capacity(self) -> dict:
        """What an edge contact carries (module constants EDGE_PAIRS_*): the weakest edge
        law's largest repulsive force between the table's inner end and its cutoff (nN, one
        sphere pair), and the lid stresses (kPa) at which a platelet of the mean face area
        bears EDGE_PAIRS_WARNED and EDGE_PAIRS_REFUSED such pairs' worth."""
        summary = self.start.summary
        if "nominal_solid_volume_um3" in summary:
            area = summary["nominal_solid_volume_um3"] / (summary["n_platelets"]
                                                           * summary["thickness_um"])
        else:  # builds from before it was recorded: the hexagon of the mean diameter
            area = 3.0 * math.sqrt(3.0) / 8.0 * summary["diameter_um_min_mean_max"][1] ** 2
        pairs = {name: pair_capacity_nN(self.laws[name], self.table_r_min)
                 for name in ("edge-face", "edge-edge")}
        weakest = min(pairs, key=pairs.get)
        per_kPa = area / pairs[weakest]  # pairs' worth per kPa of lid stress
        return {"pair_capacity_nN": pairs, "weakest": weakest, "mean_face_area_um2": area,
                "warned_kPa": EDGE_PAIRS_WARNED / per_kPa,
                "refused_kPa": EDGE_PAIRS_REFUSED / per_kPa,
                "pairs_at_max_stress": max(self.stresses_kPa) * per_kPa}

    def edge_warning(self) -> str | None:
        """A line when the largest stage loads the edge contacts past EDGE_PAIRS_WARNED."""
        edge = self.edge_capacity()
        if edge["pairs_at_max_stress"] <= EDGE_PAIRS_WARNED:
            return None
        return (f"edge contacts: at {max(self.stresses_kPa):g} kPa a platelet of the mean face "
                f"area {edge['mean_face_area_um2']:.3g} um^2 bears "
                f"{edge['pairs_at_max_stress']:.1f} times what one {edge['weakest']} sphere "
                f"pair carries ({edge['pair_capacity_nN'][edge['weakest']]:.3g} nN at the "
                f"table's inner end); beds have pushed an edge pair through the table's end "
                f"from about {EDGE_PAIRS_WARNED:g} pairs' worth ({edge['warned_kPa']:.3g} kPa "
                f"here): "
                f"{edge_core_fix(self.laws, edge['pairs_at_max_stress'])}")

    def check(self) -> dict:
        """The base checks, and the edge contacts' capacity (a line on stderr when the
        largest stage loads them past EDGE_PAIRS_WARNED)."""
        checked = super().check()
        warning = self.edge_warning()
        if warning:
            _log.warning("clayflow: %s", warning)
        return {**checked, "edge_contacts": {**self.edge_capacity(), "warning": warning}}

    def failure_fix(self, cause: str) -> str | None:
        """Platelets pushed through each other in a stage: past the edge contacts' capacity
        (EDGE_PAIRS_WARNED) a stiffer edge core, else a lower inertial bound."""
        if cause != INTERPENETRATION:
            return super().failure_fix(cause)
        edge = self.edge_capacity()
        slower = (f"lower the inertial bound (--inertial-max, now {self.inertial_max:g}) or "
                  "the stage increments")
        if edge["pairs_at_max_stress"] > EDGE_PAIRS_WARNED:
            return (f"the largest stage loads a platelet with {edge['pairs_at_max_stress']:.1f} "
                    f"times what one {edge['weakest']} sphere pair carries: "
                    f"{edge_core_fix(self.laws, edge['pairs_at_max_stress'])}; or {slower}")
        return f"a stage pushed platelets through each other: {slower}"

    def check_parameters(self) -> None:
        stresses = self.stresses_kPa
        if not (isinstance(stresses, (tuple, list)) and len(stresses) >= 1):
            raise ParameterError("stresses_kPa", stresses, "a non-empty list of lid stresses, kPa")
        for s in stresses:
            require_positive("stresses_kPa", s)
        capacity = self.stress_capacity_kPa()
        if max(stresses) > capacity["limit_kPa"]:
            raise ParameterError(
                "stresses_kPa", max(stresses),
                f"at most {capacity['limit_kPa']:.4g} kPa: the lid wall carries about "
                f"{capacity['wall_kPa']:.4g} kPa (raise wall_epsilon_fJ_per_um2), the "
                f"face-face law at most {capacity['contact_kPa']:.4g} kPa face on, and the edge "
                f"contacts about {capacity['edge_refused_kPa']:.4g} kPa "
                f"({EDGE_PAIRS_REFUSED:g} {capacity['edge']['weakest']} sphere pairs' worth "
                f"of {capacity['edge']['pair_capacity_nN'][capacity['edge']['weakest']]:.3g} "
                f"nN on a platelet of {capacity['edge']['mean_face_area_um2']:.3g} um^2: "
                f"{edge_core_fix(self.laws, capacity['edge']['pairs_at_max_stress'])})")
        for name in ("stage_max_steps", "check_every", "checks"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value > 0):
                raise ParameterError(name, value, "an integer > 0")
        if self.stage_max_steps % self.check_every:
            raise ParameterError("stage_max_steps", self.stage_max_steps,
                                 f"a multiple of check_every ({self.check_every})")
        if self.checks * self.check_every > self.stage_max_steps:
            raise ParameterError("checks", self.checks, f"at most stage_max_steps / check_every "
                                 f"({self.stage_max_steps // self.check_every})")
        if self.record_every is not None and self.record_every != self.check_every:
            raise ParameterError("record_every", self.record_every,
                                 f"None or check_every ({self.check_every}): a row at every check")
        if self.checkpoint_every:
            raise ParameterError("checkpoint_every", self.checkpoint_every,
                                 "0 or None: oedometer stages write no checkpoints")
        if not 0.0 < self.stress_tolerance < 1.0:
            raise ParameterError("stress_tolerance", self.stress_tolerance, "a fraction in (0, 1)")
        for name in ("kinetic_ratio_max", "creep_inertial_max", "gain_per_us", "inertial_max",
                     "rate_scale",
                     "lid_gap_um", "wall_epsilon_fJ_per_um2"):
            require_positive(name, getattr(self, name))
        if self.max_rate_per_us is not None:
            require_positive("max_rate_per_us", self.max_rate_per_us)

    @functools.cached_property
    def start(self) -> StartState:
        """The source's final state, or with ``start_stage`` k the end state of stage k of the
        source oedometer run (``raw/stage<k>.data``, or ``stage<k>.restart`` with the springs
        where the run wrote one; its lid where that stage left it)."""
        if self.start_stage is None:
            return AssemblyProtocol.start.func(self)
        return stage_source(self.source, self.start_stage)

    @property
    def lid_start_um(self) -> float:
        """Where the lid starts (um): above the start state's top sphere (LidOnBed), or with
        ``start_stage`` where that stage left it."""
        if self.start_stage is None:
            return LidOnBed.lid_start_um.fget(self)
        path = Path(self.source) / "raw" / f"stage{self.start_stage}.lid"
        try:
            return float(path.read_text().split()[0])
        except (OSError, ValueError, IndexError):
            raise RunFolderError(f"{path} does not hold the lid position of stage "
                                 f"{self.start_stage}: an oedometer run from before stages "
                                 "recorded it; rerun it") from None

    def stage_rate_caps(self) -> list[float]:
        """Each stage's lid rate cap (1/us): ``max_rate_per_us`` for every stage when given,
        else the rate at which the stage's inertial number is ``inertial_max``; times
        ``rate_scale``."""
        if self.max_rate_per_us is not None:
            return [self.max_rate_per_us * self.rate_scale for _ in self.stresses_kPa]
        return [self.rate_at_inertial_number(self.rate_scale * self.inertial_max, s)
                for s in self.stresses_kPa]

    def stage_still_rates(self) -> list[float]:
        """Each stage's creep bound (1/us): the lid rate at which its inertial number is
        ``creep_inertial_max``, not scaled by ``rate_scale`` (the rate check's half-rate stages
        must stop as still as the planned ones)."""
        return [self.rate_at_inertial_number(self.creep_inertial_max, s)
                for s in self.stresses_kPa]

    def rate_cap_reason(self) -> str:
        caps = self.stage_rate_caps()
        if self.max_rate_per_us is not None:
            worst = max(self.inertial_number(c, s) for c, s in zip(caps, self.stresses_kPa))
            why = (f"{self.max_rate_per_us:g} /us for every stage (given), so the stages' "
                   f"loading reaches I up to {worst:.3g}")
        else:
            why = (f"planned per stage for an inertial number of at most {self.inertial_max:g} "
                   f"(rate x d sqrt(rho_s / target)): {min(caps):.3g} to {max(caps):.3g} /us")
        if self.rate_scale != 1.0:
            why += f", then scaled by {self.rate_scale:g} with the gain (the rate check)"
        if self.density_scale != 1.0:
            worst = max(self.inertial_number(c, s, scaled=True)
                        for c, s in zip(caps, self.stresses_kPa))
            why += (f"; the caps keep the physical loading rate under density_scale "
                    f"{self.density_scale:g} (planned from the true density: the larger "
                    f"timestep is the gain), so with the scaled density the stages' I reaches "
                    f"{worst:.3g}, sqrt(S) x the true one's, and the kinetic-energy criterion "
                    "measures the scaled masses' energy")
        return why

    @functools.cached_property
    def plan(self) -> AssemblyPlan:
        """The assembly plan, with a record row at every check, snapshots every
        ``dump_every`` steps (default: about 20 over the longest the stages can take) and no
        checkpoints."""
        plan = AssemblyProtocol.plan.func(self)
        dump = (self.dump_every if self.dump_every is not None
                else max(2, 2 * round(self.max_steps / SNAPSHOTS_PER_RUN / 2)))
        reasons = {**plan.reasons, "checkpoints": "none (oedometer stages: one run per stage)",
                   "lid_rate_caps": self.rate_cap_reason(),
                   "record": f"a row at every equilibrium check ({self.check_every} steps)"}
        return replace(plan, record_every=self.check_every, dump_every=dump, checkpoint_every=0,
                       checkpoint_first=1, thermo_every=self.thermo_every or 10 * self.check_every,
                       reasons=reasons)

    def drive_speeds(self) -> dict:
        """The lid wall at the largest stage rate cap, max_rate x H (um/us); the box does not
        change. Periodic: the z faces at the largest cap, max_rate x lz."""
        if self.periodic:
            return {"z faces at the largest rate cap": max(self.stage_rate_caps())
                    * self.start.summary["box_um"][2]}
        return {"lid at its rate cap": max(self.stage_rate_caps()) * self.lid_height_um}

    def record(self):
        if self.periodic:
            return super().record() + TARGET_RECORD + OEDOMETER_RECORD
        lateral = LATERAL_WALL_RECORD if self.walls == "all" else []
        return super().record() + WALL_RECORD + lateral + TARGET_RECORD + OEDOMETER_RECORD

    def stage_blocks(self) -> str:
        """The stages' deck lines, one rendered block per stage."""
        caps, still = self.stage_rate_caps(), self.stage_still_rates()
        if self.periodic:
            return "\n".join(render("assembly/blocks/oedometer_periodic_stage.lmp", {
                "stage": k, "target_kPa": float(s), "max_rate_per_us": float(caps[k]),
                "still_rate_per_us": float(still[k]),
                "box_gain": float(self.gain_per_us * self.rate_scale / s),
                "lammps_gain": float(DEFORM_EVERY * self.gain_per_us * self.rate_scale / s),
                "lammps_max_rate": float(DEFORM_EVERY * caps[k]),
                "stage_max_steps": self.stage_max_steps, "deform_every": DEFORM_EVERY,
                "check_every": self.check_every, "checks": self.checks,
                "min_steps": self.checks * self.check_every,
                "stage_springs": self.springs_restart(f"stage{k}"),
            }).rstrip("\n") for k, s in enumerate(self.stresses_kPa))
        return "\n".join(render("assembly/blocks/oedometer_stage.lmp", {
            "stage": k, "target_kPa": float(s), "max_rate_per_us": float(caps[k]),
            "still_rate_per_us": float(still[k]),
            "stage_max_steps": self.stage_max_steps,
            "check_every": self.check_every, "checks": self.checks,
            "min_steps": self.checks * self.check_every,
            "unfix_previous": "" if k == 0 else UNFIX_PREVIOUS,
            "stage_springs": self.springs_restart(f"stage{k}"),
        }).rstrip("\n") for k, s in enumerate(self.stresses_kPa))

    def deck_values(self) -> dict:
        common = {"gain": float(self.gain_per_us * self.rate_scale),
                  "first_max_rate_per_us": float(self.stage_rate_caps()[0]),
                  "stress_tolerance": float(self.stress_tolerance),
                  "kinetic_ratio_max": float(self.kinetic_ratio_max),
                  "creep_inertial_max": float(self.creep_inertial_max),
                  "first_target_kPa": float(self.stresses_kPa[0]),
                  "stage_blocks": self.stage_blocks(), "run": "stages", "halt": "stages"}
        if self.periodic:
            return common
        return {"wall_epsilon_fJ_per_um2": self.wall_epsilon_fJ_per_um2, "lid_gap_um": self.lid_gap_um,
                "wall_spring_nN_per_um": 2.0 * self.wall_epsilon_fJ_per_um2,
                "servo_step_fraction": SERVO_STEP_FRACTION,
                "lid_start_um": self.lid_start_um, "lid_height_um": self.lid_height_um,
                "box_bottom_um": self.start.summary["floor_z_um"] - self.lid_height_um,
                "box_top_um": self.lid_start_um + LID_RISE * self.lid_height_um,
                "lid_position": f"{self.lid_start_um:.12g}",
                "gain": float(self.gain_per_us * self.rate_scale),
                "first_max_rate_per_us": float(self.stage_rate_caps()[0]),
                "stress_tolerance": float(self.stress_tolerance),
                "kinetic_ratio_max": float(self.kinetic_ratio_max),
                "creep_inertial_max": float(self.creep_inertial_max),
                "first_target_kPa": float(self.stresses_kPa[0]),
                "stage_blocks": self.stage_blocks(), "run": "stages", "halt": "stages"}
