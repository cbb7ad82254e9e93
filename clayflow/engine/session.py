"""The one place that imports ``lammps``: MPI preloaded, then a fresh LAMMPS instance."""

from __future__ import annotations

import ctypes
import importlib.metadata

_preloaded = False


def preload_mpi() -> None:
    """Load the MPICH wheel's libmpi globally, so liblammps finds it.

    liblammps looks for ``libmpi.so.12`` only next to itself, while the MPICH wheel installs it
    in ``<venv>/lib`` (docs/lammps-notes.md); loading it first with RTLD_GLOBAL satisfies the
    import from any virtual environment location.
    """
    global _preloaded
    if _preloaded:
        return
    try:
        files = importlib.metadata.files("mpich") or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    for entry in files:
        if entry.name == "libmpi.so.12":
            ctypes.CDLL(str(entry.locate()), mode=ctypes.RTLD_GLOBAL)
            break
    _preloaded = True


def new_lammps(cmdargs: list[str]):
    """A fresh ``lammps.lammps`` instance (MPI preloaded first)."""
    preload_mpi()
    from lammps import lammps  # imported lazily: the rest of clayflow never needs it

    return lammps(cmdargs=["-nocite", *cmdargs])
