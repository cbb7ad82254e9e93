"""Run a deck in-process through the LAMMPS Python module, in chunks.

A deck file is executed command by command; each plain ``run N`` (N > 0) is split into chunks
(``run n start S stop S+N pre no post no`` after the first) so progress can be reported and the
run interrupted between chunks. Chunking does not change the trajectory: no setup is repeated
between chunks, and start/stop keep ``ramp()`` and every run-relative quantity spanning the
whole run, as under ``lmp -in``.
``run N upto`` (optionally ``start S``: how a resumed run reaches the same last step N) is
chunked the same way, from the current step up to N. A run that ends early (``fix halt`` with
``error continue``) is not continued. Every other line, ``run 0`` and ``run N`` with other
keywords included, is passed through unchanged, so the same file runs identically under
``lmp -in``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from clayflow.engine.failures import translate_error
from clayflow.engine.session import new_lammps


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


#: steps per in-process chunk (progress, watched values and Ctrl-C act between chunks)
CHUNK_STEPS = 2000
_RUN = re.compile(r"^\s*run\s+(\d+)\s*$")
_RUN_UPTO = re.compile(r"^\s*run\s+(\d+)\s+upto(?:\s+start\s+(\d+))?\s*$")


@dataclass
class Progress:
    """What the engine knows between two chunks."""

    step: int
    total_steps: int
    watched: dict


def run_deck(deck_file: Path, variables: dict, log_file: Path, chunk_steps: int = CHUNK_STEPS,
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
            match, upto = _RUN.match(line), _RUN_UPTO.match(line)
            if not (match or upto):
                send_command(lmp, line, run_dir)
                continue
            first = int(lmp.extract_global("ntimestep"))
            if upto:  # up to step N, the run-relative start at S (default: here)
                total = int(upto.group(1)) - first
                begin = int(upto.group(2)) if upto.group(2) is not None else first
            else:
                total, begin = int(match.group(1)), first
            if total <= 0:  # a static evaluation (or nothing left): nothing to chunk
                send_command(lmp, line, run_dir)
                continue
            done = 0
            while done < total:
                n = min(chunk_steps, total - done)
                pre = "yes" if done == 0 else "no"
                post = "yes" if done + n == total else "no"
                # start/stop: ramp() and other run-relative quantities span the whole run N,
                # as under lmp -in, not each chunk
                send_command(lmp, f"run {n} start {begin} stop {first + total} pre {pre} post {post}",
                             run_dir)
                done += n
                reached = int(lmp.extract_global("ntimestep")) - first
                if on_chunk is not None:
                    watched = {name: lmp.extract_variable(name) for name in watch}
                    on_chunk(Progress(step=reached, total_steps=total, watched=watched))
                if reached < done:  # the run was ended early (fix halt): as under lmp -in
                    break
    finally:
        lmp.close()


def open_deck(deck_file: Path, variables: dict):
    """A LAMMPS instance that has executed a deck up to (not including) its first ``run``, to
    look inside a state before it is integrated (forces, velocities at full precision). The
    caller closes it."""
    cmdargs = ["-log", "none", "-screen", "none"]
    for name, value in variables.items():
        cmdargs += ["-var", name, str(value)]
    lmp = new_lammps(cmdargs)
    for line in logical_lines(deck_file):
        if line.split()[:1] == ["run"]:
            break
        send_command(lmp, line)
    return lmp


def send_command(lmp, line: str, run_dir=None) -> None:
    """One LAMMPS command; a LAMMPS error becomes a clayflow error (cause, run folder, fix)."""
    try:
        lmp.command(line)
    except Exception as exc:  # LAMMPS raises a plain Exception whose text starts with ERROR
        raise translate_error(str(exc), run_dir) from None
