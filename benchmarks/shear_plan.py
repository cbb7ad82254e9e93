"""The shear plan against accuracy and cost: the study's shear cases under the previous plan
and the current one, side by side in one process.

The previous plan (before issue 15): 0.3 us of settling, 0.1 um of travel at 0.05 um/us, and
on the plugin a Coulomb spring counted to the cutoff in the timestep. The current one: 0.1 us
of settling, the planned travel (two sphere spacings, 0.1 um for the unlimited spring) at
0.1 um/us, and a Coulomb spring without offset counted to the end of the law's repulsive core.
Each change is also run alone, so its share of the gain and of any shift is visible. Cases:
no tangential law, the unlimited spring of Fig. 6b on both backends, the Coulomb law at the
study's calibrated mu_s on both backends (k_t = 20 nN/um). Written: mu_p and its standard
error, the strength at zero load, the steady mu_p, whether every peak was mobilised, the
timestep and the CPU seconds of each run (LAMMPS runs in this process).

    python benchmarks/shear_plan.py --out /tmp/shear-plan
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from clayflow.laws import TangentialLaw
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.protocols.runner import run as run_protocol

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

#: the study's calibrated mu_s per backend (clayflow reproduce, 4bccc1c)
CALIBRATED_MU_S = {"plugin": 0.2697660635, "granular": 0.2810729346}
SPRING_KT = 1.0
#: the previous plan: settle time (us), travel (um), velocity (um/us), the plugin Coulomb step
PREVIOUS = {"settle_time_us": 0.3, "shear_travel_um": 0.1, "shear_velocity_um_per_us": 0.05}
PREVIOUS_PLUGIN_COULOMB_STEP_US = 2.7936871267504387e-4
RESULTS = Path(__file__).resolve().parent / "results" / "shear_plan.md"


def cases() -> dict:
    """name -> (tangential law, backend)."""
    out = {"no tangential law": (TangentialLaw(), "auto")}
    for backend in ("granular", "plugin"):
        out[f"spring k_t = {SPRING_KT:g}, {backend}"] = (TangentialLaw("spring", SPRING_KT), backend)
    for backend, mu_s in CALIBRATED_MU_S.items():
        out[f"Coulomb mu_s = {mu_s:.4f}, {backend}"] = (TangentialLaw("coulomb", 20.0, mu_s), backend)
    return out


def plans(tangential: TangentialLaw, backend: str) -> dict:
    """name -> protocol changes: the previous plan, each change alone, the current plan."""
    previous_step = (PREVIOUS_PLUGIN_COULOMB_STEP_US
                     if tangential.kind == "coulomb" and backend == "plugin" else None)
    old = {**PREVIOUS, "timestep_us": previous_step}
    return {"previous": old,
            "settle 0.1 us": {**old, "settle_time_us": 0.1},
            "planned travel": {**old, "shear_travel_um": None},
            "0.1 um/us": {**old, "shear_velocity_um_per_us": 0.1},
            "core-reach step": {**old, "timestep_us": None},
            "current": {}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/shear-plan"),
                        help="folder for the run folders")
    parser.add_argument("--results", type=Path, default=RESULTS, help="markdown file to write")
    args = parser.parse_args()
    lines = ["# The shear plan: accuracy and cost of the study's shear cases", "",
             *machine_lines("python benchmarks/shear_plan.py"), "",
             "| case | plan | travel (um) | dt (us) | mu_p | +- | strength at zero load (nN) | "
             "mu_p steady | peaks mobilised | CPU (s) | CPU / previous |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, (tangential, backend) in cases().items():
        baseline = None
        for plan, changes in plans(tangential, backend).items():
            if tangential.kind != "coulomb" or backend != "plugin":
                if plan == "core-reach step":
                    continue  # the step changes only for the plugin's Coulomb springs
            protocol = ShearProtocol(tangential=tangential, tangential_backend=backend, **changes)
            started = time.process_time()
            a = run_protocol(protocol, args.out / f"{name}-{plan}".replace(" ", "_").replace(",", ""),
                             overwrite=True, progress=lambda line: None, figures=False).analysis
            cpu = time.process_time() - started
            baseline = baseline or cpu
            e = a.envelope
            mobilised = all(v["mobilised"] for v in a.per_load.values())
            lines.append(f"| {name} | {plan} | {protocol.travel_um:g} | "
                         f"{protocol.timing['timestep_us']:.3g} | {e['mu_p']:.4f} | "
                         f"{e['mu_p_std_error']:.4f} | {e['intercept_nN']:.4g} | "
                         f"{a.envelope_steady['mu_p']:.4f} | {'yes' if mobilised else 'NO'} | "
                         f"{cpu:.1f} | {cpu / baseline:.2f} |")
            print(lines[-1], flush=True)
    args.results.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
