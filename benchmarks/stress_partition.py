"""What carries an oedometer's stresses: the normal laws (FF, EF, EE), the walls, the springs.

For every stage of the oedometer run folders given, from the stage's end state
(clayflow.analysis.contact_stress.oedometer_law_stresses: Love-Weber over the sphere pairs
with branch vectors between platelet centres, and the walls from their own law): the
measured sigma_v and sigma_h (the walls' traction where walls give it, else the virial), K0,
the K0 of the normal forces alone, and the shares of sigma_v and sigma_h that each law, the
walls and the rest (the tangential springs, and inertia: 1 - the normal forces' share)
carry. Without friction the normal forces carry all of both (to 1e-3: a check of the
method); with friction the rest is what the springs carry. Groups of runs of one law (seeds)
get their normally consolidated stage (the last loading stage before the first unloading)
as mean +- standard deviation. Writes ``benchmarks/results/stress_partition.md``.

    python benchmarks/stress_partition.py --run "walled, frictionless=/tmp/oedo60/oedometer-eps150-edge94-I0.00125/rate-1" --run "walled, mu_s 0.27=/tmp/oedo60r/oedometer-eps150-edge94-mu0.27/rate-1" --run "periodic, frictionless=/tmp/k0-seeds/k0-nf-40-5-oedo,/tmp/k0-seeds/k0-nf-40-6-oedo,/tmp/k0-seeds/k0-nf-40-7-oedo" --run "periodic, mu_p 0.2=/tmp/k0-seeds/k0-mu-40-5-oedo,/tmp/k0-seeds/k0-mu-40-6-oedo,/tmp/k0-seeds/k0-mu-40-7-oedo"

The walled runs are benchmarks/oedometer_large.py's (frictionless at I 0.00125, and
``--friction``), the periodic ones benchmarks/k0_friction.py's (``--seeds 5,6,7``).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

import numpy as np

from clayflow.analysis.contact_stress import oedometer_law_stresses

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "stress_partition.md"
PARTS = ("FF", "EF", "EE", "walls")


def _share(row: dict, name: str, axis: str) -> str:
    value = row.get(f"{name}_{axis}")
    return "" if value is None else f"{value:+.2f}"


def stage_table(rows: list[dict]) -> list[str]:
    """One run's stages: stresses, K0, and the shares of sigma_v / sigma_h."""
    lines = ["| stage | branch | kPa | sigma_h (kPa) | K0 | K0 normal forces | normal share v / h "
             "| springs share v / h | " + " | ".join(f"{p} v / h" for p in PARTS) + " |",
             "|" + "---|" * (8 + len(PARTS))]
    for r in rows:
        shares = " | ".join(f"{_share(r, p, 'v')} / {_share(r, p, 'h')}"
                            if f"{p}_v" in r else "" for p in PARTS)
        lines.append(f"| {r['stage']} | {r['branch']} | {r['sigma_v_kPa']:.4g} | "
                     f"{r['sigma_h_kPa']:.4g} | {r['K0']:.3f} | {r['K0_normal']:.3f} | "
                     f"{r['normal_v']:.3f} / {r['normal_h']:.3f} | "
                     f"{1 - r['normal_v']:+.3f} / {1 - r['normal_h']:+.3f} | {shares} |")
    return lines


def normally_consolidated(rows: list[dict]) -> dict:
    """The last loading stage before the first unloading one (the peak of first loading)."""
    first_unload = next((k for k, r in enumerate(rows) if r["branch"] == "unloading"), len(rows))
    return rows[first_unload - 1]


def _spread(values) -> str:
    values = np.asarray(values, float)
    if values.size == 1:
        return f"{values[0]:.3f}"
    return f"{values.mean():.3f} +- {values.std(ddof=1):.3f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", action="append", required=True, metavar="LABEL=FOLDER[,FOLDER...]",
                    help="oedometer run folders of one law (several: seeds), under a label")
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    command = "python benchmarks/stress_partition.py " + " ".join(
        f"--run {shlex.quote(r)}" for r in args.run)
    out = ["# What carries an oedometer's stresses: normal laws, walls, tangential springs", "",
           *machine_lines(command), "",
           "Love-Weber over each stage's end state (`raw/stage<k>.data`): sigma = (1/V) sum "
           "F d/r (x) l over the sphere pairs of different platelets (F the law's tabulated "
           "normal force, l the branch between the platelets' centres), and the walls from "
           "their own law with the branch from each platelet's centre to the wall "
           "(clayflow.analysis.contact_stress, docs/assembly.md). sigma_v and sigma_h are the "
           "walls' mean traction where walls give them (floor and lid; side walls), the "
           "virial otherwise (periodic samples). A share is that part's stress over sigma_v "
           "or sigma_h; the springs' share is 1 - the normal forces' (laws and walls): what "
           "the tangential springs carry, and inertia. Without friction it is a check of the "
           "method: 0 to 1e-3.", "",
           "## Normally consolidated (the peak of first loading)", "",
           "| runs | folders | kPa | K0 | K0 normal forces | springs share of sigma_v | springs "
           "share of sigma_h | EF share of sigma_h | EE share of sigma_h |",
           "|---|---|---|---|---|---|---|---|---|"]
    details = []
    for spec in args.run:
        label, _, folders = spec.partition("=")
        runs = [Path(f) for f in folders.split(",") if f]
        all_rows = [oedometer_law_stresses(run) for run in runs]
        nc = [normally_consolidated(rows) for rows in all_rows]
        out.append(f"| {label} | {len(runs)} | {nc[0]['sigma_v_kPa']:.3g} | "
                   f"{_spread([r['K0'] for r in nc])} | {_spread([r['K0_normal'] for r in nc])} | "
                   f"{_spread([1 - r['normal_v'] for r in nc])} | "
                   f"{_spread([1 - r['normal_h'] for r in nc])} | "
                   f"{_spread([r['EF_h'] for r in nc])} | {_spread([r['EE_h'] for r in nc])} |")
        for run, rows in zip(runs, all_rows):
            details += ["", f"## {label}: `{run}`", "", *stage_table(rows)]
    args.results.write_text("\n".join(out + details) + "\n")
    print("\n".join(out))
    print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
