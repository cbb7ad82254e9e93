"""The planned neighbour skin of an assembly stage, from its expected displacement per step.

The deck asks LAMMPS to check every step (``neigh_modify every 1 delay 0 check yes``): the list
is rebuilt once some sphere has moved more than ``trigger`` since the last build, where, on a
box that changes, ``trigger = (skin - shift_lo - shift_hi) / 2`` with the shifts of the two
box corners that moved most (LAMMPS ``Neighbor::check_distance``). So with the fastest sphere
at speed v and the two corners at c1, c2 (um/us) the list lasts

    n = skin / (2 w dt) steps,   w = v + (c1 + c2) / 2   (the stage's "list speed", um/us)

and the plan takes ``skin = 2 n_target w dt`` for a rebuild every ``REBUILD_STEPS`` steps,
rounded up to 0.001 um and kept between ``SKIN_MIN_UM`` (slower stages keep a longer-lived
list) and the skin at which the list would
hold twice the pairs within the pair cutoff alone at uniform density ((r_c + skin)^3 = 2 r_c^3:
0.26 r_c, 0.016 um for r_c = 0.064 um). Platelets stacked face to face hold many pairs just
beyond the cutoff, so on the dense 200-platelet state the list at 0.016 um holds 2.8x the pairs
within the cutoff and 1.94x those of the former 0.005 um list: the ceiling keeps it from
doubling that list (benchmarks/results/step_cost.md, where 0.02 um had 2.05x).

w is the sum of what the stage knows before it starts (lengths um, time us):

- the drive, from the stage (``AssemblyProtocol.drive_speed``): box corners and the driven
  boundary (isotropic strain |rate| L: sqrt(3) |rate| L; a lid on a 2H box: 2 |rate| H; a
  servo at its rate cap; settling: the terminal speed g tau of a sphere under its drag);
- the start state's fastest sphere (the source's ``final.data`` velocities);
- for a stage with no drag (nve), the kinetic bound: the start's kinetic and stored pair
  energy (its last record row) all turned into motion, sqrt(2 E / M) for the bed's mass M,
  times the start's ratio of fastest to rms sphere speed; plus the thermal speed of a kick.
"""

from __future__ import annotations

import math

#: the list is planned to last this many steps (the issue's 10-20)
REBUILD_STEPS = 15
#: the smallest planned skin (um): the deck's former fixed skin; on the dense 200-platelet
#: states half of it cost more in rebuilds than the shorter list saved (nve 1.4x, slow
#: compression 1.04x), and so did a slow 1-D compression planned at 0.0025 (17 steps per build
#: against 33, benchmarks/results/step_cost.md)
SKIN_MIN_UM = 0.005
#: the list may hold at most this many times the pairs within the pair cutoff
LIST_PAIRS_MAX = 2.0
#: Boltzmann constant in units micro (fJ/K)
BOLTZMANN_FJ_PER_K = 1.380649e-8


def skin_ceiling(pair_cutoff_um: float) -> float:
    """The largest planned skin (um): the list then holds ``LIST_PAIRS_MAX`` x the pairs within
    the cutoff (uniform density), floored to 0.001 um.

    >>> skin_ceiling(0.064)
    0.016
    """
    return math.floor(round((LIST_PAIRS_MAX ** (1.0 / 3.0) - 1.0) * pair_cutoff_um * 1e3, 6)) / 1e3


def kinetic_bound(motion: dict, total_mass_pg: float, temperature_K: float = 0.0,
                  sphere_mass_pg: float = 1.0) -> float:
    """Fastest sphere speed (um/us) a drag-free stage can reach: the start's kinetic energy,
    its stored pair energy (if positive) and a thermal kick (3/2 k T per sphere) all in motion,
    spread like the start's speeds (fastest / rms), or the thermal speed sqrt(3 k T / m).

    >>> round(kinetic_bound({"kinetic_fJ": 0.0, "pair_energy_fJ": 0.5, "max_speed_um_per_us": 0.0,
    ...                      "rms_speed_um_per_us": 0.0}, 1.0), 6)
    1.0
    """
    energy = motion["kinetic_fJ"] + max(motion["pair_energy_fJ"], 0.0)
    spread = (motion["max_speed_um_per_us"] / motion["rms_speed_um_per_us"]
              if motion["rms_speed_um_per_us"] > 0 else 1.0)
    thermal = math.sqrt(3.0 * BOLTZMANN_FJ_PER_K * temperature_K / sphere_mass_pg)
    return spread * math.sqrt(2.0 * energy / total_mass_pg) + thermal


def plan_skin(speeds: dict, timestep_us: float, pair_cutoff_um: float) -> tuple[float, dict]:
    """The skin (um) for a list lasting ``REBUILD_STEPS`` steps at the sum of ``speeds``
    (name -> um/us), and its record: the speeds, the list speed, the expected rebuild interval
    and the reason.

    >>> plan_skin({"drive": 0.5}, 0.0003, 0.064)[0]
    0.005
    """
    w = sum(speeds.values())
    ceiling = skin_ceiling(pair_cutoff_um)
    wanted = 2.0 * REBUILD_STEPS * w * timestep_us
    skin = min(max(math.ceil(round(wanted * 1e3, 6)) / 1e3, SKIN_MIN_UM), ceiling)
    interval = skin / (2.0 * w * timestep_us) if w > 0 else math.inf
    bound = ("the ceiling (the list would hold more than "
             f"{LIST_PAIRS_MAX:g}x the pairs within the cutoff)" if skin == ceiling and wanted > ceiling
             else "the floor" if skin == SKIN_MIN_UM and wanted < SKIN_MIN_UM else None)
    terms = ", ".join(f"{k} {v:.3g}" for k, v in speeds.items() if v > 0) or "nothing moves"
    reason = (f"list speed {w:.3g} um/us ({terms}) x timestep: a rebuild every "
              f"{REBUILD_STEPS} steps wants {wanted:.3g} um")
    reason += f", held at {bound}" if bound else ", rounded up to 0.001 um"
    record = {"speeds_um_per_us": dict(speeds), "list_speed_um_per_us": w,
              "expected_rebuild_steps": interval if math.isfinite(interval) else None,
              "ceiling_um": ceiling, "reason": reason}
    return skin, record
