"""Coarse platelets calibrated to fine ones (issue 14), at several coarsening factors.

The fine platelets: the assembly demo's (benchmarks/assembly_demo.py), 0.04 um thick at spacing
0.025 um, as a fixed 0.4 um and a driven 0.3 um platelet (the demo's largest and mean
diameters), Poisson disks (seeds 11 and 12; the calibration's arrangement: straight rims), the
default barrier-well law on every pair. For each factor ``calibrate_coarse`` measures the fine
FF / EF / EE curves, calibrates the coarse laws to them, validates them together on held-out
cases, and times the same 30-platelet assembly (D uniform 0.2-0.4 um, built at solids
fraction 0.05, compressed isotropically at -0.4 /us for 1 us) of fine and of coarse platelets.
With ``--large`` it also runs face-face on the default scene (2 um and 1 um platelets).

    python benchmarks/coarse_platelets.py [--factors 1.25,1.5] [--large] [--out runs/coarse-bench]
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

from clayflow.campaigns.calibrate.coarse import (INTERACTIONS, calibrate_coarse,  # noqa: E402
                                                 friction_scene)
from clayflow.errors import CalibrationError  # noqa: E402
from clayflow.geometry import PlateletSpec  # noqa: E402
from clayflow.laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM  # noqa: E402
from clayflow.laws.tangential import PAPER_MU_S  # noqa: E402
from clayflow.protocols.pair.approach import ApproachProtocol  # noqa: E402
from clayflow.scenes.assembly import AssemblySpec  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "coarse_platelets.md"
FINE = PlateletSpec(0.3, arrangement="poisson-disk")


def scene(big_um: float, small_um: float) -> ApproachProtocol:
    from dataclasses import replace

    return ApproachProtocol(big=replace(FINE, diameter_um=big_um, seed=11),
                            small=replace(FINE, diameter_um=small_um, seed=12))


def shear(factor: float):
    """What ``calibrate coarse --friction`` shears: the 0.3 um platelet on a 0.8 um one, the
    paper's loads x 0.09 (the face area against 1 um), Coulomb mu_s 0.18, two coarse spacings."""
    return friction_scene(scene(0.4, 0.3), factor, PAPER_MU_S, DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM)


def retime(cost_dir: Path, repeats: int) -> dict:
    """Each cost deck rerun as ``lmp -in`` (fine, coarse, fine, ...), ``repeats`` times each:
    (us of CPU per platelet-step, loop time x LAMMPS's own CPU use, the least of the repeats;
    the loop time; the CPU use %). On shared cores the loop time of one run varies 2x: the CPU
    time it got is the steadier measure."""
    from clayflow.analysis.logs import read_runs

    best = {}
    for k in range(repeats):
        for name in ("fine", "coarse"):
            deck = cost_dir / f"{name}-compress" / "deck"
            scratch = cost_dir / f"retime-{name}-{k}"
            scratch.mkdir(exist_ok=True)
            subprocess.run([str(Path(sys.executable).with_name("lmp")), "-in",
                            "in.assembly-compress-iso.lmp", "-var", "deck", ".", "-var", "out",
                            str(scratch.resolve()), "-log", str((scratch / "log.lammps").resolve()),
                            "-screen", "none"], cwd=deck, check=True)
            n = json.loads((deck / "assembly.json").read_text())["n_platelets"]
            runs = [r for r in read_runs(scratch / "log.lammps") if r["steps"] > 1]
            cost = 1e6 * sum(r["loop_s"] for r in runs) / sum(r["steps"] for r in runs) / n
            cpu = runs[-1]["cpu_percent"]
            if name not in best or cost * cpu < best[name][0] * 100:
                best[name] = (cost * cpu / 100, cost, cpu)
    return best


