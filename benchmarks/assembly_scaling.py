"""Costs and scaling of assembly runs: 1 vs 2 ranks, per platelet-step and per sphere-step,
against a two-platelet approach step, and what a coarser sphere spacing saves.

A. **1 vs 2 ranks**, the same deck as ``lmp -in`` and ``mpirun -np 2 lmp -in``, runs interleaved
   (1, 2, 1, 2, ...; ``--repeats`` pairs), no snapshots, no checkpoints:
   - dense: 1-D compression continued from the 200-platelet demo's end state
     (``benchmarks/assembly_demo.py``) at -0.002 /us for ``--steps`` steps;
   - sparse: the demo's built assembly (solids fraction 0.05) settling for ``--steps`` steps.
   From each log: loop time, the timing breakdown (average and slowest rank), atoms and ghosts
   per rank, CPU use. Medians over repeats; ratio = median 1-rank / median 2-rank loop time.
B. **A two-platelet approach step** (the default scene, D = 2 and 1 um, dynamic method, one
   rotation, ``--approach-steps`` steps) as ``lmp -in``, interleaved with the dense 1-rank runs:
   ms/step and ns per sphere-step from its log (the atoms LAMMPS integrates and interacts).
C. **Spacing and arrangement at assembly scale**: 200 platelets (D 0.2-0.4 um) in a periodic box
   at solids fraction 0.05, compressed isotropically at -0.5 /us to about 0.2, in-process, for
   l = 0.025 um jitter 0.8 (the default), l = 0.025 um Poisson disk, and l = 0.035 um jitter 0.8
   with the law scaled by (l / 0.025)^4 (``clayflow.laws.scaled.ScaledLaw``: the continuum
   face-face platelet law unchanged, as ``clayflow.campaigns.tradeoff`` does): spheres, build time,
   ms/step, costs, and the end state (pressure, contacts, fabric) side by side.
D. **The coarser spacing on two platelets**: static face-face approach of the default scene,
   jitter 0.8, rotations 0 and 30 deg, l = 0.025 and 0.035 um (law scaled as in C): zero-force
   separation, peak attraction and barrier, and their difference.

Results go to ``--results`` (JSON, every run's numbers) and are rendered into the markdown
next to it (``assembly_scaling.md``; its "Reading" section is kept across renders). Parts run
separately keep the other parts' results.

Usage: python benchmarks/assembly_scaling.py [--demo DIR] [--out DIR] [--results FILE]
       [--repeats N] [--steps N] [--parts ABCD]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from clayflow import engine
from clayflow.analysis.logs import read_runs
from clayflow.geometry import PlateletSpec
from clayflow.laws import BarrierWellLaw
from clayflow.laws.scaled import ScaledLaw
from clayflow.protocols.pair.approach import ApproachProtocol
from clayflow.protocols.assembly.compress import IsotropicCompression
from clayflow.protocols.assembly.compress import OedometricCompression
from clayflow.protocols.assembly.settle import SettleProtocol
from clayflow.protocols.runner import open_run_folder
from clayflow.scenes.assembly import AssemblySpec, build_assembly
from clayflow.campaigns.tradeoff.settings import apply_setting
from clayflow.protocols.runner import run as run_protocol

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

SECTIONS = ("Pair", "Neigh", "Comm", "Modify", "Output", "Other")
#: solids fractions at which the spacing variants' pressures are compared (both reach them)
PHI_COMPARE = (0.12, 0.15, 0.17)


def write_deck(protocol, folder: Path) -> Path:
    """The protocol's run folder with its deck (nothing run); the deck file."""
    protocol.check()
    with open_run_folder(protocol, folder, overwrite=True) as run:
        paths = protocol.write_deck(run.deck)
    return Path(paths[0]).resolve() if isinstance(paths, list) else (run.deck / f"in.{protocol.kind}.lmp").resolve()


def run_deck(deck: Path, out: Path, nprocs: int) -> dict:
    """``[mpirun -np N] lmp -in deck`` from its folder into ``out``; the main run of its log."""
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    log = out / "log.lammps"
    started = time.perf_counter()
    engine.run_lmp(deck, cwd=deck.parent, nprocs=nprocs,
                   variables={"deck": deck.parent, "out": out.resolve()}, log_file=log)
    wall = time.perf_counter() - started
    runs = [r for r in read_runs(log) if r["steps"] > 1]
    main = max(runs, key=lambda r: r["steps"])
    return {**main, "wall_s": wall}


