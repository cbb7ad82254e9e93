"""Jitter sweep: does residual lattice (Bragg) order explain the aligned-rotation outliers?

Runs the default face-to-face approach scene (ApproachProtocol defaults: D = 2 and 1 um
platelets, spacing l = 0.025 um, strain control) as static scans (the quasi-static limit:
docs/speed.md) for each jitter j at rotations 0, 30 and 60 deg of the small platelet.
At 0 and 60 deg the two hexagonal lattices are in registry ("aligned"); at 30 deg they are not.

For each j and each metric (zero-force separation h0 in um, peak attraction and peak
repulsion in nN) it reports the aligned-vs-misaligned difference

    delta = mean(metric at 0 and 60 deg) - metric at 30 deg,   rel = delta / |metric at 30 deg|

next to the predicted residual Bragg amplitude of one jittered platelet and the planner's
registry index of the 0 deg case (measured structure factors x the law's share at |G|, x 6).
Uniform jitter in a
square of side j*l (axes u along the lattice rows, v normal to them) multiplies the lattice
structure factor at a reciprocal vector G by

    A(G) = sinc(G_u j l / 2) * sinc(G_v j l / 2),   sinc(x) = sin(x)/x = np.sinc(x/pi),

and A is the mean |A(G)| over the 6 vectors of the first shell, |G| = 4 pi / (sqrt(3) l), at
30 + 60k deg from u. A^2 is the expected coupling of two platelets' residual order.

Usage: python benchmarks/jitter_sweep.py [--out DIR] [--jitters 0 0.2 ...] [--results FILE]
Run folders go to ``--out/j<jitter>/`` (default /tmp/jitter_sweep, outside the repository).
"""

from __future__ import annotations

import argparse
import math
import os
import shlex
import sys
import time
from dataclasses import replace
from datetime import datetime
from pathlib import Path

import numpy as np

from clayflow.protocols.pair.approach import ApproachProtocol
from clayflow.store import rotation_tag
from clayflow.store import machine
from clayflow.protocols.runner import run as run_protocol

ROTATIONS_DEG = (0.0, 30.0, 60.0)
ALIGNED_DEG, MISALIGNED_DEG = (0.0, 60.0), 30.0
METRICS = {"zero_force_separation_um": ("h0", "um"), "peak_attraction_nN": ("F_att", "nN"),
           "peak_repulsion_nN": ("F_rep", "nN")}


def bragg_amplitude(jitter: float, spacing_um: float) -> float:
    """Mean |A(G)| over the first reciprocal shell for uniform square jitter (see module doc)."""
    g = 4.0 * math.pi / (math.sqrt(3.0) * spacing_um)
    angles = np.deg2rad(30.0 + 60.0 * np.arange(6))
    half = 0.5 * jitter * spacing_um
    amp = np.sinc(g * np.cos(angles) * half / np.pi) * np.sinc(g * np.sin(angles) * half / np.pi)
    return float(np.abs(amp).mean())


def protocol_for(jitter: float) -> ApproachProtocol:
    base = ApproachProtocol(rotations_deg=ROTATIONS_DEG, method="static", scan_points=200)
    return replace(base, big=replace(base.big, jitter=jitter), small=replace(base.small, jitter=jitter))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/jitter_sweep"))
    parser.add_argument("--jitters", type=float, nargs="+", default=[0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    parser.add_argument("--results", type=Path,
                        default=Path(__file__).resolve().parent / "results" / "jitter_sweep.md")
    args = parser.parse_args(argv)

    header = (["j", "A", "A^2", "registry index (0 deg)"]
              + [f"{s} delta ({u}) [rel]" for s, u in METRICS.values()] + ["wall (s)"])
    rows = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    raw = ["| j | rotation (deg) | " + " | ".join(f"{s} ({u})" for s, u in METRICS.values()) + " |",
           "|" + "---|" * (2 + len(METRICS))]
    for jitter in args.jitters:
        protocol = protocol_for(jitter)
        started = time.perf_counter()
        result = run_protocol(protocol, args.out / f"j{jitter:.2f}", overwrite=True, progress=lambda s: None)
        wall = time.perf_counter() - started
        per = {a: result.analysis.per_case[rotation_tag(a)] for a in ROTATIONS_DEG}
        amp = bragg_amplitude(jitter, protocol.small.spacing_um)
        index = protocol.plan.cases[0].registry_index
        cells = [f"{jitter:.1f}", f"{amp:.3f}", f"{amp ** 2:.3f}", f"{index:.3g}"]
        for key in METRICS:
            ref = per[MISALIGNED_DEG][key]
            delta = np.mean([per[a][key] for a in ALIGNED_DEG]) - ref
            cells.append(f"{delta:+.4g} [{delta / abs(ref):+.3f}]")
        cells.append(f"{wall:.1f}")
        rows.append("| " + " | ".join(cells) + " |")
        raw += [f"| {jitter:.1f} | {a:g} | " + " | ".join(f"{per[a][k]:.4g}" for k in METRICS) + " |"
                for a in ROTATIONS_DEG]
        print(rows[-1], flush=True)

    table, raw_table = "\n".join(rows), "\n".join(raw)
    print("\n" + table + "\n\n" + raw_table)
    command = shlex.join([os.path.relpath(sys.executable), *sys.argv])
    args.results.parent.mkdir(parents=True, exist_ok=True)
    args.results.write_text(
        "# Jitter sweep: aligned (0, 60 deg) vs misaligned (30 deg) rotations\n\n"
        f"- command: `{command}`\n- date: {datetime.now().astimezone():%Y-%m-%d %H:%M %Z}\n"
        f"- machine: {machine()}\n- run folders: `{args.out}/j<jitter>/`\n\n"
        "Default scene (D = 2 and 1 um, l = 0.025 um), static scans of 200 separations. "
        "delta = mean(0, 60 deg) - value at 30 deg; "
        "rel = delta / |value at 30 deg|. A = predicted residual Bragg amplitude of one "
        "platelet (mean |sinc(G_u j l/2) sinc(G_v j l/2)| over the first reciprocal shell); "
        "A^2 = two-platelet coupling; registry index = the planner's measured coupling x law "
        "factor x 6 at 0 deg. wall = time of the 3 rotations incl. analysis.\n\n"
        f"{table}\n\nPer-rotation values:\n\n{raw_table}\n")
    print(f"\nwritten {args.results}")


if __name__ == "__main__":
    main()
