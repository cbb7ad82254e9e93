"""Where an assembly step goes, per stage: the planned neighbour skin against main's fixed
0.005 um, LAMMPS's own pair table cost for the same pairs, and 1 against 2 ranks.

States (200 platelets, D 0.2-0.4 um, seed 3, 30 290 spheres; made once, kept in ``--out``):
- ``dense``: built in a periodic box at solids fraction 0.05, compressed isotropically at
  -0.25 /us for 8000 steps (solids fraction 0.36, 9 kPa);
- ``bed``: built in a z-walls box 1:1:2 at 0.05; ``bed-settled``: it settled 16 000 steps at
  100 um/us^2 (some platelets still falling); ``bed-down``: 12 000 steps more (the bed down).

Stages, each ``--steps`` steps from its state, written with ``clayflow assembly run ...
--deck-only`` and run as ``lmp -in`` (``mpirun -np 2 lmp -in``):
settle (from ``bed``), compress-1d at -0.035 /us (from ``bed-down``), compress-iso at
-0.05 /us and nve (from ``dense``).

Parts:
- ``stages``: each stage's deck as planned and the same deck with ``--skin 0.005`` (main's),
  interleaved ``--repeats`` times, 1 rank: ns per sphere-step in all and per section, steps per
  neighbour-list build, list pairs; medians.
- ``pair``: LAMMPS's pair table alone on the dense state (the deck's own ``pair_style table``,
  ``pair_coeff``, ``neighbor`` and ``neigh_modify`` lines, then ``run`` with no fix: nothing
  moves, the list is built once) at skin 0, main's and the planned skin: ns per sphere-step
  and per list pair, against the Pair section of the moving stages.
- ``ranks``: settle, compress-1d and compress-iso (the periodic cube), planned decks, 1 and 2
  ranks interleaved: ratio of medians, CPU use, spheres and ghosts per rank, sections per rank
  (the per-rank cost model of benchmarks/rank_model.py is fitted on these).
- ``cube-large``: the same 1-against-2-ranks comparison on a periodic cube of
  ``--cube-platelets`` (default 1000) platelets, built and compressed like ``dense``
  (``cube<N>``, ``dense<N>``): whether the 200-platelet cube's shortfall is its box (the
  ghost shell against a half-box subdomain) or the method.

Results: ``--json`` (every run) and the markdown rendered from it (``--results``; its
"Reading" section is kept across renders). Parts run separately keep the others' results.

    python benchmarks/step_cost.py --out /tmp/step-cost --parts stages,pair,ranks
    python benchmarks/step_cost.py --out /tmp/step-cost --parts cube-large --cube-platelets 1000
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

from clayflow import engine
from clayflow.analysis.logs import read_runs

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "step_cost.md"
JSON = HERE / "results" / "step_cost.json"
MAIN_SKIN_UM = 0.005
SECTIONS = ("Pair", "Neigh", "Comm", "Modify", "Output", "Other")
#: stage -> (kind, source state, extra options)
STAGES = {"settle": ("settle", "bed", []),
          "compress-1d": ("compress-1d", "bed-down", ["--strain-rate", "-0.035"]),
          "compress-iso": ("compress-iso", "dense", ["--strain-rate", "-0.05"]),
          "nve": ("nve", "dense", [])}
RANK_STAGES = ("settle", "compress-1d", "compress-iso")
STATES = {
    "cube": ["assembly", "build", "--platelets", "200", "--box", "periodic",
             "--solids-fraction", "0.05", "--seed", "3"],
    "dense": ["assembly", "run", "compress-iso", "--from", "cube", "--steps", "8000",
              "--strain-rate", "-0.25"],
    "bed": ["assembly", "build", "--platelets", "200", "--box", "z-walls", "--aspect", "1,1,2",
            "--solids-fraction", "0.05", "--seed", "3"],
    "bed-settled": ["assembly", "run", "settle", "--from", "bed", "--steps", "16000"],
    "bed-down": ["assembly", "run", "settle", "--from", "bed-settled", "--steps", "12000"],
}


def clayflow(args: list[str], out: Path) -> None:
    subprocess.run([sys.executable, "-m", "clayflow.cli", *args, "--runs-dir", str(out),
                    "--overwrite"], cwd=out, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def large_cube_states(platelets: int) -> dict:
    """The ``cube`` and ``dense`` states with ``platelets`` platelets (the same recipe)."""
    return {f"cube{platelets}": [*STATES["cube"][:3], str(platelets), *STATES["cube"][4:]],
            f"dense{platelets}": [*STATES["dense"][:4], f"cube{platelets}", *STATES["dense"][5:]]}


def make_states(out: Path, states: dict = STATES) -> float:
    """Build and run the states that ``--out`` does not hold complete yet; seconds taken."""
    started = time.perf_counter()
    for name, args in states.items():
        status = out / name / "status.json"
        if status.exists() and '"complete"' in status.read_text():
            continue
        extra = [] if args[1] == "build" else ["--dump-every", "0", "--checkpoint-every", "0"]
        clayflow([*args, *extra, "--name", name], out)
    return time.perf_counter() - started


def write_stage(out: Path, stage: str, steps: int, skin: float | None,
                source: str | None = None) -> Path:
    """The stage's deck (nothing run), from its own state or ``source``; its path."""
    kind, own, extra = STAGES[stage]
    name = f"{stage}-{'planned' if skin is None else f'skin{skin:g}'}" + (
        f"-{source}" if source else "")
    source = source or own
    skin_args = [] if skin is None else ["--skin", str(skin)]
    clayflow(["assembly", "run", kind, "--from", source, "--steps", str(steps), "--dump-every", "0",
              "--checkpoint-every", "0", "--name", name, "--deck-only", *extra, *skin_args], out)
    return out / name / "deck" / f"in.assembly-{kind}.lmp"


