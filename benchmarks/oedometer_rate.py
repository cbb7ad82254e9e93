"""Is the oedometer quasi-static? Its rate check at several inertial-number bounds.

One bed (30 platelets of D = 0.2 um, 2730 spheres, a ``walls`` box: side walls give K0),
settled and pre-compressed at -0.2 /us to a lid stress of 2 kPa, then oedometer stages
2, 4, 8, 16 kPa, unloading to 2 and reloading to 16, each held to equilibrium (at most the
steps given per bound), run with ``--rate-check`` (each stage once more at half its lid rate
cap and gain, from the state the stage before ended in) for each ``--inertial-max`` bound:
per stage the void ratios and K0 at both rates and whether the stage passes
(|e - e_half| / (1 + e) <= 0.005, both in equilibrium).

    python benchmarks/oedometer_rate.py --out /tmp/oedometer-rate

Finished runs in ``--out`` with the same inputs are kept (the CLI resumes and keeps them).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from clayflow.cli.main import main as clayflow

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "oedometer_rate.md"
STRESSES = "2,4,8,16,8,4,2,4,8,16"
BED = [
    ["assembly", "build", "--platelets", "30", "--distribution", "fixed", "--diameter", "0.2",
     "--box", "walls", "--aspect", "1,1,2", "--solids-fraction", "0.04", "--seed", "5",
     "--name", "ob"],
    ["assembly", "run", "settle", "--from", "ob", "--steps", "3000", "--dump-every", "0",
     "--name", "ob-settled"],
    ["assembly", "run", "compress-1d", "--from", "ob-settled", "--strain-rate", "-0.2",
     "--steps", "14000", "--stop-stress", "2", "--dump-every", "0", "--name", "ob-pre"],
]


def _run(argv, runs_dir) -> None:
    code = clayflow(argv + ["--runs-dir", str(runs_dir)])
    if code:
        raise SystemExit(f"clayflow {' '.join(argv)} exited {code}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/oedometer-rate"))
    ap.add_argument("--bounds", default="0.01:100000,0.005:100000,0.0025:200000",
                    help="inertial-number bounds to check, each with its stages' step limit")
    args = ap.parse_args()
    command = "python benchmarks/oedometer_rate.py " + " ".join(sys.argv[1:])
    header = machine_lines(command)
    for argv in BED:
        _run(argv, args.out)
    lines = ["# The oedometer's rate check at several inertial-number bounds", "", *header, "",
             "Bed: 30 platelets, D = 0.2 um, 2730 spheres, `walls` box, settled 3000 steps, "
             "pre-compressed at -0.2 /us to a lid stress of 2 kPa. Stages " + STRESSES
             + " kPa, at most the steps given per bound; defaults otherwise "
             "(tolerance 0.02, kinetic ratio 1e-4, 5 checks of 100 steps). Each bound: the "
             "planned run against each stage rerun alone from the planned run's state at the end "
             "of the stage before, at 0.5 and at 0.98 x its cap and gain. Pass: all three in "
             "equilibrium and the rate effect |e_half - e_near| / (1 + e_near) <= 0.005; "
             "unresolved: larger, and so is the near-rate difference |e_near - e| / (1 + e).", ""]
    for item in args.bounds.split(","):
        bound, stage_max_steps = item.split(":")
        name = f"ob-rcl-{bound}"  # rate check, long stages
        started = time.perf_counter()
        _run(["assembly", "run", "oedometer", "--from", "ob-pre", "--stresses", STRESSES,
              "--rate-check", "--inertial-max", bound, "--stage-max-steps",
              stage_max_steps, "--name", name], args.out)
        summary = json.loads((args.out / name / "rate_check.json").read_text())
        lines += [f"## I <= {bound} against {float(bound) / 2:g}, at most {stage_max_steps} "
                  f"steps a stage ({time.perf_counter() - started:.0f} s wall here; 0 s: the "
                  "runs were kept from an earlier run of this script's commands)", "",
                  "| stage | branch | kPa | e | e half | e near | rate effect | near-rate diff. "
                  "| K0 walls | half | steps | half | verdict |", "|" + "---|" * 13]
        for r in summary["rows"]:
            k0 = [f"{v:.3f}" if v is not None else "n/a"
                  for v in (r["K0_walls"], r["K0_walls_half_rate"])]
            lines.append(f"| {r['stage']} | {r['branch']} | {r['target_kPa']:g} | "
                         f"{r['void_ratio']:.4f} | {r['void_ratio_half_rate']:.4f} | "
                         f"{r['void_ratio_near_rate']:.4f} | {r['rate_effect']:.1e} | "
                         f"{r['near_rate_difference']:.1e} | {k0[0]} | {k0[1]} | "
                         f"{r['steps']} | {r['steps_half_rate']} | {r['verdict']} |")
        lines += ["", f"{sum(r['passed'] for r in summary['rows'])} of {len(summary['rows'])} "
                  "stages pass.", ""]
    RESULTS.write_text("\n".join(lines) + "\n")
    print(RESULTS.read_text())


if __name__ == "__main__":
    main()
