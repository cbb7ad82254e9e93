"""Face-face held-out calibration (Fig. 5b shape) per arrangement, side by side.

Runs ``clayflow calibrate normal --target shape --arrangement A --name cal-A --runs-dir OUT``
for poisson-disk (``calibrate normal``'s default, the baseline of
benchmarks/results/calibration.md) and the uniform-density arrangements, in one process, and
tabulates each calibration's iterations.csv: the continuum first guess's error, the fitted and
the held-out error (max |mean over cases - target| / max |target| outside contact) and the
spread across held-out cases. Default scene, seeds 1 and 2, 12 fitted rotations and 12 held out.

Then each calibrated law is run, as a static scan of the 12 paper rotations at the same scan
points, on other realisations of its arrangement, seed pairs (3, 4) and (5, 6), and judged the
same way: does a law fitted on one platelet pair hold for others (an assembly's platelets all
have their own seeds)?

Usage: nice .venv/bin/python benchmarks/arrangements_calibration.py [--out DIR] [--arrangements ...]
Results: benchmarks/results/arrangements_calibration.md.
"""

from __future__ import annotations

import argparse
import csv
import os
import shlex
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from clayflow.campaigns.calibrate.normal import SCAN_POINTS, ZERO_BAND
from clayflow.cli.main import main as clayflow
from clayflow.laws import TabulatedLaw
from clayflow.laws.curves import scan_separations
from clayflow.laws.targets import shape_target
from clayflow.protocols.pair.approach import ApproachProtocol
from clayflow.protocols.runner import run as run_protocol

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402


def calibrate(arrangement: str, out: Path) -> tuple[list[str], int, float]:
    argv = ["calibrate", "normal", "--target", "shape", "--arrangement", arrangement,
            "--name", f"cal-{arrangement}", "--runs-dir", str(out), "--overwrite"]
    started = time.perf_counter()
    code = clayflow(argv)
    return argv, code, time.perf_counter() - started


OTHER_SEEDS = ((3, 4), (5, 6))


def target_error(law_csv: Path, arrangement: str, seeds: tuple, run_dir: Path) -> float:
    """max |rotation mean - target| / max |target| outside contact, the calibration's measure
    (``calibrate.normal``: h beyond the target's zero force + ZERO_BAND of the scanned range)."""
    target = shape_target()
    base = ApproachProtocol()
    h = np.linspace(base.end_separation_um, target.range_um, 2000)
    scan = scan_separations(h, target.force(h), target.range_um, base.end_separation_um, SCAN_POINTS)
    law = TabulatedLaw.from_csv(law_csv)
    protocol = ApproachProtocol(
        method="static", separations_um=tuple(scan), law=law,
        big=replace(base.big, arrangement=arrangement, seed=seeds[0]),
        small=replace(base.small, arrangement=arrangement, seed=seeds[1]))
    result = run_protocol(protocol, run_dir, overwrite=True, progress=lambda line: None, figures=False)
    cases = list(result.analysis.curves.values())
    hs = np.array([r["separation_um"] for r in cases[0]])
    mean = np.array([[r["normal_force_nN"] for r in case] for case in cases]).mean(axis=0)
    beyond = hs >= target.zero_force_um() + ZERO_BAND * float(np.ptp(hs))
    wanted = target.force(hs)
    return float(np.abs(mean - wanted)[beyond].max() / np.abs(wanted[beyond]).max())


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/arrangements_calibration"))
    parser.add_argument("--arrangements", nargs="+", default=["poisson-disk", "blue-noise", "lloyd"])
    parser.add_argument("--results", type=Path, default=Path(__file__).resolve().parent / "results"
                        / "arrangements_calibration.md")
    args = parser.parse_args(argv)
    header = machine_lines(shlex.join([os.path.relpath(sys.executable), *sys.argv]))
    table = ["| arrangement | first guess error | fitted error | held-out error | held-out spread | "
             + " | ".join(f"error on seeds {a}, {b}" for a, b in OTHER_SEEDS)
             + " | exit code | wall (s) | command |", "|---|---|---|---|---|---|---|---|---|---|"]
    for arrangement in args.arrangements:
        command, code, wall = calibrate(arrangement, args.out)
        with open(args.out / f"cal-{arrangement}" / "iterations.csv") as f:
            rows = list(csv.DictReader(f))
        fitted = [r for r in rows if r["cases"] == "fitted"]
        best = min(fitted, key=lambda r: float(r["error_max"]))
        held = [r for r in rows if r["cases"] == "held-out"]
        held_error = f"{float(held[0]['error_max']):.4f}" if held else "n/a"
        held_spread = f"{float(held[0]['spread']):.3f}" if held else "n/a"
        others = [target_error(args.out / f"cal-{arrangement}" / "law.csv", arrangement, seeds,
                               args.out / f"other-{arrangement}-{seeds[0]}") for seeds in OTHER_SEEDS]
        table.append(f"| {arrangement} | {float(fitted[0]['error_max']):.4f} | "
                     f"{float(best['error_max']):.4f} | {held_error} | {held_spread} | "
                     + " | ".join(f"{e:.4f}" for e in others) + f" | {code} | "
                     f"{wall:.0f} | `clayflow {shlex.join(command)}` |")
        print(table[-1], flush=True)
    text = ["# Face-face calibration (Fig. 5b shape) per arrangement", "", *header, "",
            "Error = max |mean over cases - target| / max |target| outside the target's contact "
            "branch; first guess = the continuum inverse (iteration 0); fitted = the best "
            "iterate on the 12 paper rotations; held out = that law on the 12 rotations between "
            "them (tolerance 0.005; exit code 4: missed there). Calibrated on seed pair (1, 2), as "
            "`calibrate normal` runs by default; the law then on seed pairs "
            + ", ".join(f"({a}, {b})" for a, b in OTHER_SEEDS) + " of the same arrangement "
            "(12 paper rotations, the same scan points and error).", "", *table, ""]
    args.results.write_text("\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
