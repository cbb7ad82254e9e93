"""Arrangements with neither registry nor density fluctuation, on the face-face repeatability map.

For each arrangement (jitter 0.8; the rim-row arrangements poisson-disk, blue-noise, lloyd and
spiral, whose rim row is jittered along the rim by 0.4 l) and each of 3 seed pairs (big, small)
it builds the default scene's platelets (D = 2 and 1 um, l = 0.025 um) and measures, without
LAMMPS:

- build time of the 2 um platelet (s, first build: platelets are cached afterwards);
- face spheres per um^2 of the 2 um platelet at r < 0.5 um (the region the 1 um platelet
  faces) and at 0.5 <= r < 0.85 um, against the lattice's 2 / (sqrt(3) l^2) = 1847.5;
- the closest two spheres (face-face, face-rim) over l;
- order: |S(G)| (max over the lattice's first reciprocal shell) of the 2 um platelet's face,
  the registry coupling max |S_big(G) S_small(G)| over the 12 rotations, and the ring peak
  max N |S(q)|^2 over every direction of |q| = |G| (about 10 for points with no order, N for a
  lattice: local order in any orientation shows here);

then runs the Fig. 5 face-face approach as static scans at the 12 paper rotations (default
law, ApproachProtocol defaults otherwise) and measures:

- spread: max over h >= 0.004 um of (max - min across rotations) / max |mean F| there;
- offset: (rotation mean - continuum) at the h >= 0.004 um where it is largest, / max |mean F|;
  continuum = N_small x 2 pi n D E(D) (D = h + thickness, n the lattice density);
- attraction spread: the repeatability map's (max - min) / |mean| of the peak attraction.

A second, LAMMPS-free table gives the density's spread over more seeds, and the same for
Lloyd iterations started straight from the Poisson disks (no equal-area transport).

Usage: nice .venv/bin/python benchmarks/arrangements.py [--out DIR] [--seeds 3] [--density-seeds 10]
Run folders go to ``--out`` (default /tmp/arrangements, outside the repository); results to
benchmarks/results/arrangements.md and arrangements.png.
"""

from __future__ import annotations

import argparse
import math
import os
import shlex
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from scipy.spatial import cKDTree

from clayflow.geometry import PlateletSpec, build_platelet, hexagon_distance_inside
from clayflow.geometry.arrangements import lloyd_relaxed
from clayflow.geometry.order import first_shell, registry_coupling, structure_factor
from clayflow.geometry.platelet import lattice_face_density
from clayflow.laws.continuum import sheet_force, sheet_force_transform
from clayflow.protocols.pair.approach import ApproachProtocol
from clayflow.protocols.runner import run as run_protocol

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

#: (label, arrangement, jitter): jitter is the rim row's along-rim jitter for rim-row arrangements
ARRANGEMENTS = (("jitter 0.8", "jitter", 0.8), ("poisson-disk", "poisson-disk", 0.4),
                ("blue-noise", "blue-noise", 0.4), ("lloyd", "lloyd", 0.4),
                ("spiral", "spiral", 0.4))
BEYOND_UM = 0.004  # the spread and offset are taken at h >= this (outside the contact branch)
FAR_UM = 0.008  # the spread at h >= this too (same scale): past the attraction peak
STRUCTURE_Q = (100.0, 200.0, 270.0)  # 1/um: where S(q) is shown (|G| = 290 1/um at l = 0.025)
GOAL = 0.01  # the aim: spread below 1 % of max |F|


def protocol_for(arrangement: str, jitter: float, seeds: tuple) -> ApproachProtocol:
    base = ApproachProtocol(method="static")
    return replace(base, big=replace(base.big, arrangement=arrangement, jitter=jitter, seed=seeds[0]),
                   small=replace(base.small, arrangement=arrangement, jitter=jitter, seed=seeds[1]))


def face_density(platelet, r0: float, r1: float) -> float:
    """Face spheres per um^2 at r0 <= r < r1 (um) from the platelet's centre."""
    r = np.hypot(*platelet.uv[~platelet.is_edge].T)
    return float(((r >= r0) & (r < r1)).sum() / (math.pi * (r1 ** 2 - r0 ** 2)))


def ring_peak(uv: np.ndarray, spacing_um: float, n_angles: int = 720) -> float:
    """max over directions of N |S(q)|^2 at |q| = the lattice's first-shell |G|."""
    g = 4.0 * math.pi / (math.sqrt(3.0) * spacing_um)
    t = np.linspace(0.0, math.pi, n_angles, endpoint=False)
    q = g * np.stack([np.cos(t), np.sin(t)], axis=1)
    return float(uv.shape[0] * (np.abs(structure_factor(uv, q)) ** 2).max())


