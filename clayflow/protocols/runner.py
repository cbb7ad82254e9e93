"""Running a protocol's cases (rotations, loads) one by one into a run folder.

Shared by every protocol (see :mod:`clayflow.protocols.base` for the contract): each case is
one standalone deck ``deck/<tag>.lmp`` whose outputs go to ``raw/<tag>/``. Cases already
complete are kept (resume); a case is started afresh otherwise; the status records progress,
interruption and failure with its message. The folder is locked while this process writes it.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

from ..errors import SimulationError
from ..runfolder import RunFolder, software_versions
from .registry import lookup


@dataclass
class RunResult:
    """What a protocol's ``run`` returns: the folder, the pre-run checks, the analysis."""

    folder: RunFolder
    checks: dict
    analysis: object = None


def open_run_folder(protocol, run_dir, overwrite: bool = False) -> RunFolder:
    """The run folder of a protocol (locked): its statepoint holds every input and the versions."""
    return RunFolder.open(run_dir, inputs={"protocol": protocol.kind, **protocol.to_dict()},
                          versions=software_versions(), overwrite=overwrite)


def run_protocol(protocol, run_dir, overwrite=False, progress=None, chunk_steps: int = 2000,
                 analyse: bool = True, figures: bool = True) -> RunResult:
    """Check, open the folder, write the deck (once), run the cases, analyse, mark complete.

    ``analyse=False`` leaves the raw outputs only; ``figures=False`` analyses without figures
    (what a calibration iterate needs).
    """
    say = progress or (lambda text: print(text, file=sys.stderr, flush=True))
    checks = protocol.check()
    with open_run_folder(protocol, run_dir, overwrite) as folder:
        if not (folder.deck / f"in.{protocol.kind}.lmp").exists() or overwrite:
            protocol.write_deck(folder.deck)
        done = run_cases(folder, protocol, say, chunk_steps, overwrite)
        result = RunResult(folder=folder, checks=checks)
        if analyse:
            result.analysis = lookup(protocol.kind).analyse(folder.path, figures=figures)
        folder.set_status("complete", done)
    return result


def run_cases(folder: RunFolder, protocol, say, chunk_steps: int = 2000,
              overwrite: bool = False) -> list[str]:
    """Run ``deck/<tag>.lmp`` for each case not yet complete; return the completed tags.

    Every case deck defines equal-style variables ``sep`` (um) and ``fn`` (nN): they are
    watched between chunks, reported, and a NaN stops the run with a clear error. A protocol
    may watch more (``protocol.watch``) and stop a case itself (``protocol.check_progress``).
    """
    from .. import engine  # the only route to LAMMPS

    tags = protocol.case_tags()
    done = [] if overwrite else list(folder.status.get("completed", []))
    folder.set_status("running", done)
    try:
        for index, tag in enumerate(tags, start=1):
            label = f"[{index}/{len(tags)}] {tag}"
            if tag in done:
                say(f"{label}: already complete, kept")
                continue
            wall = _run_case(engine, folder, protocol, tag, label, say, chunk_steps)
            done.append(tag)
            folder.record_case_time(tag, wall)
            folder.set_status("running", done)
    except KeyboardInterrupt:
        folder.set_status("interrupted", done, "interrupted by the user; rerun to resume")
        raise
    except SimulationError as exc:
        folder.set_status("failed", done, str(exc))
        raise
    return done


def _run_case(engine, folder: RunFolder, protocol, tag: str, label: str, say,
              chunk_steps: int) -> float:
    """Run one case; return its wall time (s)."""
    raw = folder.raw / tag
    raw.mkdir(parents=True, exist_ok=True)
    for stale in raw.glob("*"):
        stale.unlink()  # an unfinished earlier attempt at this case
    started = time.perf_counter()

    def on_chunk(p):
        sep, fn = p.watched["sep"], p.watched["fn"]
        if not all(math.isfinite(v) for v in p.watched.values()):
            raise SimulationError(f"{tag}: the platelet force or position became NaN at step "
                                  f"{p.step} (the run blew up)", run_dir=folder.path,
                                  fix="reduce timestep_us (or let clayflow choose it) or raise "
                                      "the damping")
        if hasattr(protocol, "check_progress"):
            protocol.check_progress(tag, p.watched, folder.path)
        if p.step == p.total_steps or p.step % (5 * chunk_steps) == 0:
            say(f"{label}: step {p.step}/{p.total_steps}  h = {sep:.5f} um  "
                f"F = {fn:.4g} nN  ({time.perf_counter() - started:.1f} s)")

    engine.run_deck(folder.deck / f"{tag}.lmp",
                    variables={"deck": folder.deck.resolve(), "out": folder.raw.resolve()},
                    log_file=raw / "log.lammps", chunk_steps=chunk_steps,
                    watch=getattr(protocol, "watch", ("sep", "fn")), on_chunk=on_chunk,
                    run_dir=folder.path)
    wall = time.perf_counter() - started
    say(f"{label}: done ({wall:.1f} s)")
    return wall