def run_deck(deck: Path, log: Path, nprocs: int = 1) -> dict:
    """``[mpirun -np N] lmp -in deck`` from its folder; the longest run of its log, with the
    sections, per-rank counts and costs per sphere-step (ns) and per list build."""
    raw = log.parent / f"raw-{log.stem}"
    raw.mkdir(parents=True, exist_ok=True)
    engine.run_lmp(deck, cwd=deck.parent, nprocs=nprocs,
                   variables={"deck": deck.parent, "out": raw.resolve()}, log_file=log)
    run = max(read_runs(log), key=lambda r: r["steps"])
    per = 1e9 / (run["steps"] * run["atoms"])
    return {**run, "ns": run["loop_s"] * per,
            "ns_avg": {k: v["avg"] * per for k, v in run["sections"].items()},
            "ns_max": {k: (v["max"] * per if v["max"] is not None else None)
                       for k, v in run["sections"].items()},
            "steps_per_build": run["steps"] / max(run["neighbor_builds"] or 1, 1)}


def skin_of(deck: Path) -> float:
    line = next(x for x in deck.read_text().splitlines() if x.startswith("neighbor "))
    return float(line.split()[1])


def median_row(rows: list[dict]) -> dict:
    med = statistics.median
    return {"ns": med(r["ns"] for r in rows), "ns_runs": [r["ns"] for r in rows],
            "sections": {k: med(r["ns_avg"].get(k, 0.0) for r in rows) for k in SECTIONS},
            "sections_max": {k: med((r["ns_max"].get(k) or 0.0) for r in rows) for k in SECTIONS},
            "cpu_percent": [r["cpu_percent"] for r in rows],
            "steps_per_build": rows[0]["steps_per_build"], "pairs": rows[0]["neighbor_pairs"],
            "atoms": rows[0]["atoms"], "steps": rows[0]["steps"], "procs": rows[0]["procs"],
            "per_rank": rows[0]["per_rank"]}


def part_stages(out: Path, steps: int, repeats: int) -> dict:
    result = {}
    for stage in STAGES:
        decks = {"planned": write_stage(out, stage, steps, None),
                 "main": write_stage(out, stage, steps, MAIN_SKIN_UM)}
        rows = {k: [] for k in decks}
        for r in range(repeats):
            for variant, deck in decks.items():
                rows[variant].append(run_deck(deck, out / "logs" / f"{stage}-{variant}-{r}.lammps"))
                print(f"{stage} {variant} {r}: {rows[variant][-1]['ns']:.0f} ns/sphere-step",
                      flush=True)
        result[stage] = {k: {**median_row(v), "skin_um": skin_of(decks[k])} for k, v in rows.items()}
    return result


def pair_only_deck(stage_deck: Path, skin: float, steps: int) -> Path:
    """The stage deck up to its pair block (start state, pair lines, neighbour settings, with
    ``skin``), then ``run steps`` with no fix."""
    lines = stage_deck.read_text().splitlines()
    end = next(i for i, x in enumerate(lines) if x.startswith("comm_modify"))
    body = [f"neighbor        {skin:g} bin" if x.startswith("neighbor ") else x
            for x in lines[:end + 1]]
    path = stage_deck.with_name(f"pair-only-skin{skin:g}.lmp")
    path.write_text("\n".join(body + ["thermo 0", f"run {steps}"]) + "\n")
    return path