def calibrate(name: str, fine, factor: float, out: Path, **options) -> tuple[dict, float]:
    started = time.perf_counter()
    try:
        calibrate_coarse(fine, factor, out / name, progress=print, **options)
    except CalibrationError as exc:
        print(f"{name}: {exc}")
    return json.loads((out / name / "calibration.json").read_text()), time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--factors", default="1.25,1.5")
    parser.add_argument("--large", action="store_true", help="also face-face on 2 and 1 um")
    parser.add_argument("--out", type=Path, default=Path("runs/coarse-bench"))
    parser.add_argument("--results", type=Path, default=RESULTS)
    parser.add_argument("--repeats", type=int, default=3, help="lmp -in reruns of each cost deck")
    args = parser.parse_args()
    factors = [float(f) for f in args.factors.split(",")]
    header = machine_lines("python benchmarks/coarse_platelets.py " + " ".join(sys.argv[1:]))
    cost = AssemblySpec(n_platelets=30, platelet=FINE, diameters_um=(0.2, 0.4), solids_fraction=0.05)
    runs = {f: calibrate(f"assembly-size-x{f:g}", scene(0.4, 0.3), f, args.out, cost_assembly=cost,
                         shear=shear(f), recalibrate_mu_s=True) for f in factors}
    large = {f: calibrate(f"default-scene-ff-x{f:g}", scene(2.0, 1.0), f, args.out,
                          interactions=("face-face",)) for f in factors} if args.large else {}
    lines = ["# Coarse platelets calibrated to fine ones", "", *header, "",
             "Fine: 0.4 um fixed and 0.3 um driven platelets (the assembly demo's largest and mean "
             "diameters), thickness 0.04 um, spacing 0.025 um, Poisson disks, barrier-well law "
             "on every pair; face-face at the 12 paper rotations, edge-face at 4 rotations x 3 "
             "offsets, edge-edge coplanar at 4 offsets (offsets over one coarse spacing), each "
             "held out on as many cases between. Errors are max |mean - target| / max |target| "
             "outside the contact branch; the target is the fine platelets' mean over the fitted "
             "cases; the fine floor is the fine platelets' own held-out mean against it; held "
             "out = the coarse laws together on the held-out cases. Pairs at contact: sphere "
             "pairs in the neighbour list (cutoff + skin) between the platelets at h = 0, mean "
             "over the held-out cases.", "",
             "| factor | spheres small / big (rim) | interaction | fine floor | coarse fitted | "
             "coarse held out | spread fine / coarse | within (tolerance) | pairs at contact "
             "fine / coarse |", "|---|---|---|---|---|---|---|---|---|"]
    for f, (r, wall) in runs.items():
        s = r["spheres"]["coarse"]
        for name in (i for i in INTERACTIONS if i in r["interactions"]):  # JSON sorts keys
            e = r["interactions"][name]
            lines.append(f"| {f:g} | {s['small']} / {s['big']} ({s['small_edge']}) | {name} | "
                         f"{e['fine_floor']:.3g} | {e['fitted']:.3g} | {e['held_out']:.3g} | "
                         f"{e['spread_fine']:.3g} / {e['spread_coarse']:.3g} | "
                         f"{'yes' if e['within'] else 'no'} ({e['tolerance']:g}) | "
                         f"{e['contact_pairs_fine']:.0f} / {e['contact_pairs_coarse']:.0f} |")
    lines += ["", "How each interaction degrades as the factor grows: the coarse held-out error over "
              "the fine floor, and the coarse spread across cases over the fine one "
              "(docs/calibration.md says why face-face goes first):", "",
              "| interaction | " + " | ".join(f"x{f:g}: error / floor, spread ratio" for f in factors)
              + " |", "|---|" + "---|" * len(factors)]
    for name in INTERACTIONS:
        cells = []
        for f in factors:
            e = runs[f][0]["interactions"][name]
            cells.append(f"{e['held_out'] / e['fine_floor']:.2f}, {e['spread_coarse'] / e['spread_fine']:.2f}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    fine_s = next(iter(runs.values()))[0]["spheres"]["fine"]
    lines += ["", f"Fine spheres small / big (rim): {fine_s['small']} / {fine_s['big']} "
              f"({fine_s['small_edge']}).", "",
              "Cost: the same 30-platelet assembly (D 0.2-0.4 um) of fine and of coarse platelets, "
              "compressed isotropically for 1 us of simulated time, one rank (LAMMPS loop time).", "",
              "| factor | spheres / platelet fine / coarse | pairs within cutoff / platelet fine / coarse "
              "| timestep (us) fine / coarse | us per platelet-step fine / coarse | ratio per step "
              "| ratio per simulated us | LAMMPS CPU use fine / coarse (%) | wall of this "
              "invocation (s; finished runs are reused) |", "|---|---|---|---|---|---|---|---|---|"]
    retimed = {f: retime(args.out / f"assembly-size-x{f:g}" / "cost", args.repeats) for f in factors}
    for f, (r, wall) in runs.items():
        c, q = r["cost"]["fine"], r["cost"]["coarse"]
        ratio = r["cost"]["ratio"]
        lines.append(f"| {f:g} | {c['spheres_per_platelet']:.1f} / {q['spheres_per_platelet']:.1f} | "
                     f"{c['pairs_per_platelet']:.1f} / {q['pairs_per_platelet']:.1f} | "
                     f"{c['timestep_us']:.3g} / {q['timestep_us']:.3g} | "
                     f"{c['us_per_platelet_step']:.3g} / {q['us_per_platelet_step']:.3g} | "
                     f"{ratio['us_per_platelet_step']:.2f}x | {ratio['us_per_platelet_per_us']:.2f}x | "
                     f"{c.get('cpu_percent')} / {q.get('cpu_percent')} | {wall:.0f} |")
    lines += ["", f"The same decks rerun as `lmp -in`, fine and coarse alternately, {args.repeats} "
              "times each: CPU time per platelet-step = loop time x LAMMPS's own CPU use, the "
              "least of the repeats (a single loop time on the shared cores varies up to 2x):", "",
              "| factor | CPU us per platelet-step fine / coarse | its loop time (us) fine / coarse "
              "| CPU use (%) fine / coarse | ratio per step | ratio per simulated us |",
              "|---|---|---|---|---|---|"]
    for f, best in retimed.items():
        c, q = runs[f][0]["cost"]["fine"], runs[f][0]["cost"]["coarse"]
        per_step = best["fine"][0] / best["coarse"][0]
        lines.append(f"| {f:g} | {best['fine'][0]:.3g} / {best['coarse'][0]:.3g} | "
                     f"{best['fine'][1]:.3g} / {best['coarse'][1]:.3g} | {best['fine'][2]} / "
                     f"{best['coarse'][2]} | {per_step:.2f}x | "
                     f"{per_step * q['timestep_us'] / c['timestep_us']:.2f}x |")
    lines += ["", "Friction: the 0.3 um platelet sheared on a 0.8 um one (the paper's loads x 0.09, the "
              "face area against 1 um; travel two coarse spacings), Coulomb mu_s 0.18 (the "
              "paper's) and k_t 20 nN/um on every pair; the coarse laws with the fine mu_s, and "
              "the coarse mu_s recalibrated to the fine mu_p.", "",
              "| factor | mu_p fine | mu_p coarse, same mu_s | strength at zero load fine / coarse (nN) "
              "| coarse mu_s for the fine mu_p | its mu_p | its strength (nN) |",
              "|---|---|---|---|---|---|---|"]
    for f, (r, wall) in runs.items():
        fr = r["friction"]
        fi, co, re_ = fr["fine"], fr["coarse"], fr.get("recalibrated", {})
        lines.append(f"| {f:g} | {fi['mu_p']:.4f} +- {fi['mu_p_std_error']:.4f} | {co['mu_p']:.4f} +- "
                     f"{co['mu_p_std_error']:.4f} | {fi['strength_nN']:.3g} / {co['strength_nN']:.3g} | "
                     + (f"{re_['mu_s']:.4f} | {re_['mu_p']:.4f} | {re_['strength_nN']:.3g} |" if "mu_s" in re_
                        else f"not reached: {re_.get('message', '')} | | |"))
    if large:
        lines += ["", "Default scene (2 um fixed, 1 um driven), face-face only:", "",
                  "| factor | spheres small / big | fine floor | coarse fitted | coarse held out | "
                  "spread fine / coarse | wall (s) |", "|---|---|---|---|---|---|---|"]
        for f, (r, wall) in large.items():
            s, e = r["spheres"]["coarse"], r["interactions"]["face-face"]
            lines.append(f"| {f:g} | {s['small']} / {s['big']} | {e['fine_floor']:.3g} | "
                         f"{e['fitted']:.3g} | {e['held_out']:.3g} | {e['spread_fine']:.3g} / "
                         f"{e['spread_coarse']:.3g} | {wall:.0f} |")
    figures = []
    for f in factors:
        source = args.out / f"assembly-size-x{f:g}" / "figures" / "coarse.png"
        target = args.results.with_name(f"coarse_platelets_x{f:g}.png")
        shutil.copyfile(source, target)
        figures.append(f"![factor {f:g}]({target.name})")
    lines += ["", *figures, ""]
    args.results.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