def summarise(rows: list[dict]) -> dict:
    """Medians over repeats: loop time, ms/step, per-section ms/step (avg and max rank)."""
    steps = rows[0]["steps"]
    med = lambda xs: statistics.median(xs)  # noqa: E731
    out = {"steps": steps, "atoms": rows[0]["atoms"], "procs": rows[0]["procs"],
           "loop_s": [r["loop_s"] for r in rows], "loop_median_s": med([r["loop_s"] for r in rows]),
           "cpu_percent": [r["cpu_percent"] for r in rows],
           "nlocal": rows[0]["per_rank"].get("Nlocal", {}).get("ave"),
           "nghost": rows[0]["per_rank"].get("Nghost", {}).get("ave")}
    out["ms_per_step"] = 1e3 * out["loop_median_s"] / steps
    out["sections_avg"] = {k: 1e3 * med([r["sections"][k]["avg"] for r in rows]) / steps
                           for k in SECTIONS if k in rows[0]["sections"]}
    out["sections_max"] = {k: 1e3 * med([r["sections"][k]["max"] for r in rows]) / steps
                           for k in SECTIONS if k in rows[0]["sections"] and rows[0]["sections"][k]["max"] is not None}
    return out


def part_ab(demo: Path, out: Path, repeats: int, steps: int, approach_steps: int) -> dict:
    decks = {
        "dense": write_deck(OedometricCompression(source=str(demo / "compress"), n_steps=steps,
                                                  strain_rate_per_us=-0.002, dump_every=0,
                                                  checkpoint_every=0, record_every=200),
                            out / "dense"),
        "sparse": write_deck(SettleProtocol(source=str(demo / "build"), n_steps=steps, dump_every=0,
                                            checkpoint_every=0, record_every=200), out / "sparse"),
    }
    approach = ApproachProtocol(rotations_deg=(0.0,), method="dynamic", n_steps=approach_steps)
    write_deck(approach, out / "approach")
    approach_deck = (out / "approach" / "deck" / f"{approach.case_tags()[0]}.lmp").resolve()
    rows = {(name, n): [] for name in decks for n in (1, 2)}
    approach_rows = []
    for repeat in range(repeats):
        for name, deck in decks.items():
            for n in (1, 2):
                r = run_deck(deck, out / name / f"raw-np{n}-r{repeat}", n)
                rows[(name, n)].append(r)
                print(f"repeat {repeat + 1} {name} np{n}: {r['loop_s']:.2f} s ({r['cpu_percent']} % CPU)", flush=True)
            if name == "dense":
                r = run_deck(approach_deck, out / "approach" / f"raw-r{repeat}", 1)
                approach_rows.append(r)
                print(f"repeat {repeat + 1} approach: {r['loop_s']:.2f} s", flush=True)
    slim = lambda r: {k: r[k] for k in ("loop_s", "cpu_percent", "steps", "atoms", "procs",  # noqa: E731
                                        "sections", "per_rank", "wall_s")}
    return {"runs": {f"{name}-np{n}": summarise(v) for (name, n), v in rows.items()},
            "rows": {f"{name}-np{n}": [slim(r) for r in v] for (name, n), v in rows.items()},
            "approach": summarise(approach_rows),
            "approach_atoms_note": f"{approach_rows[0]['atoms']} atoms (driven platelet + the fixed "
                                   "one cropped to its reach)"}


