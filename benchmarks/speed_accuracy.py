"""Speed against accuracy of the Fig. 5 study and of the engine modes, side by side.

    .venv/bin/python benchmarks/speed_accuracy.py [--out /tmp/speed_accuracy] [--quick]

Default scene (D = 2 and 1 um, l = 0.025 um), 12 rotations, four arrangements (lattice,
jitter 0.4, jitter 0.8, Poisson disks). Wall times are of whole ``protocol.run`` calls
(checks, deck, LAMMPS, analysis without figures), measured one after the other in this
process, interleaved by arrangement; errors are curve distances
(:func:`clayflow.laws.curves.curve_distance`: max |F - F_ref| / max |F_ref| outside the
contact branch, both ways), max over rotations.

1. The Fig. 5 study with the new defaults (each case planned: static scans, cropped) against
   the old paper-faithful settings (dynamic, 20 000 steps of 1e-4 us, whole platelets) and
   against a slower dynamic reference (40 000 steps) for the arrangements where a dynamic
   curve is reproducible; the profile of where the new study's time goes.
2. Cropped against whole fixed platelet (static scans at the same separations): time ratio and
   largest force difference.
3. In-process against ``lmp -in`` and ``mpirun -np 2 lmp -in`` of the same decks (one static
   and one dynamic rotation): time ratios and curve differences.
4. Table alone against table + granular (the shear deck with and without a tangential law):
   pair time per step from the LAMMPS logs.

Results go to benchmarks/results/speed_accuracy.md.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from clayflow import engine  # noqa: E402
from clayflow.analysis import read_forces_dat  # noqa: E402
from clayflow.analysis.logs import read_log  # noqa: E402
from clayflow.laws.curves import curve_distance  # noqa: E402
from clayflow.geometry import PlateletSpec  # noqa: E402
from clayflow.laws import TangentialLaw  # noqa: E402
from clayflow.protocols.pair.approach import ApproachProtocol  # noqa: E402
from clayflow.protocols.pair.shear import ShearProtocol  # noqa: E402
from clayflow.campaigns.study import arrangement_protocols, paper_settings  # noqa: E402
from clayflow.store import machine  # noqa: E402
from clayflow.protocols.runner import run as run_protocol

RESULTS = ROOT / "benchmarks" / "results" / "speed_accuracy.md"


def timed_run(protocol, run_dir: Path):
    started = time.perf_counter()
    result = run_protocol(protocol, run_dir, overwrite=True, progress=lambda line: None, figures=False)
    return time.perf_counter() - started, result


def curves(run_dir: Path, tags) -> dict:
    out = {}
    for tag in tags:
        data = read_forces_dat(run_dir / "raw" / tag / "forces.dat")
        out[tag] = (data["separation_um"], data["normal_force_nN"])
    return out


def worst_distance(a: dict, b: dict) -> float:
    return max(curve_distance(*a[t], *b[t]) for t in a)


def part_study(out: Path, rotations, lines: list) -> None:
    base = ApproachProtocol(rotations_deg=rotations)
    new, old, slow = {}, {}, {}
    for name, protocol in arrangement_protocols(base).items():
        new[name] = timed_run(protocol, out / "new" / name)
        old[name] = timed_run(paper_settings(protocol), out / "old" / name)
        if name in ("jitter-0.8", "poisson-disk"):
            slower = replace(paper_settings(protocol), n_steps=40000, sample_every=200, dump_every=800)
            slow[name] = timed_run(slower, out / "slow" / name)
        print(f"{name}: new {new[name][0]:.1f} s, old {old[name][0]:.1f} s", flush=True)
    tags = base.case_tags()
    lines += ["## 1. The Fig. 5 study: new defaults against the old paper-faithful settings", "",
              f"{len(tags)} rotations per arrangement. Deviation = worst curve distance over the "
              "rotations.", "",
              "| arrangement | new (s) | old (s) | old / new | new vs old | new vs 40 000 steps | "
              "old vs 40 000 steps |", "|---|---|---|---|---|---|---|"]
    total_new = total_old = 0.0
    for name in new:
        wn, wo = new[name][0], old[name][0]
        total_new, total_old = total_new + wn, total_old + wo
        cn, co = curves(out / "new" / name, tags), curves(out / "old" / name, tags)
        row = [f"{worst_distance(cn, co):.4f}"]
        if name in slow:
            cs = curves(out / "slow" / name, tags)
            row += [f"{worst_distance(cn, cs):.4f}", f"{worst_distance(co, cs):.4f}"]
        else:
            row += ["n/a (registry)", "n/a (registry)"]
        lines.append(f"| {name} | {wn:.2f} | {wo:.1f} | {wo / wn:.0f} | " + " | ".join(row) + " |")
    lines += [f"| all four | {total_new:.2f} | {total_old:.1f} | {total_old / total_new:.0f} | | | |", ""]
    # profile of the new study: LAMMPS per case against everything around it
    lammps = sum(sum(json.loads((out / "new" / n / "status.json").read_text())["case_wall_s"].values())
                 for n in new)
    lines += [f"Profile of the new study (serial, {total_new:.1f} s): LAMMPS in the cases "
              f"{lammps:.1f} s ({100 * lammps / total_new:.0f} %), everything else (plan, deck and "
              f"data files, MDAnalysis-free analysis) {total_new - lammps:.1f} s. `clayflow "
              "reproduce` runs the four arrangements in two worker processes.", ""]


def part_crop(out: Path, lines: list, repeats: int = 3) -> None:
    base = ApproachProtocol(big=PlateletSpec(2.0, seed=1, jitter=0.8),
                            small=PlateletSpec(1.0, seed=2, jitter=0.8), method="static")
    walls, lammps = {True: [], False: []}, {True: [], False: []}
    for _ in range(repeats):  # interleaved, so a busy spell hits both
        for crop in (True, False):
            folder = out / "crop" / str(crop)
            walls[crop].append(timed_run(replace(base, crop=crop), folder)[0])
            status = json.loads((folder / "status.json").read_text())
            lammps[crop].append(sum(status["case_wall_s"].values()))
    tags = base.case_tags()
    cropped, whole = curves(out / "crop" / "True", tags), curves(out / "crop" / "False", tags)
    diff = max(np.abs(cropped[t][1] - whole[t][1]).max() for t in tags)
    atoms = [read_log(out / "crop" / str(c) / "raw" / tags[0] / "log.lammps")["atoms"]
             for c in (True, False)]
    wall = {c: float(np.median(v)) for c, v in walls.items()}
    lmp = {c: float(np.median(v)) for c, v in lammps.items()}
    lines += [f"## 2. Cropped against whole fixed platelet (static, jitter 0.8, 12 rotations, "
              f"median of {repeats} interleaved repeats)", "",
              "| fixed platelet | spheres | wall (s) | LAMMPS in the cases (s) |", "|---|---|---|---|",
              f"| cropped | {atoms[0]} | {wall[True]:.2f} | {lmp[True]:.2f} |",
              f"| whole | {atoms[1]} | {wall[False]:.2f} | {lmp[False]:.2f} |",
              "", f"Whole / cropped: {wall[False] / wall[True]:.2f}x wall, {lmp[False] / lmp[True]:.2f}x "
              f"LAMMPS; largest force difference {diff:.2e} nN (same separations).", ""]


def part_engines(out: Path, lines: list) -> None:
    lines += ["## 3. In-process against lmp -in and mpirun -np 2 lmp -in (same decks)", "",
              "| case | in-process (s) | lmp (s) | mpirun -np 2 (s) | lmp / in | mpirun / in | "
              "curve difference lmp, mpirun |", "|---|---|---|---|---|---|---|"]
    for method in ("static", "dynamic"):
        protocol = ApproachProtocol(rotations_deg=(30.0,), method=method)
        run_dir = out / "engines" / method
        started = time.perf_counter()
        run_protocol(protocol, run_dir, overwrite=True, progress=lambda line: None, analyse=False)
        inproc = time.perf_counter() - started
        tag = protocol.case_tags()[0]
        times, diffs = [], []
        for nprocs in (1, 2):
            target = out / "engines" / f"{method}-np{nprocs}"
            started = time.perf_counter()
            engine.run_lmp(run_dir / "deck" / f"{tag}.lmp", cwd=run_dir / "deck", nprocs=nprocs,
                           variables={"out": target}, log_file=target / "log.lammps")
            times.append(time.perf_counter() - started)
            ours = read_forces_dat(run_dir / "raw" / tag / "forces.dat")
            theirs = read_forces_dat(target / tag / "forces.dat")
            diffs.append(np.abs(ours["normal_force_nN"] - theirs["normal_force_nN"]).max()
                         / np.abs(ours["normal_force_nN"]).max())
        lines.append(f"| {method}, 30 deg | {inproc:.2f} | {times[0]:.2f} | {times[1]:.2f} | "
                     f"{times[0] / inproc:.2f} | {times[1] / inproc:.2f} | {diffs[0]:.1e}, {diffs[1]:.1e} |")
    lines += ["", "In-process and lmp times include the deck's own setup; lmp and mpirun include "
              "starting the processes (the in-process time includes writing the deck).", ""]


def part_pair_styles(out: Path, lines: list) -> None:
    base = ShearProtocol(loads_nN=(10.0,))
    rows = {}
    for name, tangential, backend in (("table", TangentialLaw(), "auto"),
                                      ("table + granular", TangentialLaw("coulomb", 20.0, 0.2), "granular"),
                                      ("clayflow/table", TangentialLaw("coulomb", 20.0, 0.2), "plugin")):
        run_dir = out / "pairs" / name.replace(" ", "").replace("/", "-")
        run_protocol(replace(base, tangential=tangential, tangential_backend=backend), 
            run_dir, overwrite=True, progress=lambda line: None, analyse=False)
        log = read_log(next((run_dir / "raw").glob("*/log.lammps")))
        rows[name] = log
    lines += ["## 4. Table alone against table + granular and the clayflow/table plugin (shear, 10 nN, "
              "default scene, each backend's planned timestep)", "",
              "| pair styles | steps | pair (ms/step) | neighbour (ms/step) | total (ms/step) |",
              "|---|---|---|---|---|"]
    for name, log in rows.items():
        s = log["sections_s"]
        lines.append(f"| {name} | {log['steps']} | {1e3 * s['Pair'] / log['steps']:.3f} | "
                     f"{1e3 * s['Neigh'] / log['steps']:.3f} | {1e3 * log['loop_s'] / log['steps']:.3f} |")
    def per_step(log):
        return log["loop_s"] / log["steps"]

    a = rows["table"]
    lines += [""] + [f"Loop time per step, {name} / table: {per_step(rows[name]) / per_step(a):.2f}x; "
                     f"per run (steps x per step): {rows[name]['loop_s'] / a['loop_s']:.2f}x."
                     for name in ("table + granular", "clayflow/table")]
    lines += ["", "One run each on a shared machine: benchmarks/results/plugin_cost.md has the "
              "repeated, same-timestep comparison.", ""]


PARTS = ("study", "crop", "engines", "pairs")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="/tmp/speed_accuracy")
    parser.add_argument("--quick", action="store_true", help="3 rotations instead of 12")
    parser.add_argument("--parts", default=",".join(PARTS),
                        help="comma-separated subset of " + ", ".join(PARTS) + "; a subset "
                             "replaces only its own sections of the results file")
    args = parser.parse_args()
    out = Path(args.out)
    parts = args.parts.split(",")
    rotations = (0.0, 30.0, 60.0) if args.quick else tuple(15.0 * k for k in range(12))
    run = {"study": lambda lines: part_study(out, rotations, lines), "crop": lambda lines: part_crop(out, lines),
           "engines": lambda lines: part_engines(out, lines), "pairs": lambda lines: part_pair_styles(out, lines)}
    sections = {}
    for name in PARTS:
        if name in parts:
            sections[name] = []
            run[name](sections[name])
    if set(parts) != set(PARTS) and RESULTS.exists():  # keep the other parts' sections
        text = RESULTS.read_text()
        old = text.split("\n## ")[1:]
        for name, body in zip(PARTS, old):
            sections.setdefault(name, ("## " + body.split("\n- machine after")[0]).rstrip().splitlines() + [""])
    lines = ["# Speed against accuracy: the Fig. 5 study and the engine modes", "",
             "- command: `.venv/bin/python benchmarks/speed_accuracy.py"
             f"{' --quick' if args.quick else ''}` (sections rerun alone: `--parts NAME`)",
             f"- date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} (parts {', '.join(parts)})",
             f"- machine before: {machine()}", ""]
    for name in PARTS:
        lines += sections.get(name, [])
    lines += [f"- machine after: {machine()}"]
    RESULTS.write_text("\n".join(lines) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