def structure_factor_at(uv: np.ndarray, q_per_um: float, n_angles: int = 90) -> float:
    """S(q) = N |S(q)|^2 averaged over directions at |q| = q_per_um (1 for no correlations)."""
    t = np.linspace(0.0, math.pi, n_angles, endpoint=False)
    q = q_per_um * np.stack([np.cos(t), np.sin(t)], axis=1)
    return float(uv.shape[0] * (np.abs(structure_factor(uv, q)) ** 2).mean())


def law_weight_shares(law, distance_um: float, q_max: float = 800.0) -> list[float]:
    """Shares of int |f(q)|^2 q dq (f = the sheet force's transform at distance D) at
    q < 150, 150-290 and >= 290 1/um: which wave vectors of the layers' structure the force
    at D feels (the rotation spread of two independent layers goes as int f^2 S_big S_small)."""
    q = np.arange(0.0, q_max + 1.0, 5.0)
    f = np.abs(np.array([sheet_force_transform(law, k, [distance_um])[0] for k in q]))
    w = f ** 2 * q
    return [float(w[band].sum() / w.sum()) for band in (q < 150, (q >= 150) & (q < 290), q >= 290)]


def geometry_row(protocol: ApproachProtocol) -> dict:
    started = time.perf_counter()
    big = build_platelet(protocol.big)
    build_s = time.perf_counter() - started
    small = build_platelet(protocol.small)
    l = protocol.big.spacing_um
    face = big.uv[~big.is_edge]
    d_face = cKDTree(face).query(face, k=2)[0][:, 1].min()
    d_rim = cKDTree(big.uv[big.is_edge]).query(face)[0].min()
    coupling = max(registry_coupling(big.uv, build_platelet(replace(protocol.small, rotation_deg=a)).uv, l)
                   for a in protocol.rotations_deg)
    return {"build_s": build_s, "density_inner": face_density(big, 0.0, 0.5),
            "density_annulus": face_density(big, 0.5, 0.85),
            "min_face_face": d_face / l, "min_face_rim": d_rim / l,
            "s_first_shell": float(np.abs(structure_factor(face, first_shell(l))).max()),
            "coupling": coupling, "ring_peak": ring_peak(face, l), "n_small": small.n_spheres,
            **{f"S{q:g}": structure_factor_at(face, q) for q in STRUCTURE_Q}}


def approach_row(protocol: ApproachProtocol, run_dir: Path, n_small: int) -> dict:
    started = time.perf_counter()
    result = run_protocol(protocol, run_dir, overwrite=True, progress=lambda line: None, figures=False)
    wall = time.perf_counter() - started
    cases = list(result.analysis.curves.values())
    h = np.array([r["separation_um"] for r in cases[0]])
    forces = np.array([[r["normal_force_nN"] for r in case] for case in cases])
    beyond = h >= BEYOND_UM
    mean = forces.mean(axis=0)
    scale = np.abs(mean[beyond]).max()
    continuum = n_small * sheet_force(protocol.law, h + protocol.big.thickness_um,
                                      lattice_face_density(protocol.big.spacing_um))
    off = (mean - continuum)[beyond]
    peaks = [m["peak_attraction_nN"] for m in result.analysis.per_case.values()]
    return {"spread": float(np.ptp(forces, axis=0)[beyond].max() / scale),
            "spread_far": float(np.ptp(forces, axis=0)[h >= FAR_UM].max() / scale),
            "offset": float(off[np.argmax(np.abs(off))] / scale),
            "attraction_spread": float(np.ptp(peaks) / abs(np.mean(peaks))), "approach_s": wall}


def density_spread(arrangement: str, jitter: float, seeds: range) -> dict:
    """Mean and sd over seeds of the 2 um platelet's face density (r < 0.5, 0.5-0.85 um)."""
    inner, annulus = [], []
    for seed in seeds:
        p = build_platelet(PlateletSpec(arrangement=arrangement, jitter=jitter, seed=seed))
        inner.append(face_density(p, 0.0, 0.5))
        annulus.append(face_density(p, 0.5, 0.85))
    return {"inner": (np.mean(inner), np.std(inner)), "annulus": (np.mean(annulus), np.std(annulus))}


