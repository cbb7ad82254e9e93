"""Cost per step of the clayflow/table plugin against ``hybrid/overlay table + granular``.

Default shear scene (ShearProtocol(): D = 2 and 1 um, jitter 0.4, cropped fixed platelet),
Coulomb k_t = 20 nN/um, mu_s = 0.281, load 10 nN, the same timestep for every mode (the one
clayflow picks for the plugin), 300 settle + 1200 shear steps. Modes, each its own deck
written by ShearProtocol: ``granular`` (table + granular), ``plugin`` (clayflow/table,
Coulomb), and, for the normal part alone, ``plugin-none`` (clayflow/table, no tangential law)
and ``table`` (pair_style table). Each repeat runs every mode once with ``lmp -in`` (one
process, one rank), in rotated order; per run the log's "Loop time" and the Pair and Neigh
rows of the timing breakdown are summed over the two run commands and divided by the steps.
Medians over --repeats, ratios of medians to granular, and the fastest repeat of each mode
(the least disturbed by other work on the machine). Times in ms per step.

Usage: python benchmarks/plugin_cost.py [--out DIR] [--results FILE] [--repeats N]
"""

from __future__ import annotations

import argparse
import importlib.metadata as md
import os
import platform
import re
import statistics
import sys
import time
from dataclasses import replace
from datetime import datetime, timezone
from pathlib import Path

from clayflow import engine
from clayflow.laws import TangentialLaw
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.store import load_tag

LOAD_NN = 10.0
SETTLE, SHEAR = 300, 1200
COULOMB = TangentialLaw("coulomb", 20.0, 0.281)
MODES = {"granular": (COULOMB, "granular"), "plugin": (COULOMB, "plugin"),
         "plugin-none": (TangentialLaw(), "plugin"), "table": (TangentialLaw(), "granular")}
_LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_ROW = re.compile(r"^(Pair|Neigh)\s+\|\s+([0-9.eE+-]+)\s+\|\s+([0-9.eE+-]+)")


def protocols() -> dict[str, ShearProtocol]:
    base = ShearProtocol(tangential=COULOMB, tangential_backend="plugin", loads_nN=(LOAD_NN,))
    dt = base.timing["timestep_us"]
    return {mode: replace(base, tangential=law, tangential_backend=backend, timestep_us=dt,
                          settle_steps=SETTLE, shear_steps=SHEAR, sample_every=100)
            for mode, (law, backend) in MODES.items()}


def parse_log(text: str) -> dict:
    """ms per step (loop, pair, neigh) summed over the log's runs, and the atom count."""
    loop = steps = pair = neigh = 0.0
    atoms = 0
    for line in text.splitlines():
        if m := _LOOP.match(line):
            loop += float(m.group(1))
            steps += int(m.group(3))
            atoms = int(m.group(4))
        elif m := _ROW.match(line):
            if m.group(1) == "Pair":
                pair += float(m.group(3))  # avg column
            else:
                neigh += float(m.group(3))
    return {"loop_ms_per_step": 1e3 * loop / steps, "pair_ms_per_step": 1e3 * pair / steps,
            "neigh_ms_per_step": 1e3 * neigh / steps, "steps": steps, "atoms": atoms}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="/tmp/plugin_cost")
    parser.add_argument("--results", default=str(Path(__file__).parent / "results" / "plugin_cost.md"))
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    out = Path(args.out)
    load_before = os.getloadavg()[0]
    runs = protocols()
    decks = {}
    for mode, protocol in runs.items():
        protocol.check()
        deck = out / mode / "deck"
        protocol.write_deck(deck)
        decks[mode] = deck
        print(f"{mode}: backend {protocol.backend.backend}, dt {protocol.timing['timestep_us']:.4g} us",
              flush=True)
    samples = {mode: [] for mode in runs}
    modes = list(runs)
    for repeat in range(args.repeats):
        for mode in modes[repeat % len(modes):] + modes[:repeat % len(modes)]:
            log = out / mode / f"log-{repeat}.lammps"
            engine.run_lmp(decks[mode] / f"{load_tag(LOAD_NN)}.lmp", cwd=decks[mode],
                           variables={"out": out / mode / f"raw-{repeat}"}, log_file=log)
            samples[mode].append(parse_log(log.read_text()))
            print(repeat, mode, samples[mode][-1], flush=True)
    load_after = os.getloadavg()[0]
    medians = {mode: {key: statistics.median(s[key] for s in rows) for key in rows[0]}
               for mode, rows in samples.items()}
    envelope_steps = {b: ShearProtocol(tangential=COULOMB, tangential_backend=b).timing
                      for b in ("granular", "plugin")}
    write_results(Path(args.results), args, medians, samples, envelope_steps, load_before,
                  load_after, runs)
    print(Path(args.results).read_text())
    return 0