def part_c(out: Path) -> list[dict]:
    base = AssemblySpec(n_platelets=200, solids_fraction=0.05, seed=3)
    variants = [
        ("l = 0.025 um, jitter 0.8 (default)", base.platelet, BarrierWellLaw()),
        ("l = 0.025 um, Poisson disk", replace(base.platelet, arrangement="poisson-disk", jitter=0.4),
         BarrierWellLaw()),
        ("l = 0.03 um, jitter 0.8, law x (0.03/0.025)^4", replace(base.platelet, spacing_um=0.03),
         ScaledLaw(BarrierWellLaw(), (0.03 / 0.025) ** 4)),
        ("l = 0.035 um, jitter 0.8, law x (0.035/0.025)^4", replace(base.platelet, spacing_um=0.035),
         ScaledLaw(BarrierWellLaw(), (0.035 / 0.025) ** 4)),
    ]
    rows = []
    for k, (label, platelet, law) in enumerate(variants):
        spec = replace(base, platelet=platelet)
        started = time.perf_counter()
        assembly = build_assembly(spec)
        build_s = time.perf_counter() - started
        protocol = IsotropicCompression(source=spec, law=law, n_steps=2800,
                                        strain_rate_per_us=-0.5, dump_every=0, checkpoint_every=0)
        result = run_protocol(protocol, out / f"spacing-{k}", overwrite=True, progress=lambda s: None, figures=False)
        s = result.analysis.summary()
        c = s["costs"]
        curve = result.analysis.curves
        at = {f"pressure_at_phi_{phi:g}_kPa": float(np.interp(phi, curve["solids_fraction"],
                                                              curve["pressure_kPa"]))
              for phi in PHI_COMPARE}
        rows.append({"label": label, "spheres": assembly.n_atoms,
                     "spheres_per_platelet": assembly.n_atoms / assembly.n_platelets,
                     "build_s": build_s, "timestep_us": protocol.plan.timestep_us,
                     "steps": c["steps"], "ms_per_step": c["ms_per_step"],
                     "us_per_platelet_step": c["us_per_platelet_step"],
                     "ns_per_sphere_step": c["ns_per_sphere_step"],
                     "ms_per_us": c["ms_per_step"] / protocol.plan.timestep_us,
                     "solids_fraction": s["final_record"]["solids_fraction"],
                     "pressure_kPa": s["final_record"]["pressure_kPa"],
                     "coordination": s["final_contacts"]["coordination"],
                     "fractions": s["final_contacts"]["fractions"],
                     "S_z": s["final_orientation"]["S_z"], **at})
        print(label, json.dumps(rows[-1]), flush=True)
    return rows


def part_d(out: Path) -> list[dict]:
    base = ApproachProtocol(big=PlateletSpec(diameter_um=2.0, seed=1, jitter=0.8),
                            small=PlateletSpec(diameter_um=1.0, seed=2, jitter=0.8),
                            rotations_deg=(0.0, 30.0), method="static")
    rows = []
    for spacing in (0.025, 0.03, 0.035):
        protocol = apply_setting(base, {"spacing_um": spacing}) if spacing != 0.025 else base
        started = time.perf_counter()
        result = run_protocol(protocol, out / f"approach-l{spacing}", overwrite=True, progress=lambda s: None,
                              figures=False)
        wall = time.perf_counter() - started
        for tag, case in result.analysis.per_case.items():
            rows.append({"spacing_um": spacing, "case": tag, "wall_s": wall,
                         **{k: case["metrics"][k] if "metrics" in case else case[k]
                            for k in ("zero_force_separation_um", "peak_attraction_nN", "peak_repulsion_nN")}})
        print(spacing, rows[-2:], flush=True)
    return rows


def uncontended(rows: dict, name: str, cpu_min: float = 90.0) -> dict:
    """Interleaved pairs (1 rank, 2 ranks) of one state where both runs had at least
    ``cpu_min`` % CPU: their loop times, the median ratio, and the fastest 2-rank run."""
    one, two = rows[f"{name}-np1"], rows[f"{name}-np2"]
    pairs = [(a, b) for a, b in zip(one, two) if a["cpu_percent"] >= cpu_min and b["cpu_percent"] >= cpu_min]
    all_ratios = [a["loop_s"] / b["loop_s"] for a, b in zip(one, two)]
    out = {"all_ratios": all_ratios, "median_ratio_all": statistics.median(all_ratios),
           "uncontended_pairs": len(pairs)}
    if pairs:
        ratios = [a["loop_s"] / b["loop_s"] for a, b in pairs]
        out.update(ratios=ratios, median_ratio=statistics.median(ratios),
                   one=min((a for a, _ in pairs), key=lambda r: r["loop_s"]),
                   two=min((b for _, b in pairs), key=lambda r: r["loop_s"]))
    return out


