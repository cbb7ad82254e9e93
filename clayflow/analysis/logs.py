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
_ROW = re.compile(r"^(\w+)\s+\|\s*(\S+)\s*\|\s*(\S+)\s*\|\s*(\S+)\s*\|\s*(\S+)\s*\|\s*(\S+)")
_OTHER = re.compile(r"^Other\s+\|\s*\|\s*(\S+)")


def read_log(path) -> dict:
    """Sums over every run in a log: loop time (s), steps; the last run's atoms, neighbour
    pairs (at the end of the last run with a summary) and average time per section (s)."""
    out = {"loop_s": 0.0, "steps": 0, "atoms": 0, "neighbor_pairs": None, "procs": 1,
           "sections_s": {name: 0.0 for name in SECTIONS}}
    try:
        lines = Path(path).read_text().splitlines()
    except OSError:
        return out
    for line in lines:
        if m := _LOOP.match(line):
            out["loop_s"] += float(m.group(1))
            out["procs"], out["steps"] = int(m.group(2)), out["steps"] + int(m.group(3))
            out["atoms"] = int(m.group(4))
        elif m := _NEIGH.match(line):
            out["neighbor_pairs"] = int(m.group(1))
        elif (m := _ROW.match(line)) and m.group(1) in SECTIONS:
            out["sections_s"][m.group(1)] += float(m.group(3))  # average over ranks
        elif m := _OTHER.match(line):
            out["sections_s"]["Other"] += float(m.group(1))
    return out


_CPU = re.compile(r"^([\d.]+)% CPU use with (\d+) MPI tasks x (\d+) OpenMP threads")
_PER_RANK = re.compile(r"^(Nlocal|Nghost|Neighs):\s+(\S+) ave\s+(\S+) max\s+(\S+) min")


def read_runs(path) -> list[dict]:
    """Every run of a log with its loop time (s), procs, steps, atoms and, where LAMMPS printed
    its breakdown, ``sections`` {name: {min, avg, max}} (s), ``per_rank`` {Nlocal, Nghost,
    Neighs: {ave, max, min}} and ``cpu_percent``."""
    runs, current = [], None
    try:
        lines = Path(path).read_text().splitlines()
    except OSError:
        return runs
    for line in lines:
        if m := _LOOP.match(line):
            current = {"loop_s": float(m.group(1)), "procs": int(m.group(2)),
                       "steps": int(m.group(3)), "atoms": int(m.group(4)), "sections": {},
                       "per_rank": {}, "cpu_percent": None}
            runs.append(current)
        elif current is None:
            continue
        elif m := _CPU.match(line):
            current["cpu_percent"] = float(m.group(1))
        elif (m := _ROW.match(line)) and m.group(1) in SECTIONS:
            current["sections"][m.group(1)] = {"min": float(m.group(2)), "avg": float(m.group(3)),
                                               "max": float(m.group(4))}
        elif m := _OTHER.match(line):
            current["sections"]["Other"] = {"min": None, "avg": float(m.group(1)), "max": None}
        elif m := _PER_RANK.match(line):
            current["per_rank"][m.group(1)] = {"ave": float(m.group(2)), "max": float(m.group(3)),
                                               "min": float(m.group(4))}
    return runs
