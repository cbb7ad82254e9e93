"""Shear travel against accuracy and cost for the study's calibrated Coulomb cases.

The study's friction calibrations are its critical path (issue 15: the paper study in 90 s).
This runs the default scene's envelope (loads -10..40 nN, k_t = 20 nN/um) at the calibrated
mu_s of each backend with the default travel (0.1 um, 4 lattice periods) and with half of it
(0.05 um, 2 periods), side by side in one process, and writes mu_p, its standard error, the
strength at zero load, whether every peak was mobilised, and the wall time of each.

    python benchmarks/shear_travel.py --out /tmp/shear-travel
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

#: the study's calibrated mu_s per backend (runs/reproduce/summary.json, d25fb69 and after)
CALIBRATED_MU_S = {"plugin": 0.26983720585426624, "granular": 0.2832782838253234}
TRAVELS_UM = (0.1, 0.05)
RESULTS = Path(__file__).resolve().parent / "results" / "shear_travel.md"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/shear-travel"),
                        help="folder for the run folders")
    parser.add_argument("--results", type=Path, default=RESULTS, help="markdown file to write")
    args = parser.parse_args()
    lines = ["# Shear travel: accuracy and cost of the calibrated Coulomb envelopes", "",
             *machine_lines("python benchmarks/shear_travel.py"), "",
             "| backend | travel (um) | mu_p | +- | strength at zero load (nN) | mu_p steady | "
             "all peaks mobilised | wall (s) |", "|---|---|---|---|---|---|---|---|"]
    for backend, mu_s in CALIBRATED_MU_S.items():
        for travel in TRAVELS_UM:
            protocol = ShearProtocol(tangential=TangentialLaw("coulomb", 20.0, mu_s),
                                     tangential_backend=backend, shear_travel_um=travel)
            started = time.perf_counter()
            a = run_protocol(protocol, args.out / f"{backend}-{travel:g}", overwrite=True,
                             progress=lambda line: None, figures=False).analysis
            wall = time.perf_counter() - started
            e = a.envelope
            mobilised = all(v["mobilised"] for v in a.per_load.values())
            lines.append(f"| {backend} | {travel:g} | {e['mu_p']:.4f} | {e['mu_p_std_error']:.4f} | "
                         f"{e['intercept_nN']:.4g} | {a.envelope_steady['mu_p']:.4f} | "
                         f"{'yes' if mobilised else 'NO'} | {wall:.1f} |")
            print(lines[-1], flush=True)
    args.results.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
