"""What the assembly benchmarks share: the header of every result (command, date, machine,
load) and running a clayflow command into a runs folder."""

from __future__ import annotations

import importlib.metadata as md
import os
import time
from datetime import datetime

from clayflow.cli.main import main as clayflow
from clayflow.store import machine


def machine_lines(command: str) -> list[str]:
    """Markdown bullet lines: command, date, machine (cores, CPU, Python, versions), load average."""
    versions = ", ".join(f"{p} {md.version(p)}" for p in ("lammps", "mpich", "clayflow", "numpy",
                                                          "MDAnalysis"))
    load = os.getloadavg()
    return [f"- command: `{command}`",
            f"- date: {datetime.now().astimezone():%Y-%m-%d %H:%M %Z}",
            f"- machine: {machine(with_load=False)} (nproc {len(os.sched_getaffinity(0))}); "
            f"{versions}",
            f"- load average when it started (1/5/15 min): {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}"
            " (the 2 cores are shared with other work: read ratios and medians, not absolute times)"]


def run_clayflow(argv: list[str], runs_dir) -> float:
    """Run ``clayflow argv --runs-dir runs_dir`` in-process; its wall time (s). A non-zero exit
    stops the benchmark with the command that failed."""
    started = time.perf_counter()
    code = clayflow(argv + ["--runs-dir", str(runs_dir)])
    if code:
        raise SystemExit(f"clayflow {' '.join(argv)} exited {code}")
    return time.perf_counter() - started
