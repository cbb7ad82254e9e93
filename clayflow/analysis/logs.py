"""What a LAMMPS log says about cost: loop time, steps, neighbour pairs, the timing breakdown.

:func:`read_log` sums a whole log; :func:`read_runs` gives each run with a timing breakdown
separately (sections min/avg/max over ranks, atoms and ghosts per rank, CPU use), which is
what per-rank costs of a long run need (a chunked in-process run prints the breakdown of its
last chunk only).
"""

from __future__ import annotations

import re
from pathlib import Path

SECTIONS = ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")
_LOOP = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_NEIGH = re.compile(r"^Total # of neighbors = (\d+)")
_BUILDS = re.compile(r"^Neighbor list builds = (\d+)")
_ROW = re.compile(r"^(\w+)\s+\|\s*(\S+)\s*\|\s*(\S+)\s*\|\s*(\S+)\s*\|\s*(\S+)\s*\|\s*(\S+)")
_OTHER = re.compile(r"^Other\s+\|\s*\|\s*(\S+)")


def read_log(path) -> dict:
    """Sums over every run in a log (:func:`read_runs`): loop time (s), steps; the last run's
    atoms and procs, the last neighbour-pair count printed, and the time per section (s,
    averaged over ranks, summed over runs)."""
    runs = read_runs(path)
    pairs = [run["neighbor_pairs"] for run in runs if run["neighbor_pairs"] is not None]
    return {"loop_s": sum(run["loop_s"] for run in runs),
            "steps": sum(run["steps"] for run in runs),
            "atoms": runs[-1]["atoms"] if runs else 0, "procs": runs[-1]["procs"] if runs else 1,
            "neighbor_pairs": pairs[-1] if pairs else None,
            "sections_s": {name: sum(run["sections"].get(name, {}).get("avg") or 0.0 for run in runs)
                           for name in SECTIONS}}


_CPU = re.compile(r"^([\d.]+)% CPU use with (\d+) MPI tasks x (\d+) OpenMP threads")
_PER_RANK = re.compile(r"^(Nlocal|Nghost|Neighs):\s+(\S+) ave\s+(\S+) max\s+(\S+) min")


def read_runs(path) -> list[dict]:
    """Every run of a log with its loop time (s), procs, steps, atoms and, where LAMMPS printed
    its breakdown, ``sections`` {name: {min, avg, max}} (s), ``per_rank`` {Nlocal, Nghost,
    Neighs: {ave, max, min}}, ``cpu_percent``, ``neighbor_pairs`` and ``neighbor_builds``."""
    runs, current = [], None
    try:
        lines = Path(path).read_text().splitlines()
    except OSError:
        return runs
    for line in lines:
        if m := _LOOP.match(line):
            current = {"loop_s": float(m.group(1)), "procs": int(m.group(2)),
                       "steps": int(m.group(3)), "atoms": int(m.group(4)), "sections": {},
                       "per_rank": {}, "cpu_percent": None, "neighbor_pairs": None,
                       "neighbor_builds": None}
            runs.append(current)
        elif current is None:
            continue
        elif m := _CPU.match(line):
            current["cpu_percent"] = float(m.group(1))
        elif m := _NEIGH.match(line):
            current["neighbor_pairs"] = int(m.group(1))
        elif m := _BUILDS.match(line):
            current["neighbor_builds"] = int(m.group(1))
        elif (m := _ROW.match(line)) and m.group(1) in SECTIONS:
            current["sections"][m.group(1)] = {"min": float(m.group(2)), "avg": float(m.group(3)),
                                               "max": float(m.group(4))}
        elif m := _OTHER.match(line):
            current["sections"]["Other"] = {"min": None, "avg": float(m.group(1)), "max": None}
        elif m := _PER_RANK.match(line):
            current["per_rank"][m.group(1)] = {"ave": float(m.group(2)), "max": float(m.group(3)),
                                               "min": float(m.group(4))}
    return runs