def fit_model(rows: dict) -> dict:
    """t_step = a n + b g per rank (n, g = local and ghost spheres per rank; the slowest rank's
    time = the loop time), from the fastest uncontended dense 1-rank and 2-rank runs."""
    best = uncontended(rows, "dense")
    if "one" not in best:
        return {}
    m, t = [], []
    for r in (best["one"], best["two"]):
        m.append([r["per_rank"]["Nlocal"]["ave"], r["per_rank"]["Nghost"]["ave"]])
        t.append(1e9 * r["loop_s"] / r["steps"])  # ns per step
    a, b = np.linalg.solve(np.array(m), np.array(t))
    return {"ns_per_local_sphere": float(a), "ns_per_ghost_sphere": float(b),
            "from": {"one_rank_loop_s": best["one"]["loop_s"], "two_rank_loop_s": best["two"]["loop_s"]}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demo", default="runs/assembly-demo", help="the demo's run folders")
    parser.add_argument("--out", default="runs/assembly-scaling")
    parser.add_argument("--results", default=str(Path(__file__).parent / "results" / "assembly_scaling.json"))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--approach-steps", type=int, default=4000)
    parser.add_argument("--parts", default="ABCD", help="which parts to run ('' renders only)")
    args = parser.parse_args()
    out, demo = Path(args.out), Path(args.demo)
    results_file = Path(args.results)
    results = json.loads(results_file.read_text()) if results_file.exists() else {}
    results["header"] = results.get("header", {})
    command = "python benchmarks/assembly_scaling.py " + " ".join(sys.argv[1:])
    if "A" in args.parts or "B" in args.parts:
        results["header"]["AB"] = machine_lines(command)
        results["scaling"] = part_ab(demo, out, args.repeats, args.steps, args.approach_steps)
        results["model"] = fit_model(results["scaling"]["rows"])
        results["uncontended"] = {name: uncontended(results["scaling"]["rows"], name)
                                  for name in ("dense", "sparse")}
    if "C" in args.parts:
        results["header"]["C"] = machine_lines(command)
        results["spacing"] = part_c(out)
    if "D" in args.parts:
        results["header"]["D"] = machine_lines(command)
        results["two_platelets"] = part_d(out)
    results_file.write_text(json.dumps(results, indent=1) + "\n")
    md = results_file.with_suffix(".md")
    reading = md.read_text().split(READING, 1)[1] if md.exists() and READING in md.read_text() else "\nTBD\n"
    md.write_text("\n".join(render(results)) + "\n\n" + READING + reading)
    print(f"results: {results_file}, {md}")


READING = "## Reading (written by hand after the runs; not produced by the script)\n"


def _ms(sections: dict, steps: int, key: str) -> str:
    v = sections.get(key, {}).get("avg")
    return "-" if v is None else f"{1e3 * v / steps:.3g}"


def render(results: dict) -> list[str]:
    """The markdown of the results (every number from the JSON)."""
    lines = ["# Assembly costs and scaling: 1 vs 2 ranks, per platelet- and sphere-step, spacing", ""]
    if "scaling" in results:
        sc, un = results["scaling"], results["uncontended"]
        lines += ["## A. 1 vs 2 ranks (the same deck, `lmp -in` and `mpirun -np 2 lmp -in`, interleaved)",
                  "", *results["header"]["AB"], "",
                  "200 platelets, 30 692 spheres; dense = the demo's 1-D compressed state (solids "
                  "fraction 0.42, lid stress 8 kPa), compression continued at -0.002 /us; sparse = the built "
                  "assembly (0.05) settling. No snapshots or checkpoints.", "",
                  "| state | ranks | loop per repeat (s) | CPU use per repeat (%) | median ms/step |",
                  "|---|---|---|---|---|"]
        for key, v in sc["runs"].items():
            name, n = key.rsplit("-np", 1)
            lines.append(f"| {name} | {n} | {', '.join(f'{x:.2f}' for x in v['loop_s'])} | "
                         f"{', '.join(f'{x:g}' for x in v['cpu_percent'])} | {v['ms_per_step']:.3g} |")
        lines += ["", "| state | ratio 1 rank / 2 ranks, every pair | median | pairs with both runs >= 90 % CPU | their median |",
                  "|---|---|---|---|---|"]
        for name, u in un.items():
            lines.append(f"| {name} | {', '.join(f'{r:.2f}' for r in u['all_ratios'])} | "
                         f"{u['median_ratio_all']:.2f} | {u['uncontended_pairs']} | "
                         + (f"{u['median_ratio']:.2f} |" if "median_ratio" in u else "- |"))
        lines += ["", "Timing breakdown of the fastest uncontended runs, ms per step (average rank; "
                  "slowest rank in brackets), and spheres per rank:", "",
                  "| state | ranks | Pair | Neigh | Comm | Modify (rigid/small, drag, walls, deform) | Output | Other | Nlocal | Nghost | ghosts per local |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for name, u in un.items():
            for k in ("one", "two"):
                r = u.get(k)
                if not r:
                    continue
                cell = lambda s: (f"{1e3 * r['sections'][s]['avg'] / r['steps']:.3g}"  # noqa: E731
                                  + (f" ({1e3 * r['sections'][s]['max'] / r['steps']:.3g})"
                                     if r["procs"] > 1 and r["sections"][s]["max"] is not None else ""))
                nl, ng = r["per_rank"]["Nlocal"]["ave"], r["per_rank"]["Nghost"]["ave"]
                lines.append(f"| {name} | {r['procs']} | " + " | ".join(cell(s) for s in
                             ("Pair", "Neigh", "Comm", "Modify", "Output", "Other")) +
                             f" | {nl:.0f} | {ng:.0f} | {ng / nl:.2f} |")
        m = results.get("model", {})
        if m:
            lines += ["", f"Model t_step = a n + b g per rank (n local, g ghost spheres) through the two "
                      f"fastest uncontended dense runs: a = {m['ns_per_local_sphere']:.0f} ns per local "
                      f"sphere-step, b = {m['ns_per_ghost_sphere']:.0f} ns per ghost sphere-step."]
        a = sc["approach"]
        dense = un["dense"].get("one") or {}
        lines += ["", "## B. Against a two-platelet approach step (same machine, interleaved)", "",
                  "| run | atoms | ms/step | ns per sphere-step | Pair ns/sphere-step | Modify ns/sphere-step |",
                  "|---|---|---|---|---|---|",
                  f"| approach, default scene (D = 2 and 1 um, cropped), dynamic, 1 rank | {a['atoms']} | "
                  f"{a['ms_per_step']:.3g} | {1e6 * a['ms_per_step'] / a['atoms']:.3g} | "
                  f"{1e6 * a['sections_avg']['Pair'] / a['atoms']:.3g} | {1e6 * a['sections_avg']['Modify'] / a['atoms']:.3g} |"]
        if dense:
            st = dense["steps"]
            lines.append(f"| assembly, dense, 1 rank | {dense['atoms']} | {1e3 * dense['loop_s'] / st:.3g} | "
                         f"{1e9 * dense['loop_s'] / st / dense['atoms']:.3g} | "
                         f"{1e9 * dense['sections']['Pair']['avg'] / st / dense['atoms']:.3g} | "
                         f"{1e9 * dense['sections']['Modify']['avg'] / st / dense['atoms']:.3g} |")
        lines.append(f"\nApproach atoms: {sc['approach_atoms_note']}; median of {len(a['loop_s'])} runs.")
    if "spacing" in results:
        lines += ["", "## C. Spacing and arrangement at assembly scale", "", *results["header"]["C"], "",
                  "200 platelets (D uniform 0.2-0.4 um, seed 3), periodic, solids fraction 0.05, isotropic "
                  "compression at -0.5 /us for 2800 steps, in-process, 1 rank, one run each.", "",
                  "| variant | spheres | per platelet | build (s) | dt (us) | ms/step | us per platelet-step | "
                  "ns per sphere-step | ms per us simulated | p at phi 0.12 / 0.15 / 0.17 (kPa) | Z | FF / EF / EE | S_z |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in results["spacing"]:
            f = r["fractions"]
            lines.append(f"| {r['label']} | {r['spheres']} | {r['spheres_per_platelet']:.1f} | {r['build_s']:.2f} | "
                         f"{r['timestep_us']:.3g} | {r['ms_per_step']:.3g} | {r['us_per_platelet_step']:.3g} | "
                         f"{r['ns_per_sphere_step']:.3g} | {r['ms_per_us']:.0f} | "
                         + " / ".join(f"{r[f'pressure_at_phi_{phi:g}_kPa']:.3g}" for phi in PHI_COMPARE)
                         + f" | {r['coordination']:.2f} | {f['FF']:.2f} / {f['EF']:.2f} / {f['EE']:.2f} | {r['S_z']:.3f} |")
    if "two_platelets" in results:
        lines += ["", "## D. The coarser spacings on two platelets (static face-face approach)", "",
                  *results["header"]["D"], "",
                  "Default scene, jitter 0.8, law scaled by (l / 0.025)^4.", "",
                  "| spacing (um) | rotation | zero-force separation (um) | peak attraction (nN) | barrier (nN) |",
                  "|---|---|---|---|---|"]
        for r in results["two_platelets"]:
            lines.append(f"| {r['spacing_um']:g} | {r['case']} | {r['zero_force_separation_um']:.5f} | "
                         f"{r['peak_attraction_nN']:.2f} | {r['peak_repulsion_nN']:.2f} |")
    return lines


if __name__ == "__main__":
    main()
