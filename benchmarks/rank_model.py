"""A per-rank cost model of an assembly step, fitted on the 1- and 2-rank runs of
benchmarks/step_cost.py (``--parts ranks``), checked against them, and used to predict 8-64
ranks for the same assemblies.

Per rank, with n local and g ghost spheres (ns per step):

    t(n, g) = w n + b g

- w, the work per local sphere-step (pair, neighbour lists, rigid/small and the other fixes,
  output), is the stage's own: measured on 1 rank, its non-Comm sections over N;
- b, the cost per ghost sphere-step (ghost exchange at every step, borders at every list
  build), is one number for all stages: the Comm section per rank against the ghosts per rank,
  least squares through 0 over the 1- and 2-rank runs of every stage (at 1 rank the ghosts are
  the periodic self-images);
- the slowest rank sets the step: n is the most spheres any rank holds.

Times are CPU ns (ns x LAMMPS's CPU use): the 2 cores these were measured on were shared with
other work, and each rank had a third to two thirds of a core; CPU time is what a rank costs on
a core of its own. MPICH spins while it waits, so a rank waiting for a descheduled partner
counts that as CPU: the 2-rank costs are upper bounds.

Checks: each stage's 1-rank Comm against b g_1, and its 2-rank step per rank against
t(n_max, g_2) (6 Comm sections fit 1 number; the 2-rank steps are not fitted).

Predictions: LAMMPS's processor grid (the factorisation of P with the least subdomain surface;
``* * 1`` for a walled box), spheres spread evenly over the region they fill (the box along
periodic axes, the span of the sphere centres along walled ones), ghosts = the spheres in the
shell of width r_g (the ghost cutoff) around a subdomain along every periodic or split axis.
Latency and the network are left out: MPI between ranks of one node, as measured.

    python benchmarks/rank_model.py            # reads results/step_cost.json, writes results/rank_model.md
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import sys
from pathlib import Path

import numpy as np

from clayflow.scenes.datafile import read_data_state

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402
from step_cost import JSON  # noqa: E402

HERE = Path(__file__).resolve().parent
RANKS = (1, 2, 8, 16, 32, 64)
WORK = ("Pair", "Neigh", "Modify", "Output", "Other")


def grid(ranks: int, lengths, split_z: bool) -> tuple[int, int, int]:
    """LAMMPS's processor grid: the factorisation px py pz = ranks with the least subdomain
    surface (pz = 1 when ``split_z`` is False: ``processors * * 1``).

    >>> grid(2, (1.0, 1.0, 2.0), split_z=True), grid(2, (1.0, 1.0, 2.0), split_z=False)
    ((1, 1, 2), (2, 1, 1))
    """
    best = None
    for px, py in itertools.product(range(1, ranks + 1), repeat=2):
        if ranks % (px * py):
            continue
        pz = ranks // (px * py)
        if pz > 1 and not split_z:
            continue
        a, b, c = lengths[0] / px, lengths[1] / py, lengths[2] / pz
        area = a * b + b * c + a * c
        if best is None or area < best[0] - 1e-12:
            best = (area, (px, py, pz))
    return best[1]


def ghosts_per_rank(ranks: int, box, span, periodic, n_spheres: int, cutoff: float) -> dict:
    """Grid, spheres and ghosts per rank (uniform density over ``span``: the extent the
    spheres fill along each axis)."""
    split_z = bool(periodic[2])
    p = grid(ranks, box, split_z)
    sub = [span[k] if p[k] == 1 else box[k] / p[k] for k in range(3)]
    density = n_spheres / float(np.prod(span))
    grown = [sub[k] + (2.0 * cutoff if (periodic[k] or p[k] > 1) else 0.0) for k in range(3)]
    n = n_spheres / ranks
    return {"grid": p, "n": n, "g": density * (float(np.prod(grown)) - float(np.prod(sub)))}


def geometry(out: Path, stage: str) -> dict:
    """Box, sphere span, periodic axes, spheres and ghost cutoff of a stage's start state."""
    deck = out / f"{stage}-planned"
    summary = json.loads((deck / "deck" / "assembly.json").read_text())
    state = read_data_state(deck / "deck" / "data" / "start.data")
    box = [h - lo for lo, h in zip(state["box_lo"], state["box_hi"])]
    xyz = state["xyz"]
    thickness = summary["thickness_um"]
    span = [box[k] if summary["periodic"][k] else float(np.ptp(xyz[:, k])) + thickness
            for k in range(3)]
    plan = json.loads((deck / "statepoint.json").read_text())["inputs"]["plan"]
    return {"box": box, "span": span, "periodic": summary["periodic"],
            "n_spheres": summary["n_spheres"], "ghost_cutoff_um": plan["ghost_cutoff_um"]}


def cpu(run: dict) -> float:
    """The median CPU use of a run's repeats (a fraction of a core per rank)."""
    return statistics.median(run["cpu_percent"]) / 100.0


