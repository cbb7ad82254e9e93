"""Where an assembly step goes, and what the neighbour skin buys: the dense 200-platelet state
run on with the deck's own settings and with variants of them, side by side (``lmp -in``, one
rank, interleaved with repeats of the unchanged deck).

The dense state: 200 platelets (D 0.2-0.4 um, 30 290 spheres) built in a periodic box at
solids fraction 0.05 and compressed isotropically at -0.25 /us for 8000 steps (solids fraction
0.36, mean stress 9 kPa). Two continuations from it, each ``--steps`` steps: nve (the state
relaxing with no drag) and compress-iso at -0.05 /us (the compression going on, slower: at
-0.25 /us the platelets pass through each other near solids fraction 0.4). Variants: neighbour
skin 0.0025 / 0.01 / 0.02 um (the deck's is 0.005), atom sorting off, and the record printed 10x
less often. From each log: ns per sphere-step in all and per section (Pair, Neigh, Comm,
Modify), neighbour-list builds, neighbours in the list.

    python benchmarks/step_cost.py --out /tmp/step-cost
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "step_cost.md"
SKIN_LINE = "neighbor        0.005 bin"
VARIANTS = {"deck as written": [],
            "skin 0.0025 um": [(SKIN_LINE, "neighbor        0.0025 bin")],
            "skin 0.01 um": [(SKIN_LINE, "neighbor        0.01 bin")],
            "skin 0.02 um": [(SKIN_LINE, "neighbor        0.02 bin")],
            "atom sorting off": [("atom_modify     map array", "atom_modify     map array sort 0 0.0")]}


def clayflow(*args: str, cwd: Path) -> None:
    subprocess.run([sys.executable, "-m", "clayflow.cli", *args], cwd=cwd, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def lammps_binary() -> str:
    return str(Path(sys.executable).with_name("lmp"))


def run_variant(deck_dir: Path, deck_name: str, changes: list, log: Path) -> dict:
    text = (deck_dir / deck_name).read_text()
    for old, new in changes:
        if old not in text:
            raise SystemExit(f"{deck_name} has no line {old!r}: the benchmark needs updating")
        text = text.replace(old, new)
    (deck_dir / "variant.lmp").write_text(text)
    (deck_dir.parent / "raw").mkdir(exist_ok=True)
    subprocess.run([lammps_binary(), "-in", "variant.lmp", "-var", "deck", ".", "-var", "out",
                    str((deck_dir.parent / "raw").resolve()), "-log", str(log.resolve()),
                    "-screen", "none"], cwd=deck_dir, check=True)
    out = log.read_text()
    loops = re.findall(r"Loop time of ([\d.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", out)
    loop = sum(float(t) for t, _, _ in loops)
    steps = sum(int(s) for _, s, _ in loops)
    atoms = int(loops[0][2])
    sections = {}
    for m in re.finditer(r"^(Pair|Neigh|Comm|Modify)\s*\|\s*([\d.eE+-]+)", out, re.M):
        sections[m.group(1)] = sections.get(m.group(1), 0.0) + float(m.group(2))
    per = 1e9 / (steps * atoms)
    return {"ns": loop * per, **{k: v * per for k, v in sections.items()},
            "builds": sum(int(b) for b in re.findall(r"Neighbor list builds = (\d+)", out)),
            "neighbours": max(int(n) for n in re.findall(r"Total # of neighbors = (\d+)", out)),
            "steps": steps, "atoms": atoms}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/step-cost"), help="scratch folder")
    parser.add_argument("--steps", type=int, default=1500, help="steps per continuation run")
    parser.add_argument("--results", type=Path, default=RESULTS, help="markdown file to write")
    args = parser.parse_args()
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    header = machine_lines("python benchmarks/step_cost.py")
    started = time.perf_counter()
    common = ["--runs-dir", str(out), "--overwrite"]
    if '"complete"' not in (out / "dense" / "status.json").read_text() \
            if (out / "dense" / "status.json").exists() else True:
        clayflow("assembly", "build", "--platelets", "200", "--box", "periodic",
                 "--solids-fraction", "0.05", "--seed", "3", "--name", "cube", *common, cwd=out)
        clayflow("assembly", "run", "compress-iso", "--from", "cube", "--steps", "8000",
                 "--strain-rate", "-0.25", "--dump-every", "0", "--checkpoint-every", "0",
                 "--name", "dense", *common, cwd=out)
    made = time.perf_counter() - started
    lines = ["# Where an assembly step goes: the dense 200-platelet state, deck variants", "",
             *header, f"- the dense state took {made:.0f} s to make (build + 8000 steps; "
             "a few s when an earlier run's is kept in --out)", ""]
    for stage, extra in (("nve", []), ("compress-iso", ["--strain-rate", "-0.05"])):
        clayflow("assembly", "run", stage, "--from", "dense", "--steps", str(args.steps),
                 "--dump-every", "0", "--checkpoint-every", "0", "--name", f"{stage}-cont",
                 "--deck-only", *extra, *common, cwd=out)
        deck_dir = out / f"{stage}-cont" / "deck"
        lines += [f"## {stage} from the dense state, {args.steps} steps, 1 rank", "",
                  "| variant | ns per sphere-step | Pair | Neigh | Comm | Modify | list builds | "
                  "neighbours |", "|---|---|---|---|---|---|---|---|"]
        order = ["deck as written", *[v for v in VARIANTS if v != "deck as written"],
                 "deck as written"]
        for k, name in enumerate(order):
            r = run_variant(deck_dir, f"in.assembly-{stage}.lmp", VARIANTS[name],
                            out / f"log.{stage}.{k}")
            lines.append(f"| {name} | {r['ns']:.0f} | {r.get('Pair', 0):.0f} | "
                         f"{r.get('Neigh', 0):.0f} | {r.get('Comm', 0):.0f} | "
                         f"{r.get('Modify', 0):.0f} | {r['builds']} | {r['neighbours']} |")
            print(lines[-1], flush=True)
        lines.append("")
    args.results.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