def part_pair(out: Path, steps: int, repeats: int) -> dict:
    stage_deck = out / "nve-planned" / "deck" / "in.assembly-nve.lmp"
    if not stage_deck.exists():
        stage_deck = write_stage(out, "nve", steps, None)
    planned = sorted({skin_of(d) for d in (stage_deck, out / "compress-iso-planned" / "deck" /
                                           "in.assembly-compress-iso.lmp") if d.exists()})
    result = {}
    for skin in (0.0, MAIN_SKIN_UM, *planned):
        deck = pair_only_deck(stage_deck, skin, steps)
        rows = [run_deck(deck, out / "logs" / f"pair-only-{skin:g}-{r}.lammps") for r in range(repeats)]
        med = median_row(rows)
        cpu = statistics.median(r["ns_avg"]["Pair"] * r["cpu_percent"] / 100.0 for r in rows)
        result[f"{skin:g}"] = {"skin_um": skin, "pair_ns": med["sections"]["Pair"],
                               "pair_cpu_ns": cpu, "cpu_percent": med["cpu_percent"],
                               "pairs": med["pairs"], "atoms": med["atoms"]}
        print(f"pair only, skin {skin:g}: {med['sections']['Pair']:.0f} ns/sphere-step, "
              f"{med['pairs']} pairs", flush=True)
    return result


def part_ranks(out: Path, steps: int, repeats: int) -> dict:
    result = {}
    for stage in RANK_STAGES:
        deck = out / f"{stage}-planned" / "deck" / f"in.assembly-{STAGES[stage][0]}.lmp"
        if not deck.exists():
            deck = write_stage(out, stage, steps, None)
        result[stage] = one_against_two(deck, out, stage, repeats)
    return result


def part_cube_large(out: Path, steps: int, repeats: int, platelets: int) -> dict:
    states = large_cube_states(platelets)
    made = make_states(out, states)
    deck = write_stage(out, "compress-iso", steps, None, source=list(states)[-1])
    label = f"compress-iso, {platelets} platelets"
    return {label: {**one_against_two(deck, out, f"cube{platelets}", repeats),
                    "states_made_s": made}}


def one_against_two(deck: Path, out: Path, stage: str, repeats: int) -> dict:
    """``deck`` on 1 and on 2 ranks, interleaved ``repeats`` times: medians and their ratio."""
    rows = {1: [], 2: []}
    for r in range(repeats):
        for n in (1, 2):
            rows[n].append(run_deck(deck, out / "logs" / f"ranks-{stage}-np{n}-{r}.lammps", n))
            print(f"{stage} np{n} {r}: {rows[n][-1]['ns']:.0f} ns/sphere-step, "
                  f"{rows[n][-1]['cpu_percent']} % CPU", flush=True)
    med = {n: median_row(v) for n, v in rows.items()}
    return {"np1": med[1], "np2": med[2], "ratio": med[1]["ns"] / med[2]["ns"],
            "ratios": [a["ns"] / b["ns"] for a, b in zip(rows[1], rows[2])],
            "skin_um": skin_of(deck)}


def cpu_ns(r: dict) -> float:
    """Median of ns per sphere-step x CPU use: the CPU time per sphere-step, what a run costs
    when other work shares its core."""
    return statistics.median(ns * cpu / 100.0 for ns, cpu in zip(r["ns_runs"], r["cpu_percent"]))