def fit(ranks: dict) -> dict:
    """w per stage and one b (CPU ns: ns x CPU use, what a rank costs on a core of its own);
    the checks at 1 and 2 ranks."""
    w, xs, ys = {}, [], []
    for stage, r in ranks.items():
        one = r["np1"]
        w[stage] = sum(one["sections"][k] for k in WORK) * cpu(one)  # 1 rank: n = N
        for run in (r["np1"], r["np2"]):
            xs.append(run["per_rank"]["Nghost"]["ave"])
            ys.append(run["sections"]["Comm"] * run["atoms"] * cpu(run))  # CPU ns per rank-step
    b = float(np.dot(xs, ys) / np.dot(xs, xs))
    checks = {}
    for stage, r in ranks.items():
        one, two = r["np1"], r["np2"]
        g1 = one["per_rank"]["Nghost"]["ave"]
        n2, g2 = two["per_rank"]["Nlocal"]["max"], two["per_rank"]["Nghost"]["ave"]
        measured = two["ns"] * cpu(two)  # CPU ns per step per rank, over all spheres
        predicted = (w[stage] * n2 + b * g2) / two["atoms"]
        checks[stage] = {"comm1_measured": one["sections"]["Comm"] * cpu(one),
                         "comm1_model": b * g1 / one["atoms"],
                         "np1_measured": one["ns"] * cpu(one),
                         "np1_model": (w[stage] * one["atoms"] + b * g1) / one["atoms"],
                         "np2_measured": measured, "np2_model": predicted,
                         "error": predicted / measured - 1.0, "g1": g1, "g2": g2, "n2": n2,
                         "cpu1": cpu(one), "cpu2": cpu(two)}
    return {"w": w, "b": b, "checks": checks}


def predict(model: dict, geo: dict, stage: str) -> list[dict]:
    rows = []
    t1 = None
    for p in RANKS:
        r = ghosts_per_rank(p, geo["box"], geo["span"], geo["periodic"], geo["n_spheres"],
                            geo["ghost_cutoff_um"])
        t = model["w"][stage] * r["n"] + model["b"] * r["g"]  # ns per step
        t1 = t if p == 1 else t1
        rows.append({**r, "ranks": p, "ms_per_step": t * 1e-6, "speedup": t1 / t,
                     "efficiency": t1 / t / p})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/step-cost"),
                        help="step_cost.py's scratch folder (the stage decks)")
    parser.add_argument("--json", type=Path, default=JSON)
    parser.add_argument("--results", type=Path, default=HERE / "results" / "rank_model.md")
    args = parser.parse_args()
    ranks = json.loads(args.json.read_text())["ranks"]["results"]
    model = fit(ranks)
    lines = ["# A per-rank cost model of an assembly step, fitted on 1 and 2 ranks", "",
             *machine_lines("python benchmarks/rank_model.py")[:3],
             "- fitted on the `--parts ranks` runs of benchmarks/results/step_cost.md "
             "(their load is there); CPU ns = ns x LAMMPS's CPU use", "",
             f"t(n, g) = w n + b g per rank; b = **{model['b']:.1f} CPU ns per ghost sphere-step** "
             "(one for all stages: the Comm sections of the 1- and 2-rank runs)", "",
             "| stage | w (CPU ns per local sphere-step) | CPU use 1 / 2 ranks | ghosts, 1 rank | "
             "Comm 1 rank: measured / b g | 1 rank step: measured / model | 2 ranks: most "
             "spheres, ghosts | 2 ranks step (CPU ns per sphere-step): measured / model | error |",
             "|---|---|---|---|---|---|---|---|---|"]
    for stage, c in model["checks"].items():
        lines.append(f"| {stage} | {model['w'][stage]:.0f} | {c['cpu1']:.2f} / {c['cpu2']:.2f} | "
                     f"{c['g1']:.0f} | {c['comm1_measured']:.0f} / {c['comm1_model']:.0f} | "
                     f"{c['np1_measured']:.0f} / {c['np1_model']:.0f} | {c['n2']:.0f}, {c['g2']:.0f} | "
                     f"{c['np2_measured']:.0f} / {c['np2_model']:.0f} | {100 * c['error']:+.0f} % |")
    lines += ["", "## Predicted (one node, latency left out)", "",
              "| stage | ranks | grid | spheres per rank | ghosts per rank | ghosts per local | CPU ms per step | speed-up | efficiency |",
              "|---|---|---|---|---|---|---|---|---|"]
    for stage in ranks:
        geo = geometry(args.out.resolve(), stage)
        for r in predict(model, geo, stage):
            lines.append(f"| {stage} | {r['ranks']} | {' x '.join(map(str, r['grid']))} | "
                         f"{r['n']:.0f} | {r['g']:.0f} | {r['g'] / r['n']:.2f} | "
                         f"{r['ms_per_step']:.2f} | {r['speedup']:.2f} | {r['efficiency']:.2f} |")
    args.results.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