def write_results(path, args, medians, samples, envelope, load_before, load_after, runs):
    g = medians["granular"]
    versions = {p: md.version(p) for p in ("lammps", "mpich", "numpy")}
    dt = runs["plugin"].timing["timestep_us"]
    lines = ["# Cost per step: clayflow/table plugin vs hybrid/overlay table + granular", "",
             f"- command: `.venv/bin/python benchmarks/plugin_cost.py --repeats {args.repeats}`",
             f"- date: {datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC",
             f"- machine: {os.cpu_count()} cores (nproc), {platform.processor() or platform.machine()}; "
             f"Python {sys.version.split()[0]}, lammps {versions['lammps']}, mpich {versions['mpich']}; "
             "one rank, `lmp -in` of each mode's case deck",
             f"- load average (1 min): {load_before:.2f} before, {load_after:.2f} after (the 2 cores "
             "are shared with other work: read medians and ratios, measured side by side in "
             "rotated order within each repeat; the fastest repeat is the least disturbed one)",
             f"- scene: ShearProtocol() default, cropped: {g['atoms']} atoms; load {LOAD_NN:g} nN; "
             f"timestep {dt:.4g} us for every mode; {SETTLE} settle + {SHEAR} shear steps per run",
             "",
             "| mode | pair style | loop (ms/step) | pair (ms/step) | neigh (ms/step) | loop / granular | pair / granular | fastest loop (ms/step) | fastest / granular's |",
             "|---|---|---|---|---|---|---|---|---|"]
    fastest = {mode: min(s["loop_ms_per_step"] for s in rows) for mode, rows in samples.items()}
    styles = {"granular": "hybrid/overlay table granular (Coulomb)", "plugin": "clayflow/table coulomb",
              "plugin-none": "clayflow/table none", "table": "table"}
    for mode, m in medians.items():
        lines.append(f"| {mode} | {styles[mode]} | {m['loop_ms_per_step']:.3f} | {m['pair_ms_per_step']:.3f} | "
                     f"{m['neigh_ms_per_step']:.3f} | {m['loop_ms_per_step'] / g['loop_ms_per_step']:.2f} | "
                     f"{m['pair_ms_per_step'] / g['pair_ms_per_step']:.2f} | {fastest[mode]:.3f} | "
                     f"{fastest[mode] / fastest['granular']:.2f} |")
    lines += ["", "Per-repeat loop times (ms/step): "
              + "; ".join(f"{mode} " + ", ".join(f"{s['loop_ms_per_step']:.3f}" for s in rows)
                          for mode, rows in samples.items()), ""]
    steps = {b: t["settle_steps"] + t["shear_steps"] for b, t in envelope.items()}
    per_env = {b: steps[b] * medians[b]["loop_ms_per_step"] * 1e-3 * len(ShearProtocol().loads_nN)
               for b in steps}
    lines += ["A whole envelope also differs in its timestep: the plugin's spring reaches every "
              "sphere pair within the cutoff, so the tangential mode is stiffer and clayflow "
              "picks a smaller step (docs/shear.md):", "",
              "| backend | timestep (us) | steps per load | estimated loop time per 5-load envelope (s) |",
              "|---|---|---|---|"]
    for b, t in envelope.items():
        lines.append(f"| {b} | {t['timestep_us']:.4g} | {steps[b]} | {per_env[b]:.1f} |")
    lines += ["", f"Plugin / granular per envelope: {per_env['plugin'] / per_env['granular']:.2f}x "
              f"(steps {steps['plugin'] / steps['granular']:.2f}x, per step "
              f"{medians['plugin']['loop_ms_per_step'] / g['loop_ms_per_step']:.2f}x)."]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    started = time.perf_counter()
    code = main()
    print(f"{time.perf_counter() - started:.0f} s")
    sys.exit(code)