def render(data: dict, previous: str) -> str:
    lines = ["# Where an assembly step goes: per stage, planned skin, pair table, 1 vs 2 ranks", ""]
    head = ("| variant | skin (um) | ns per sphere-step (runs) | CPU ns per sphere-step | Pair | "
            "Neigh | Comm | Modify | steps per list build | list pairs |")
    if "stages" in data:
        lines += [*data["stages"]["header"], "", f"{data['stages']['note']}", "",
                  "## Per stage, 1 rank: the planned skin against main's 0.005 um", "",
                  "Medians of the interleaved repeats; sections are ns per sphere-step.", ""]
        for stage, variants in data["stages"]["results"].items():
            lines += [f"### {stage}", "", head, "|---|---|---|---|---|---|---|---|---|---|"]
            for variant, r in variants.items():
                s = r["sections"]
                lines.append(f"| {variant} | {r['skin_um']:g} | {r['ns']:.0f} "
                             f"({', '.join(f'{x:.0f}' for x in r['ns_runs'])}) | {cpu_ns(r):.0f} | "
                             f"{s['Pair']:.0f} | "
                             f"{s['Neigh']:.0f} | {s['Comm']:.0f} | {s['Modify']:.0f} | "
                             f"{r['steps_per_build']:.1f} | {r['pairs']} |")
            p, m = variants["planned"], variants["main"]
            lines += ["", f"planned / main: {p['ns'] / m['ns']:.2f}x wall, "
                          f"{cpu_ns(p) / cpu_ns(m):.2f}x CPU", ""]
    if "pair" in data:
        lines += ["## LAMMPS's pair table alone, the dense state (nothing moves)", "",
                  *data["pair"]["header"], "",
                  "| skin (um) | Pair ns per sphere-step | CPU % | Pair CPU ns per sphere-step | "
                  "list pairs | pairs per sphere | CPU ns per list pair |",
                  "|---|---|---|---|---|---|---|"]
        for r in data["pair"]["results"].values():
            lines.append(f"| {r['skin_um']:g} | {r['pair_ns']:.0f} | "
                         f"{', '.join(f'{c:.0f}' for c in r['cpu_percent'])} | "
                         f"{r['pair_cpu_ns']:.0f} | {r['pairs']} | {r['pairs'] / r['atoms']:.2f} | "
                         f"{r['pair_cpu_ns'] * r['atoms'] / r['pairs']:.1f} |")
        lines.append("")
    for part, title in (("ranks", "1 vs 2 ranks, planned decks (`lmp -in` and `mpirun -np 2 "
                                  "lmp -in`, interleaved)"),
                        ("cube-large", "1 vs 2 ranks on a larger periodic cube (the same deck "
                                       "recipe, interleaved)")):
        if part not in data:
            continue
        lines += [f"## {title}", "", *data[part]["header"], "",
                  "| stage | skin | ranks | ns per sphere-step (runs) | CPU % | Pair | Neigh | Comm | Modify (avg rank) | spheres per rank max / min | ghosts per rank | ratio 1/2 (per pair) |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for stage, r in data[part]["results"].items():
            for n in ("np1", "np2"):
                x = r[n]
                s = x["sections"]
                local = x["per_rank"].get("Nlocal", {})
                ghost = x["per_rank"].get("Nghost", {})
                ratio = (f"**{r['ratio']:.2f}** ({', '.join(f'{v:.2f}' for v in r['ratios'])})"
                         if n == "np2" else "")
                lines.append(f"| {stage} | {r['skin_um']:g} | {n[2:]} | {x['ns']:.0f} "
                             f"({', '.join(f'{v:.0f}' for v in x['ns_runs'])}) | "
                             f"{', '.join(f'{c:.0f}' for c in x['cpu_percent'])} | {s['Pair']:.0f} | "
                             f"{s['Neigh']:.0f} | {s['Comm']:.0f} | {s['Modify']:.0f} | "
                             f"{local.get('max', 0):.0f} / {local.get('min', 0):.0f} | "
                             f"{ghost.get('ave', 0):.0f} | {ratio} |")
        lines.append("")
    reading = previous.split("## Reading", 1)
    lines += ["## Reading" + reading[1].rstrip("\n")] if len(reading) == 2 else []
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/step-cost"), help="scratch folder")
    parser.add_argument("--steps", type=int, default=1500, help="steps per stage run")
    parser.add_argument("--repeats", type=int, default=3, help="interleaved repeats")
    parser.add_argument("--parts", default="stages,pair,ranks",
                        help="stages, pair, ranks, cube-large (comma-separated; empty: render "
                             "the JSON only)")
    parser.add_argument("--cube-platelets", type=int, default=1000,
                        help="cube-large: platelets in the larger periodic cube")
    parser.add_argument("--results", type=Path, default=RESULTS, help="markdown file to write")
    parser.add_argument("--json", type=Path, default=JSON, help="JSON file of every run")
    args = parser.parse_args()
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    data = json.loads(args.json.read_text()) if args.json.exists() else {}
    made = make_states(out)
    parts = {"stages": part_stages, "pair": part_pair, "ranks": part_ranks,
             "cube-large": lambda *a: part_cube_large(*a, args.cube_platelets)}
    for name in filter(None, args.parts.split(",")):  # none: render the JSON again
        extra = f" --cube-platelets {args.cube_platelets}" if name == "cube-large" else ""
        header = machine_lines(f"python benchmarks/step_cost.py --parts {name} --steps "
                               f"{args.steps} --repeats {args.repeats}{extra}")
        results = parts[name](out, args.steps, args.repeats)
        data[name] = {"header": header, "results": results,
                      "note": f"states made in {made:.0f} s (0: kept from an earlier run in --out)"}
        args.json.write_text(json.dumps(data, indent=1) + "\n")
    previous = args.results.read_text() if args.results.exists() else ""
    args.results.write_text(render(data, previous))
    print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
