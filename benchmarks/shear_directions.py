"""Repeatability of the platelet friction mu_p across shear directions (forces nN, angles deg).

For each arrangement (regular lattice, paper jitter 0.4, jitter 0.8) and each in-plane shear
direction, runs the shear protocol on the default scene with the Coulomb sphere law (k_t =
20 nN/um) and fits the envelopes (peak and steady strengths). Prints mu_p per direction and
its spread and coefficient of variation across directions; writes a markdown table. Wall
times per run go to ``<out>/walls.json``; ``--report-only`` re-analyses existing run folders.

    .venv/bin/python benchmarks/shear_directions.py --mu-s 0.281 --jobs 2
"""

from __future__ import annotations

import argparse
import importlib.metadata as md
import json
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from datetime import datetime
from pathlib import Path

import numpy as np

from clayflow.protocols.runner import analyse as analyse_shear
from clayflow.laws import TangentialLaw
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.protocols.runner import run as run_protocol

LOADS_NN = (0.0, 10.0, 20.0, 40.0)


def name(jitter: float, direction: float) -> str:
    return f"j{jitter:g}_dir{direction:g}"


def run_one(jitter: float, direction: float, mu_s: float, out: Path) -> float:
    """Run one arrangement and direction; return its wall time (s)."""
    base = ShearProtocol(tangential=TangentialLaw("coulomb", 20.0, mu_s), loads_nN=LOADS_NN,
                         direction_deg=direction)
    protocol = replace(base, big=replace(base.big, jitter=jitter), small=replace(base.small, jitter=jitter))
    started = time.perf_counter()
    run_protocol(protocol, out / name(jitter, direction), overwrite=True, progress=lambda s: None, analyse=False)
    return time.perf_counter() - started


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/shear_directions"))
    parser.add_argument("--results", default="benchmarks/results/shear_directions.md")
    parser.add_argument("--mu-s", type=float, default=0.281)
    parser.add_argument("--directions", default="0,10,20,30")
    parser.add_argument("--jitters", default="0,0.4,0.8")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--report-only", action="store_true", help="re-analyse existing runs")
    args = parser.parse_args()
    directions = [float(x) for x in args.directions.split(",")]
    jitters = [float(x) for x in args.jitters.split(",")]
    cases = [(j, d) for j in jitters for d in directions]
    walls_file = args.out / "walls.json"
    if not args.report_only:
        with ProcessPoolExecutor(args.jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
            walls = list(pool.map(run_one, *zip(*[(j, d, args.mu_s, args.out) for j, d in cases])))
        walls_file.write_text(json.dumps({name(j, d): w for (j, d), w in zip(cases, walls)}, indent=1))
    walls = json.loads(walls_file.read_text())
    rows = []
    for j, d in cases:
        a = analyse_shear(args.out / name(j, d), figures=False)
        rows.append({"jitter": j, "direction": d, "mu_p": a.envelope["mu_p"],
                     "mu_p_se": a.envelope["mu_p_std_error"], "mu_p_steady": a.envelope_steady["mu_p"],
                     "intercept": a.envelope["intercept_nN"], "wall": walls[name(j, d)]})
    lines = [f"# mu_p across shear directions (Coulomb mu_s = {args.mu_s:g}, k_t = 20 nN/um)", "",
             f"- command: `.venv/bin/python benchmarks/shear_directions.py --mu-s {args.mu_s:g} "
             f"--directions {args.directions} --jitters {args.jitters} --jobs {args.jobs}`",
             f"- date: {datetime.now().astimezone():%Y-%m-%d %H:%M %Z}; machine: {os.cpu_count()} cores, "
             f"lammps {md.version('lammps')}; default scene, loads "
             f"{', '.join(f'{x:g}' for x in LOADS_NN)} nN, travel 0.1 um; {args.jobs} runs at a time",
             "- peak: envelope of the maximum tangential force per load (the paper's strength); "
             "steady: of the mean sliding force beyond the first lattice spacing", "",
             "| jitter | direction (deg) | mu_p (peak) | +- | mu_p (steady) | strength at 0 load (nN) | wall (s) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['jitter']:g} | {r['direction']:g} | {r['mu_p']:.4f} | {r['mu_p_se']:.4f} | "
                     f"{r['mu_p_steady']:.4f} | {r['intercept']:.3f} | {r['wall']:.0f} |")
    lines += ["", "| jitter | mu_p mean (peak) | spread | CV | mu_p mean (steady) | spread | CV |",
              "|---|---|---|---|---|---|---|"]
    for j in jitters:
        peak = np.array([r["mu_p"] for r in rows if r["jitter"] == j])
        steady = np.array([r["mu_p_steady"] for r in rows if r["jitter"] == j])
        lines.append(f"| {j:g} | {peak.mean():.4f} | {np.ptp(peak):.4f} | "
                     f"{peak.std(ddof=1) / abs(peak.mean()):.3f} | {steady.mean():.4f} | "
                     f"{np.ptp(steady):.4f} | {steady.std(ddof=1) / abs(steady.mean()):.3f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    Path(args.results).parent.mkdir(parents=True, exist_ok=True)
    Path(args.results).write_text(text)


if __name__ == "__main__":
    main()
