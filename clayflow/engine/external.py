"""Run a deck with the wheel's ``lmp`` executable, or ``mpirun -np N lmp``."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from ..errors import SimulationError
from .failures import translate_error


def lmp_executable() -> str:
    """Path of the ``lmp`` console script of the LAMMPS wheel in this environment."""
    candidate = Path(sys.executable).with_name("lmp")
    if candidate.exists():
        return str(candidate)
    found = shutil.which("lmp")
    if not found:
        raise SimulationError("no 'lmp' executable found", fix="pip install 'lammps[mpi]'")
    return found


def run_lmp(deck_file: Path, cwd: Path, nprocs: int = 1, variables: dict | None = None,
            log_file: Path | None = None, timeout_s: float | None = None) -> subprocess.CompletedProcess:
    """Run a deck with the ``lmp`` executable (``mpirun -np N`` when nprocs > 1)."""
    cmd = [lmp_executable(), "-nocite", "-in", str(Path(deck_file).resolve()), "-screen", "none"]
    if log_file is not None:
        log_file = Path(log_file).resolve()  # the run starts in cwd: paths from here
        log_file.parent.mkdir(parents=True, exist_ok=True)  # else LAMMPS aborts silently
        cmd += ["-log", str(log_file)]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    if nprocs > 1:
        mpirun = Path(sys.executable).with_name("mpirun")
        cmd = [str(mpirun if mpirun.exists() else "mpirun"), "-np", str(nprocs), *cmd]
    result = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout_s,
                            env={**os.environ})
    if result.returncode != 0:
        tail = (result.stdout + result.stderr).strip().splitlines()[-5:]
        raise translate_error("\n".join(_log_errors(log_file) + tail), run_dir=cwd)
    return result


def _log_errors(log_file: Path | None) -> list[str]:
    """The ERROR lines of a log (with ``-screen none`` the message is only there)."""
    try:
        lines = Path(log_file).read_text().splitlines() if log_file is not None else []
    except OSError:
        return []
    return [line for line in lines if line.startswith("ERROR")][-2:]
