"""Shear of two parallel platelets under a constant normal load (paper Fig. 6a, 8b).

The large platelet is fixed; the small one lies parallel on it, carries a constant normal load
(load control along x) and is sheared along y at a fixed velocity (strain control), free in z
and in twist about x, with a drag on its free motion. A shear direction at angle theta to the
platelets' lattice axes is obtained by turning both platelets by -theta (the drive stays along
y). Each load first settles, then shears; the maximum tangential force per load gives the
strength envelope, whose slope is mu_p.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from clayflow.deck import pair_values, write_case_deck, write_loop_deck
from clayflow.errors import ParameterError, require_positive
from clayflow.geometry import PlateletSpec, build_platelet
from clayflow.laws import BarrierWellLaw, SphereLaw, TangentialLaw, check_pair_tables
from clayflow.laws.continuum import sheet_force
from clayflow.store import load_tag
from clayflow.scenes import face_face
from clayflow.protocols.backend import TangentialPairs, check_backend_name, plugin_file
from clayflow.protocols.pair.base import TwoPlatelets
from clayflow.protocols.pair.records import SHEAR_RECORD
from clayflow.deck import record_values
from clayflow.protocols.timestep import choose_timestep, stiffest_mode, tangential_spring

DEFAULT_LOADS_NN = (-10.0, 0.0, 10.0, 20.0, 40.0)
#: the shear velocity (um/us) of the paper study, quasi-static for the default scene
#: (mu_p unchanged to 1e-3 at half of it: benchmarks/results/shear_directions.md)
DEFAULT_SHEAR_VELOCITY_UM_PER_US = 0.1
#: settling time under the load before shearing (us): 50 drag times at the default drag (the
#: default scene's separation is settled to 1e-7 um after 0.056 us at every load)
DEFAULT_SETTLE_TIME_US = 0.1
#: planned travel: this many corrugation periods (sphere spacings of the fixed platelet), or
#: MOBILISATION_FACTOR x the slip distance of the stiffest-loaded Coulomb spring if longer
PLANNED_PERIODS = 2
MOBILISATION_FACTOR = 4.0
#: travel of an unlimited spring, whose strength grows with the travel (so the travel is part
#: of the result): the four spacings every earlier study used
SPRING_TRAVEL_UM = 0.1
#: the deepest the load may push the platelets (um); the fixed platelet is cropped for it
CLOSEST_SEPARATION_UM = -0.01


@dataclass(frozen=True)
class ShearProtocol(TangentialPairs, TwoPlatelets):
    """Parameters of the shear protocol (lengths um, time us, forces nN, angles deg).

    Loop order of ``run``: check everything (laws, tables, loads against the attraction the
    platelets can hold, shear travel, the tangential backend); write every load's deck; run
    each load in-process (settle, then shear), streaming ``forces.dat``; analyse curves,
    envelope and mu_p. ``tangential`` is the face-face tangential law; ``edge_face_tangential``
    and ``edge_edge_tangential`` default to it. ``tangential_backend``: ``auto`` (the plugin
    wherever granular is not the paper's law exactly), ``granular`` or ``plugin``
    (:mod:`clayflow.protocols.backend`); the statepoint records the one used and why.
    """

    big: PlateletSpec = field(default_factory=lambda: PlateletSpec(diameter_um=2.0, seed=1))
    small: PlateletSpec = field(default_factory=lambda: PlateletSpec(diameter_um=1.0, seed=2))
    law: SphereLaw = field(default_factory=BarrierWellLaw)
    tangential: TangentialLaw = field(default_factory=TangentialLaw)
    edge_face_law: SphereLaw | None = None
    edge_edge_law: SphereLaw | None = None
    edge_face_tangential: TangentialLaw | None = None
    edge_edge_tangential: TangentialLaw | None = None
    tangential_backend: str = "auto"
    loads_nN: tuple = DEFAULT_LOADS_NN
    direction_deg: float = 0.0  # the small platelet's own rotation_deg turns it against the large
    start_separation_um: float = 0.002
    shear_travel_um: float | None = None  # None: planned (travel_um)
    shear_velocity_um_per_us: float = DEFAULT_SHEAR_VELOCITY_UM_PER_US
    settle_time_us: float = DEFAULT_SETTLE_TIME_US
    settle_steps: int | None = None  # None: settle_time_us / timestep
    shear_steps: int | None = None  # None: shear_travel_um / (velocity * timestep)
    timestep_us: float | None = None  # None: from the stiffest mode, tangential spring included
    damping_time_us: float = 0.002
    sample_every: int | None = None  # None: about 400 samples per load
    crop: bool = True
    crop_margin_um: float = 0.05
    table_points: int = 4000
    skin_um: float = 0.005
    seed: int = 12345

    kind = "shear"

    def __post_init__(self):
        self.check_same_thickness()
        check_backend_name(self.tangential_backend)
        if not self.loads_nN or not all(math.isfinite(float(x)) for x in self.loads_nN):
            raise ParameterError("loads_nN", self.loads_nN, "a non-empty list of finite loads in nN")
        if len({load_tag(float(x)) for x in self.loads_nN}) != len(self.loads_nN):
            raise ParameterError("loads_nN", self.loads_nN, "distinct loads (1e-3 nN apart)")
        for name in ("settle_steps", "shear_steps", "sample_every"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, int) and value > 0):
                raise ParameterError(name, value, "an integer > 0")
        for name in ("damping_time_us", "skin_um", "shear_velocity_um_per_us",
                     "settle_time_us", "crop_margin_um"):
            require_positive(name, getattr(self, name))
        for name in ("timestep_us", "shear_travel_um"):
            if getattr(self, name) is not None:
                require_positive(name, getattr(self, name))
        if self.travel_um < self.big.spacing_um:
            raise ParameterError("shear_travel_um", self.travel_um,
                                 f">= one sphere spacing ({self.big.spacing_um} um), or the shear "
                                 "samples a single lattice cell")
        room = (self.big.diameter_um * math.sqrt(3) / 4 - self.small.diameter_um / 2
                - self.max_cutoff_um)
        if self.travel_um > room:
            what = "" if self.shear_travel_um is not None else " (planned from the slip distance: give a travel or a stiffer k_t)"
            raise ParameterError("shear_travel_um", self.travel_um,
                                 f"<= {room:.4g} um, so the small platelet stays inside the large "
                                 f"one's face (no rim effects){what}")
        if not (-0.5 * self.thickness_um < self.start_separation_um
                < self.max_cutoff_um - self.thickness_um):
            raise ParameterError("start_separation_um", self.start_separation_um,
                                 "inside the law's range and > -thickness/2")
        if not math.isfinite(self.direction_deg):
            raise ParameterError("direction_deg", self.direction_deg, "a finite angle in degrees")
        hold = self.attraction_estimate_nN()
        for load in self.loads_nN:
            if load < 0 and -load >= 0.9 * hold:
                raise ParameterError("loads_nN", load,
                                     f"tensile loads smaller than 90 % of the attraction the "
                                     f"platelets can hold (about {hold:.3g} nN, continuum "
                                     "estimate), or the load pulls the platelets apart")

    # ---------------------------------------------------------------- derived

    @property
    def travel_um(self) -> float:
        """The shear travel (um): the given one, or planned (``travel_plan``)."""
        return self.travel_plan["travel_um"]

    @functools.cached_property
    def travel_plan(self) -> dict:
        """The shear travel (um) and why. Planned: the shortest that spans whole corrugation
        periods (PLANNED_PERIODS sphere spacings of the fixed platelet) and mobilises the peak
        (MOBILISATION_FACTOR x the slip distance (F_s0 + mu_s F_N) / k_t of a Coulomb spring at
        the deepest separation the load may reach); an unlimited spring keeps SPRING_TRAVEL_UM,
        since its strength grows with the travel."""
        if self.shear_travel_um is not None:
            return {"travel_um": float(self.shear_travel_um), "reason": "given"}
        laws, tangential = self.laws, self.tangential_laws
        if any(t.kind == "spring" for t in tangential.values()):
            return {"travel_um": SPRING_TRAVEL_UM,
                    "reason": "an unlimited spring: its strength grows with the travel, so the "
                              f"study's {SPRING_TRAVEL_UM:g} um is kept"}
        periods = PLANNED_PERIODS * self.big.spacing_um
        closest = self.thickness_um + CLOSEST_SEPARATION_UM
        slips = [(t.offset_nN + t.mu_s * max(float(laws[p].force(closest)), 0.0))
                 / t.stiffness_nN_per_um for p, t in tangential.items() if t.kind == "coulomb"]
        slip = max(slips, default=0.0)
        travel = max(periods, MOBILISATION_FACTOR * slip)
        return {"travel_um": travel, "periods_um": periods, "slip_distance_um": slip,
                "reason": f"planned: max({PLANNED_PERIODS} sphere spacings = {periods:.4g} um, "
                          f"{MOBILISATION_FACTOR:g} x the Coulomb slip distance {slip:.3g} um)"}

    @functools.cached_property
    def timing(self) -> dict:
        """Timestep, step counts and velocity (us, um/us), resolved, with the timestep record."""
        small = build_platelet(self.small)
        n_big = build_platelet(self.big).sphere_density_per_um2
        closest = self.thickness_um + CLOSEST_SEPARATION_UM
        k_t, reach = tangential_spring(self.laws, self.tangential_laws, self.backend.backend,
                                       closest)
        mode = stiffest_mode(self.laws, n_big, closest, self.table_r_min, self.table_points,
                             k_t, reach)
        dt, record = choose_timestep(mode, small.sphere_mass_pg, self.timestep_us)
        shear_steps = self.shear_steps or max(int(math.ceil(
            self.travel_um / (self.shear_velocity_um_per_us * dt))), 10)
        settle = self.settle_steps or max(int(math.ceil(self.settle_time_us / dt)), 10)
        return {"timestep_us": dt, "timestep": record, "shear_steps": shear_steps,
                "settle_steps": settle,
                "shear_velocity_um_per_us": self.travel_um / (shear_steps * dt),
                "travel": self.travel_plan,
                "sample_every": self.sample_every or max((settle + shear_steps) // 400, 1)}

    @property
    def shear_velocity(self) -> float:
        """The imposed tangential velocity (um/us)."""
        return self.timing["shear_velocity_um_per_us"]

    @property
    def table_r_min(self) -> float:
        return 0.5 * self.thickness_um

    def attraction_estimate_nN(self) -> float:
        """Largest pull-off force the platelets can hold (nN, positive), continuum estimate.

        Each small-platelet sphere sees the large platelet as a sheet of its sphere density:
        F(D) = N_small * 2 pi n_big D E(D); the estimate is -min F over D.
        """
        n_big = build_platelet(self.big).sphere_density_per_um2
        n_small = build_platelet(self.small).n_spheres
        d = np.linspace(self.thickness_um, self.law.cutoff_um, 2000)  # face-face law only
        force = n_small * sheet_force(self.law, d, n_big)
        return float(max(-force.min(), 0.0))

    def check(self) -> dict:
        """Checks before LAMMPS starts: the backend, the tables it reads, the timestep."""
        backend = self.backend
        tables = check_pair_tables(self.laws, self.tangential_laws, backend.backend,
                                   self.table_r_min, self.table_points, None)
        return {"tables": tables, "timing": self.timing, "backend": backend.to_dict(),
                "attraction_estimate_nN": self.attraction_estimate_nN()}

    def to_dict(self) -> dict:
        return {**super().to_dict(), "timing": self.timing}

    def resolved(self) -> dict:
        """The tangential backend this machine uses, and why (not part of the id)."""
        return {"backend": self.backend.to_dict()}

    def case_tags(self) -> list[str]:
        return [load_tag(float(x)) for x in self.loads_nN]

    # ---------------------------------------------------------------- deck
    def scene(self):
        """The pair scene every load starts from: both platelets turned so that the shear
        runs along y at ``direction_deg`` to their lattices, cropped as run."""
        big = replace(self.big, rotation_deg=self.big.rotation_deg - self.direction_deg)
        small = replace(self.small, rotation_deg=self.small.rotation_deg - self.direction_deg)
        scene = face_face(big, small, self.start_separation_um)
        if self.crop:
            scene = scene.cropped(self.max_cutoff_um + self.skin_um + self.crop_margin_um,
                                  CLOSEST_SEPARATION_UM, shear_path_um=self.travel_um)
        return scene

    def write_deck(self, deck_dir) -> list[Path]:
        """Standalone deck: one data file and deck per load, the tables, the loop deck."""
        deck_dir = Path(deck_dir)
        scene = self.scene()
        scene.write(deck_dir / "data" / "shear.data", title="clayflow shear scene")
        timing = self.timing
        values = {
            **pair_values(self.laws, self.tangential_laws, self.backend.backend,
                          deck_dir / "tables", self.table_r_min, self.table_points,
                          masses={"big": scene.big.sphere_mass_pg, "small": scene.small.sphere_mass_pg},
                          plugin_file=plugin_file(self.backend, deck_dir)),
            **record_values(SHEAR_RECORD), **scene.deck_values(),
            "data_name": "shear", "skin_um": self.skin_um,
            "timestep_us": timing["timestep_us"], "damping_time_us": self.damping_time_us,
            "seed": self.seed, "sample_every": timing["sample_every"],
            "thermo_every": max((timing["settle_steps"] + timing["shear_steps"]) // 10, 1),
            "settle_steps": timing["settle_steps"], "shear_steps": timing["shear_steps"],
            "shear_velocity_um_per_us": timing["shear_velocity_um_per_us"],
            "direction_deg": float(self.direction_deg),
        }
        paths = [write_case_deck(deck_dir, "shear_load.lmp", tag, {**values, "load_nN": float(load)})
                 for load, tag in zip(self.loads_nN, self.case_tags())]
        write_loop_deck(deck_dir, self.kind, self.case_tags())
        return paths
