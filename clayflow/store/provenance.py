"""What a result was made with: software versions (every statepoint) and the machine (every
committed benchmark result)."""

from __future__ import annotations

import math
import os
import platform
import sys
from pathlib import Path


def software_versions() -> dict:
    """Versions of clayflow and what it runs on (recorded in every statepoint)."""
    import importlib.metadata as md

    from .. import __version__

    out = {"clayflow": __version__, "python": sys.version.split()[0]}
    for package in ("lammps", "numpy", "MDAnalysis", "matplotlib"):
        try:
            out[package] = md.version(package)
        except md.PackageNotFoundError:
            out[package] = "not installed"
    return out


def machine(with_load: bool = True) -> str:
    """One line describing this machine (for every committed result), with the 1-min load
    average unless ``with_load`` is false."""
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    described = (f"{os.cpu_count()} cores, {cpu or platform.processor()}, "
                 f"Python {platform.python_version()}")
    if not with_load:
        return described
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    return f"{described}, load average {load:.2f}"
