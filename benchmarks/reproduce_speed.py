"""``clayflow reproduce`` (the paper study, default scene) of this checkout against an earlier
install, side by side on one machine: wall time of each (alternating, ``--repeats`` times) and
every number of the two summaries that moved, in units of its standard error where it has one.

    python benchmarks/reproduce_speed.py --baseline /path/to/old/venv/bin/clayflow \
        --out /tmp/reproduce-speed

The baseline is any earlier clayflow install (e.g. ``git worktree add /tmp/base <rev>``,
``python -m venv /tmp/base/.venv && /tmp/base/.venv/bin/pip install /tmp/base``).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "reproduce_speed.md"


def timed_reproduce(clayflow: str, out: Path) -> float:
    """Wall seconds of one ``clayflow reproduce --out out`` from scratch."""
    shutil.rmtree(out, ignore_errors=True)
    started = time.perf_counter()
    subprocess.run([clayflow, "reproduce", "--out", str(out)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - started


def envelope_rows(before: dict, after: dict) -> list[str]:
    """The shear envelopes of both summaries: mu_p and strength, and their difference."""
    rows = []
    for name, new in after["shear"]["envelopes"].items():
        old = before["shear"]["envelopes"].get(name)
        if old is None:  # calibrated cases are named by their mu_s
            prefix = name.split(" = ")[0]
            backend = name.rsplit(", ", 1)[-1]
            old = next((v for k, v in before["shear"]["envelopes"].items()
                        if k.startswith(prefix) and k.endswith(backend)), None)
        if old is None:
            continue
        se = max(old["mu_p_std_error"], new["mu_p_std_error"])
        rows.append(f"| {name} | {old['mu_p']:.4f} | {new['mu_p']:.4f} | "
                    f"{(new['mu_p'] - old['mu_p']) / se:+.1f} | {old['intercept_nN']:.4g} | "
                    f"{new['intercept_nN']:.4g} |")
    return rows


def approach_rows(before: dict, after: dict) -> list[str]:
    rows = []
    for name, new in after["approach"]["arrangements"].items():
        old = before["approach"]["arrangements"][name]
        for key in ("zero_force_separation_um", "peak_attraction_nN"):
            rows.append(f"| {name} | {key} | {old[key]['mean']:.6g} +- {old[key]['spread']:.3g} | "
                        f"{new[key]['mean']:.6g} +- {new[key]['spread']:.3g} |")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, help="the earlier install's clayflow command")
    parser.add_argument("--current", default=shutil.which("clayflow") or "clayflow",
                        help="this checkout's clayflow command (default: the one on PATH)")
    parser.add_argument("--baseline-label", default="baseline", help="what the baseline is")
    parser.add_argument("--repeats", type=int, default=1, help="runs of each, alternating")
    parser.add_argument("--out", type=Path, default=Path("runs/reproduce-speed"),
                        help="folder for the two studies")
    parser.add_argument("--results", type=Path, default=RESULTS, help="markdown file to write")
    args = parser.parse_args()
    header = machine_lines(f"python benchmarks/reproduce_speed.py --baseline ... "
                           f"--repeats {args.repeats}")
    walls = {"before": [], "after": []}
    for _ in range(args.repeats):
        for which, command in (("before", args.baseline), ("after", args.current)):
            walls[which].append(timed_reproduce(command, args.out / which))
            print(which, f"{walls[which][-1]:.1f} s", flush=True)
    before, after = (json.loads((args.out / w / "summary.json").read_text())
                     for w in ("before", "after"))
    median = {w: statistics.median(v) for w, v in walls.items()}
    lines = ["# `clayflow reproduce`: this checkout against an earlier one, same machine", "",
             *header, f"- baseline: {args.baseline_label}", "",
             "| | wall (s), each run | median (s) |", "|---|---|---|",
             *[f"| {w} | {', '.join(f'{x:.1f}' for x in v)} | {median[w]:.1f} |"
               for w, v in walls.items()],
             f"| after / before | | {median['after'] / median['before']:.2f} |", "",
             "## Shear envelopes (difference in standard errors of mu_p)", "",
             "| case | mu_p before | mu_p after | difference / SE | strength before (nN) | "
             "strength after (nN) |", "|---|---|---|---|---|---|",
             *envelope_rows(before, after), "",
             "## Approach (Fig. 5): mean +- spread across the 12 rotations", "",
             "| arrangement | metric | before | after |", "|---|---|---|---|",
             *approach_rows(before, after)]
    args.results.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.results}")


if __name__ == "__main__":
    main()
