"""Fabric from chemistry: beds settled with DLVO laws against laws with face-face attraction.

Two sets of sphere laws on the same platelets (60 of D = 0.2 um, jitter 0.8, z-walls box
1:1:2 at a solids fraction of 0.04), settled under a body force onto the floor:

- **DLVO** (the library's dlvo-face-face, dlvo-edge-face, dlvo-edge-edge: faces -35 mV, edges
  +20 mV): face-face repelled by the double layer, edge-face attracted, edge-edge repelled;
- **face-face attraction** (the default barrier-well law on every type pair: a well of
  about -33 nN per 2 um platelet pair face on, behind a barrier).

Each under a weak body force (10 um/us^2 with a drag time of 0.05 us, so a platelet's weight,
0.03 nN, is below the DLVO edge-face attraction of an edge on a face) for 13.1 us, and once
under the default (100 um/us^2, 0.005 us) for 9.8 us: the same simulated time for both
chemistries, so the DLVO beds, whose stiff hydration contact plans a 6.6x smaller timestep,
take 6.6x the steps; they are therefore run on one realisation (build seed), the others on
three. Per bed: the void ratio of
the settled bed (floor to the top sphere surface, the union solid volume), floor force over
weight (is it resting?), contacts FF / EF / EE, coordination, S_z, stacks (mean stack size,
stacked fraction); mean +- standard deviation over the realisations.

    python benchmarks/settle_chemistry.py --out /tmp/settle-chemistry

Finished runs in ``--out`` with the same inputs are kept.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from clayflow.laws.library import resolve_law
from clayflow.protocols.assembly.build import BuildAssembly
from clayflow.protocols.assembly.settle import SettleProtocol
from clayflow.protocols.runner import run as run_protocol
from clayflow.scenes.assembly import AssemblySpec

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "settle_chemistry.md"
CHEMISTRIES = {
    "DLVO": lambda: dict(law=resolve_law("dlvo-face-face"),
                         edge_face_law=resolve_law("dlvo-edge-face"),
                         edge_edge_law=resolve_law("dlvo-edge-edge")),
    "face-face attraction": lambda: dict(),
}
#: (body acceleration um/us^2, drag time us, steps of the face-face attraction beds: the
#: simulated time of every bed, 13.1 and 9.8 us)
FORCES = {"weak": (10.0, 0.05, 40000), "default": (100.0, 0.005, 30000)}
#: build seeds per chemistry and force
SEEDS = {("DLVO", "weak"): (1,), ("DLVO", "default"): (1,),
         ("face-face attraction", "weak"): (1, 2, 3), ("face-face attraction", "default"): (1,)}
METRICS = ("void_ratio", "floor_force_over_weight", "fraction_FF", "fraction_EF", "fraction_EE",
           "coordination", "S_z", "stack_mean_size", "stacked_fraction")


def bed_spec(seed: int) -> AssemblySpec:
    return AssemblySpec(n_platelets=60, distribution="fixed", diameters_um=(0.2,),
                        boundary="z-walls", box_aspect=(1, 1, 2), solids_fraction=0.04,
                        seed=seed)


def simulated_time_us(force: str) -> float:
    """The force's steps of the face-face attraction beds, in us: their planned timestep (the
    same for every seed: it depends on the laws and the sphere masses)."""
    accel, drag, reference_steps = FORCES[force]
    reference = SettleProtocol(source=bed_spec(1), body_accel_um_per_us2=accel,
                               damping_time_us=drag, **CHEMISTRIES["face-face attraction"]())
    return reference_steps * reference.plan.timestep_us


def settle(out: Path, chemistry: str, force: str, seed: int) -> dict:
    laws = CHEMISTRIES[chemistry]()
    accel, drag, _ = FORCES[force]
    time_us = simulated_time_us(force)
    name = f"{chemistry.replace(' ', '-')}-{force}-seed{seed}"
    spec = bed_spec(seed)
    run_protocol(BuildAssembly(source=spec, **laws), out / f"{name}-build", progress=print)
    started = time.perf_counter()
    protocol = SettleProtocol(source=str(out / f"{name}-build"), body_accel_um_per_us2=accel,
                              damping_time_us=drag, dump_every=0, **laws)
    steps = 2 * round(time_us / protocol.plan.timestep_us / 2)  # even: snapshots
    analysis = run_protocol(replace(protocol, n_steps=steps), out / name,
                            progress=print).analysis
    s = analysis.summary()
    c, last = s["final_contacts"], s["final_record"]
    return {"void_ratio": last["void_ratio"],
            "floor_force_over_weight": s["settle"]["floor_force_over_weight"],
            **{f"fraction_{k}": v for k, v in c["fractions"].items()},
            "coordination": c["coordination"], "S_z": s["final_orientation"]["S_z"],
            "stack_mean_size": c["stack_mean_size"], "stacked_fraction": c["stacked_fraction"],
            "steps": steps, "wall_s": time.perf_counter() - started}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/settle-chemistry"))
    args = ap.parse_args()
    header = machine_lines("python benchmarks/settle_chemistry.py " + " ".join(sys.argv[1:]))
    lines = ["# Settled fabric: DLVO laws against face-face attraction", "", *header, "",
             "60 platelets, D = 0.2 um (91 spheres each), jitter 0.8, z-walls box 1:1:2 built at "
             "a solids fraction of 0.04. Values: mean +- standard deviation over the build "
             "seeds where there are several.", "",
             "| chemistry | body force (um/us^2), drag time (us), time (us) | steps | seeds | "
             + " | ".join(METRICS) + " |", "|---" * (4 + len(METRICS)) + "|"]
    for force, (accel, drag, _) in FORCES.items():
        time_us = simulated_time_us(force)
        for chemistry in CHEMISTRIES:
            seeds = SEEDS[chemistry, force]
            rows = [settle(args.out, chemistry, force, seed) for seed in seeds]
            cells = []
            for m in METRICS:
                v = np.array([r[m] for r in rows])
                cells.append(f"{v.mean():.3g}" + (f" +- {v.std(ddof=1):.2g}" if v.size > 1 else ""))
            lines.append(f"| {chemistry} | {accel:g}, {drag:g}, {time_us:g} | {rows[0]['steps']} "
                         f"| {len(seeds)} | "
                         + " | ".join(cells) + " |")
            print(lines[-1], flush=True)
    RESULTS.write_text("\n".join(lines) + "\n")
    print(RESULTS.read_text())


if __name__ == "__main__":
    main()
