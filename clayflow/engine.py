"""The only module that imports ``lammps``: run decks in-process or as ``lmp`` / ``mpirun``.

Three steps, as for any file-based calculator: the deck is written elsewhere (``deck.py``);
here it is executed; the results are read by ``analysis.py`` from the files LAMMPS wrote.

In-process, a deck file is executed command by command through the LAMMPS Python module;
each ``run N`` is split into chunks (``run n pre no post no`` after the first) so progress can
be reported and the run interrupted between chunks. Chunking does not change the trajectory:
no setup is repeated between chunks. The same file runs unchanged under ``lmp -in``.
"""

from __future__ import annotations

import ctypes
import importlib.metadata
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .errors import SimulationError

_preloaded = False


def preload_mpi() -> None:
    """Load the MPICH wheel's libmpi globally, so liblammps finds it (see LAMMPS_NOTES.md)."""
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


def lammps_version() -> str:
    """LAMMPS version as a date integer string, e.g. '20250722'."""
    lmp = new_lammps(["-log", "none", "-screen", "none"])
    try:
        return str(lmp.version())
    finally:
        lmp.close()


def logical_lines(path: Path) -> list[str]:
    """Deck lines with '&' continuations joined, as LAMMPS reads them."""
    lines, pending = [], ""
    for raw in Path(path).read_text().splitlines():
        stripped = raw.rstrip()
        if stripped.endswith("&"):
            pending += stripped[:-1] + " "
            continue
        lines.append(pending + stripped)
        pending = ""
    if pending:
        lines.append(pending)
    return lines


_RUN = re.compile(r"^\s*run\s+(\d+)\s*$")


@dataclass
class Progress:
    """What the engine knows between two chunks."""

    step: int
    total_steps: int
    watched: dict


def run_deck(deck_file: Path, variables: dict, log_file: Path, chunk_steps: int = 1000,
             watch: tuple[str, ...] = (), on_chunk: Callable[[Progress], None] | None = None,
             run_dir: Path | None = None) -> None:
    """Execute a deck file in-process; ``run N`` lines are split into chunks.

    ``variables`` become ``-var name value`` (index variables in the deck yield to them).
    After each chunk the equal-style variables named in ``watch`` are read and passed with
    the step count to ``on_chunk``, which may raise to stop the run. LAMMPS errors are
    translated into :class:`SimulationError` naming the cause, the run folder and a fix.
    """
    log_file = Path(log_file)
    log_file.parent.mkdir(parents=True, exist_ok=True)
    cmdargs = ["-log", str(log_file), "-screen", "none"]
    for name, value in variables.items():
        cmdargs += ["-var", name, str(value)]
    lmp = new_lammps(cmdargs)
    try:
        for line in logical_lines(deck_file):
            match = _RUN.match(line)
            if not match:
                _command(lmp, line, run_dir)
                continue
            total = int(match.group(1))
            done = 0
            while done < total:
                n = min(chunk_steps, total - done)
                pre = "yes" if done == 0 else "no"
                post = "yes" if done + n == total else "no"
                _command(lmp, f"run {n} pre {pre} post {post}", run_dir)
                done += n
                if on_chunk is not None:
                    watched = {name: lmp.extract_variable(name) for name in watch}
                    on_chunk(Progress(step=done, total_steps=total, watched=watched))
    finally:
        lmp.close()


def _command(lmp, line: str, run_dir) -> None:
    try:
        lmp.command(line)
    except Exception as exc:  # LAMMPS raises a plain Exception whose text starts with ERROR
        raise translate_error(str(exc), run_dir) from None


# (pattern in the LAMMPS message, cause, fix)
_KNOWN_FAILURES = [
    ("Pair distance < table inner cutoff",
     "two spheres came closer than the start of the pair table (the platelets interpenetrated "
     "or the table starts too far out)",
     "tabulate the law from a smaller r_min_um, stop the approach earlier, or lower the load"),
    ("Lost atoms",
     "atoms left the simulation (the run blew up)",
     "reduce the timestep or the drive velocity, or raise the damping"),
    ("Out of range atoms",
     "atoms moved too far in one step (the run blew up)",
     "reduce the timestep or the drive velocity"),
    ("Cannot open",
     "LAMMPS could not open a file",
     "check that the run folder is complete and writable (rerun to regenerate the deck)"),
]


def translate_error(message: str, run_dir=None) -> SimulationError:
    """Turn a LAMMPS error message into a clayflow error with cause and fix."""
    text = message.strip()
    for pattern, cause, fix in _KNOWN_FAILURES:
        if pattern in text:
            return SimulationError(cause, run_dir=run_dir, fix=fix, lammps_message=text)
    return SimulationError("LAMMPS stopped with an error", run_dir=run_dir,
                           fix="see log.lammps in the run folder", lammps_message=text)


# ------------------------------------------------------------------ external lmp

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
    cmd = [lmp_executable(), "-nocite", "-in", str(deck_file), "-screen", "none"]
    if log_file is not None:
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
        raise translate_error("\n".join(tail), run_dir=cwd)
    return result


# ------------------------------------------------------------------ table check

def pair_write_forces(table_file: Path, keyword: str, cutoff_um: float, r_um: np.ndarray,
                      workdir: Path) -> np.ndarray:
    """Force (nN) that LAMMPS's ``pair_style table linear`` gives at each r, via ``pair_write``.

    ``r_um`` must be evenly spaced; LAMMPS evaluates its interpolated table there.
    """
    n_points = _table_points(table_file, keyword)
    out = Path(workdir) / "pair_write.txt"
    out.unlink(missing_ok=True)
    lmp = new_lammps(["-log", "none", "-screen", "none"])
    try:
        for cmd in ["units micro", "atom_style atomic", "region box block 0 1 0 1 0 1",
                    "create_box 1 box", "mass 1 1.0", f"pair_style table linear {n_points}",
                    f"pair_coeff 1 1 {table_file} {keyword} {cutoff_um:.12g}",
                    f"pair_write 1 1 {r_um.size} r {r_um[0]:.15g} {r_um[-1]:.15g} {out} CHECK"]:
            _command(lmp, cmd, None)
    finally:
        lmp.close()
    rows = [line.split() for line in out.read_text().splitlines()
            if line.strip()[:1].isdigit()]
    return np.array([float(row[3]) for row in rows])


def _table_points(table_file: Path, keyword: str) -> int:
    lines = Path(table_file).read_text().splitlines()
    index = next(i for i, line in enumerate(lines) if line.strip() == keyword)
    return int(lines[index + 1].split()[1])