def lloyd_without_transport(seeds: range) -> dict:
    """As :func:`density_spread`, for 10 Lloyd iterations started from the Poisson disks."""
    inner, annulus = [], []
    for seed in seeds:
        p = build_platelet(PlateletSpec(arrangement="poisson-disk", seed=seed))
        circumradius = 1.0 + p.spec.spacing_um
        rim_band = p.spec.spacing_um * math.sqrt(3.0) / 4.0
        face = lloyd_relaxed(p.uv[~p.is_edge], lambda q: hexagon_distance_inside(q, circumradius, 0.0),
                             -rim_band, p.spec.spacing_um, circumradius + p.spec.spacing_um,
                             p.uv[p.is_edge])
        r = np.hypot(*face.T)
        inner.append((r < 0.5).sum() / (math.pi * 0.25))
        annulus.append(((r >= 0.5) & (r < 0.85)).sum() / (math.pi * (0.85 ** 2 - 0.25)))
    return {"inner": (np.mean(inner), np.std(inner)), "annulus": (np.mean(annulus), np.std(annulus))}


def chart(rows: list[dict], labels: list[str], path: Path) -> None:
    """Spread (h >= 0.004 um, filled; h >= 0.008 um, open) per seed pair and arrangement, with
    the medians as bars, on a log axis."""
    fig = Figure(figsize=(7.0, 4.2))
    ax = fig.add_subplot()
    for key, shift, style, name in (("spread", -0.12, "o", "h >= 0.004 um"),
                                    ("spread_far", 0.12, "s", "h >= 0.008 um")):
        for k, label in enumerate(labels):
            values = [r[key] for r in rows if r["label"] == label]
            ax.plot([k + shift] * len(values), values, style, color="C0" if key == "spread" else "C2",
                    mfc="none" if key == "spread_far" else None, alpha=0.8,
                    label=name if k == 0 else None)
            ax.plot([k + shift - 0.1, k + shift + 0.1], [np.median(values)] * 2, "-", color="C3", lw=2)
    ax.axhline(GOAL, color="grey", ls="--", lw=1, label="aim: 1 % of max |F|")
    ax.set_xticks(range(len(labels)), labels)
    ax.set_yscale("log")
    ax.set_ylabel("Face-face spread across 12 rotations\n(max - min) / max |F| (-)")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("Fig. 5 scene, l = 0.025 um: markers = seed pairs, bars = medians", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/arrangements"))
    parser.add_argument("--seeds", type=int, default=3, help="seed pairs (1, 2), (3, 4), ...")
    parser.add_argument("--density-seeds", type=int, default=10)
    parser.add_argument("--only", nargs="+", help="labels of the arrangements to run")
    parser.add_argument("--results", type=Path, default=Path(__file__).resolve().parent / "results")
    args = parser.parse_args(argv)
    header = machine_lines(shlex.join([os.path.relpath(sys.executable), *sys.argv]))
    chosen = [a for a in ARRANGEMENTS if not args.only or a[0] in args.only]
    seed_pairs = [(2 * k + 1, 2 * k + 2) for k in range(args.seeds)]
    rows = []
    for label, arrangement, jitter in chosen:
        for seeds in seed_pairs:
            protocol = protocol_for(arrangement, jitter, seeds)
            row = {"label": label, "seeds": seeds, **geometry_row(protocol)}
            row.update(approach_row(protocol, args.out / f"{arrangement}-{seeds[0]}", row["n_small"]))
            rows.append(row)
            print(label, seeds, {k: (round(v, 5) if isinstance(v, float) else v) for k, v in row.items()},
                  flush=True)
    density_seeds = range(1, args.density_seeds + 1)
    spreads = {label: density_spread(a, j, density_seeds) for label, a, j in chosen}
    spreads["lloyd from Poisson disks (no transport)"] = lloyd_without_transport(density_seeds)
    write_results(args.results, header, rows, spreads, chosen, seed_pairs, args.density_seeds, args.out)


def write_results(folder: Path, header, rows, spreads, chosen, seed_pairs, n_density, out) -> None:
    n = lattice_face_density(0.025)
    law = ApproachProtocol().law
    shares = {h: law_weight_shares(law, h + 0.04) for h in (0.0045, 0.008)}

    def med(label, key, fmt):
        values = [r[key] for r in rows if r["label"] == label]
        return f"{fmt.format(np.median(values))} ({fmt.format(min(values))} - {fmt.format(max(values))})"

    summary = ["| arrangement | face-face spread | spread h >= 0.008 um | offset from continuum | "
               "attraction spread | density r < 0.5 um (per um^2) | density 0.5-0.85 um | coupling | "
               "ring peak | S(q) at " + " / ".join(f"{q:g}" for q in STRUCTURE_Q) + " 1/um | "
               "min distance face / rim (l) | build (s) | approach (s) |", "|" + "---|" * 13]
    for label, _, _ in chosen:
        mine = [r for r in rows if r["label"] == label]
        summary.append(
            f"| {label} | {med(label, 'spread', '{:.4f}')} | {med(label, 'spread_far', '{:.4f}')} | "
            f"{med(label, 'offset', '{:+.4f}')} | "
            f"{med(label, 'attraction_spread', '{:.4f}')} | {med(label, 'density_inner', '{:.1f}')} | "
            f"{med(label, 'density_annulus', '{:.1f}')} | {med(label, 'coupling', '{:.2g}')} | "
            f"{med(label, 'ring_peak', '{:.3g}')} | "
            + " / ".join(f"{np.median([r[f'S{q:g}'] for r in mine]):.2f}" for q in STRUCTURE_Q) + " | "
            f"{min(r['min_face_face'] for r in mine):.2f} / {min(r['min_face_rim'] for r in mine):.2f} | "
            f"{np.median([r['build_s'] for r in mine]):.2f} | {np.median([r['approach_s'] for r in mine]):.1f} |")
    per_seed = ["| arrangement | seeds (big, small) | spread | spread h >= 0.008 um | offset | "
                "attraction spread | density r < 0.5 | density 0.5-0.85 | abs S(G) | coupling | ring peak |",
                "|" + "---|" * 11]
    for r in rows:
        per_seed.append(f"| {r['label']} | {r['seeds'][0]}, {r['seeds'][1]} | {r['spread']:.4f} | "
                        f"{r['spread_far']:.4f} | "
                        f"{r['offset']:+.4f} | {r['attraction_spread']:.4f} | {r['density_inner']:.1f} | "
                        f"{r['density_annulus']:.1f} | {r['s_first_shell']:.3f} | {r['coupling']:.2g} | "
                        f"{r['ring_peak']:.3g} |")
    density = ["| arrangement | r < 0.5 um: mean (sd) | relative sd | 0.5-0.85 um: mean (sd) | relative sd |",
               "|---|---|---|---|---|"]
    for label, s in spreads.items():
        (mi, si), (ma, sa) = s["inner"], s["annulus"]
        density.append(f"| {label} | {mi:.1f} ({si:.1f}) | {si / n:.2%} | {ma:.1f} ({sa:.1f}) | {sa / n:.2%} |")
    chart(rows, [label for label, _, _ in chosen], folder / "arrangements.png")
    text = ["# Arrangements without registry or density fluctuation: face-face repeatability", "",
            *header, f"- run folders: `{out}/<arrangement>-<big seed>/`", "",
            f"Default scene (D = 2 and 1 um, l = 0.025 um, default law), static scans at the 12 paper "
            f"rotations, {len(seed_pairs)} seed pairs (big, small) = "
            + ", ".join(f"({a}, {b})" for a, b in seed_pairs) + ". Median (min - max) "
            "over the seed pairs. spread = max over h >= 0.004 um of (max - min across rotations) / "
            "max |rotation-mean F| there; offset = (rotation mean - continuum N_small 2 pi n D E(D)) "
            "where largest, same scale; attraction spread = (max - min) / |mean| of the peak "
            "attraction (the repeatability map's metric); density = face spheres per um^2 of the "
            f"2 um platelet (lattice {n:.1f}); coupling = max over rotations of |S_big(G) S_small(G)| "
            "at the fixed lattice's first shell; ring peak = max over directions of N |S(q)|^2 at "
            "|q| = |G| (about 10 without order, N = 4921 for the lattice); min distance over all "
            "seeds; build = the 2 um platelet; approach = the 12-rotation run incl. analysis.", "",
            *summary, "", "![spread against arrangement](arrangements.png)", "",
            "Which structure the force feels: shares of int |f(q)|^2 q dq, f = the default law's "
            "sheet-force transform (clayflow.laws.continuum.sheet_force_transform), at q < 150 / "
            "150-290 / >= 290 1/um: "
            + "; ".join(f"h = {h:g} um: " + " / ".join(f"{v:.2f}" for v in w) for h, w in shares.items())
            + ". With no two spheres at one place, int (1 - S) d^2q / (2 pi)^2 = n: S(q) near 0 "
            f"up to sqrt(4 pi n) = {math.sqrt(4 * math.pi * n):.0f} 1/um takes all of it, and a "
            "wider hole has to be paid for by S > 1 beyond it (the ring near |G| of blue noise "
            "and Lloyd points, a lattice's Bragg peaks).", "", "Per seed pair:", "",
            *per_seed, "", f"Face density of the 2 um platelet over seeds 1-{n_density} (LAMMPS-free):",
            "", *density, ""]
    (folder / "arrangements.md").write_text("\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
