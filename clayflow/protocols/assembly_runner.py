"""Running an assembly protocol into its run folder, and resuming it from its checkpoints.

The run folder is the one of every protocol (statepoint, status, deck, raw, curves, summary,
figures, report; locked while this process writes it). One run per folder:

- a complete run (status complete, ``raw/final.data`` present) is kept and re-analysed;
- an unfinished run with checkpoints (``raw/ckpt.<step>.restart``) resumes from the newest
  with ``deck/in.<kind>.resume.lmp`` (a log per attempt, ``raw/log.resume-<step>.lammps``):
  rerunning the same command after a kill or Ctrl-C continues it; a checkpoint that LAMMPS
  cannot read (cut short by the kill) is set aside as ``*.broken`` and the one before is used;
  the snapshot file a kill left with a cut gzip stream is cut back to its last whole frame
  first (the resumed run appends to it), and after the resumed run it is rewritten as one gzip
  stream with one frame per step, the last written (OVITO reads only the first stream of a
  file that LAMMPS appended to);
- otherwise the run starts afresh from ``deck/in.<kind>.lmp`` (``raw/`` emptied first).

In-process runs go in chunks (progress, NaN watch, Ctrl-C between chunks, all but the two
newest checkpoints pruned); ``nprocs`` > 1 runs the same deck as ``mpirun -np N lmp -in``.
What LAMMPS wrote (record, snapshots, log) stays in ``raw/`` whatever happens.
"""

from __future__ import annotations

import gzip
import math
import os
import re
import sys
import time
import zlib
from pathlib import Path

from ..errors import ParameterError, SimulationError
from .registry import lookup
from .runner import RunResult, open_run_folder

_CKPT = re.compile(r"^ckpt\.(\d+)\.restart$")
#: checkpoints kept while a run goes (the newest may be cut short by a kill)
KEEP_CHECKPOINTS = 2
DUMP_FILE = "dump.lammpstrj.gz"


def checkpoints(raw: Path) -> list[tuple[int, Path]]:
    """The checkpoints in ``raw`` as (step, path), oldest first."""
    found = [(int(m.group(1)), p) for p in Path(raw).glob("ckpt.*.restart")
             if (m := _CKPT.match(p.name))]
    return sorted(found)


def prune_checkpoints(raw: Path, keep: int = KEEP_CHECKPOINTS) -> None:
    """Delete all but the ``keep`` newest checkpoints."""
    for _, path in checkpoints(raw)[:-keep] if keep else checkpoints(raw):
        path.unlink(missing_ok=True)


def repair_dump(path: Path) -> int:
    """Cut a gzipped LAMMPS text dump back to its whole frames (a kill leaves the last gzip
    member unfinished, and anything appended after it unreadable); returns the frames kept.
    A dump that reads to its end is left as it is."""
    path = Path(path)
    if not path.exists():
        return 0
    raw, text = path.read_bytes(), bytearray()
    intact = True
    while raw:
        inflater = zlib.decompressobj(wbits=31)
        try:
            text += inflater.decompress(raw)
        except zlib.error:
            intact = False
            break
        if not inflater.eof:
            intact = False
            text += inflater.flush()
            break
        raw = inflater.unused_data
    lines = bytes(text).split(b"\n")
    n_atoms = int(lines[3]) if len(lines) > 3 and lines[3].strip().isdigit() else 0
    per_frame = 9 + n_atoms
    frames = (len(lines) - 1) // per_frame if n_atoms else 0
    if intact and n_atoms and len(lines) - 1 == frames * per_frame:
        return frames
    tmp = path.with_name(path.name + ".tmp")
    with gzip.open(tmp, "wb") as handle:
        handle.write(b"\n".join(lines[:frames * per_frame]) + (b"\n" if frames else b""))
    os.replace(tmp, path)
    return frames


def consolidate_dump(path: Path) -> int:
    """Rewrite a gzipped dump that runs appended to as one gzip stream, one frame per step (the
    last written wins, steps ascending); returns the frames kept. OVITO 3.17 reads only the
    first stream of a multi-stream file; Python's gzip and MDAnalysis read them all."""
    path = Path(path)
    if not path.exists():
        return 0
    with gzip.open(path, "rb") as handle:
        text = handle.read()
    frames = {}
    for chunk in text.split(b"ITEM: TIMESTEP\n")[1:]:
        frames[int(chunk.split(b"\n", 1)[0])] = chunk
    tmp = path.with_name(path.name + ".tmp")
    with gzip.open(tmp, "wb") as handle:
        for step in sorted(frames):
            handle.write(b"ITEM: TIMESTEP\n" + frames[step])
    os.replace(tmp, path)
    return len(frames)


def run_assembly(protocol, run_dir, overwrite: bool = False, progress=None,
                 chunk_steps: int = 2000, nprocs: int = 1, analyse: bool = True,
                 figures: bool = True) -> RunResult:
    """Check, open the folder, write the deck (once), run or resume, analyse, mark complete."""
    say = progress or (lambda text: print(text, file=sys.stderr, flush=True))
    if not (isinstance(nprocs, int) and nprocs >= 1):
        raise ParameterError("nprocs", nprocs, "an integer >= 1 (MPI ranks)")
    if not (isinstance(chunk_steps, int) and chunk_steps >= 1):
        raise ParameterError("chunk_steps", chunk_steps, "an integer >= 1")
    checks = protocol.check()
    kind = protocol.kind
    with open_run_folder(protocol, run_dir, overwrite) as folder:
        if overwrite:
            _empty(folder.raw)
        if overwrite or not (folder.deck / f"in.{kind}.lmp").exists():
            protocol.write_deck(folder.deck)
        if _finished(folder):
            say(f"{kind}: already complete, kept")
        else:
            _run_or_resume(folder, protocol, say, chunk_steps, nprocs)
        result = RunResult(folder=folder, checks=checks)
        if analyse:
            result.analysis = lookup(kind).analyse(folder.path, figures=figures)
        folder.set_status("complete", [kind], folder.status.get("message", ""))
    return result


def _run_or_resume(folder, protocol, say, chunk_steps: int, nprocs: int) -> None:
    kind = protocol.kind
    resume_deck = folder.deck / f"in.{kind}.resume.lmp"
    found = checkpoints(folder.raw) if resume_deck.exists() else []
    while True:
        variables = {"deck": folder.deck.resolve(), "out": folder.raw.resolve()}
        if found:
            repair_dump(folder.raw / DUMP_FILE)
            step, ckpt = found[-1]
            deck, log = resume_deck, folder.raw / f"log.resume-{step}.lammps"
            variables["ckpt"] = ckpt.resolve()
            message, tag = f"resumed from {ckpt.name}", f"resume-{step}"
            say(f"{kind}: resuming from {ckpt.name} (step {step} of {protocol.n_steps})")
        else:
            _empty(folder.raw)
            deck, log = folder.deck / f"in.{kind}.lmp", folder.raw / "log.lammps"
            message, tag = "", "run"
        folder.set_status("running", [], message)
        try:
            wall = _execute(folder, protocol, deck, variables, log, say, chunk_steps, nprocs,
                            found[-1][0] if found else 0)
        except KeyboardInterrupt:
            folder.set_status("interrupted", [], "interrupted by the user; rerun the same "
                              "command to resume from the newest checkpoint")
            raise
        except SimulationError as exc:
            if found and _unreadable_checkpoint(log, exc):
                broken = found.pop()[1]
                broken.replace(broken.with_name(broken.name + ".broken"))
                say(f"{kind}: {broken.name} is unreadable (cut short?), set aside")
                continue
            folder.set_status("failed", [], str(exc))
            raise
        folder.record_case_time(tag, wall)
        if found:
            consolidate_dump(folder.raw / DUMP_FILE)
        prune_checkpoints(folder.raw, keep=1)
        folder.set_status("running", [], message)
        return


def _execute(folder, protocol, deck: Path, variables: dict, log: Path, say, chunk_steps: int,
             nprocs: int, first_step: int = 0) -> float:
    """Run one deck (in-process in chunks, or under mpirun) from ``first_step``; return its
    wall time (s)."""
    from .. import engine  # the only route to LAMMPS

    started = time.perf_counter()
    label = protocol.kind
    if nprocs > 1:
        say(f"{label}: mpirun -np {nprocs} lmp -in {deck.name}")
        engine.run_lmp(deck.resolve(), cwd=folder.deck.resolve(), nprocs=nprocs,
                       variables=variables, log_file=log.resolve())
    else:
        def on_chunk(p):
            if not all(math.isfinite(v) for v in p.watched.values()):
                raise SimulationError(f"{label}: the sample stress or solids fraction became NaN "
                                      f"at step {p.step} of this run (it blew up)",
                                      run_dir=folder.path,
                                      fix="lower timestep_us (or let clayflow choose it), the "
                                          "strain rate or the body force")
            prune_checkpoints(folder.raw)
            if p.step == p.total_steps or p.step % (5 * chunk_steps) == 0:
                w = p.watched
                say(f"{label}: step {first_step + p.step}/{protocol.n_steps}  "
                    f"solids fraction {w['phi']:.4f}  "
                    f"p = {w['p']:.4g} kPa  ({time.perf_counter() - started:.1f} s)")

        engine.run_deck(deck, variables=variables, log_file=log, chunk_steps=chunk_steps,
                        watch=protocol.watch, on_chunk=on_chunk, run_dir=folder.path)
    wall = time.perf_counter() - started
    say(f"{label}: done ({wall:.1f} s)")
    return wall


def _finished(folder) -> bool:
    """LAMMPS finished this folder's run: ``final.data`` written, and the status complete or
    the newest log closed by LAMMPS (an analysis that failed afterwards is simply redone)."""
    if not (folder.raw / "final.data").exists():
        return False
    if folder.status.get("state") == "complete":
        return True
    logs = sorted(folder.raw.glob("log*.lammps"), key=lambda p: p.stat().st_mtime)
    return bool(logs) and "Total wall time" in logs[-1].read_text()[-200:]


def _unreadable_checkpoint(log: Path, exc: SimulationError) -> bool:
    """Did a resume fail while reading its checkpoint (before any run set up)?"""
    try:
        text = log.read_text()
    except OSError:
        text = ""
    started = any(line.split()[:1] == ["Step"] for line in text.splitlines())
    return not started and "restart" in (exc.lammps_message + str(exc)).lower()


def _empty(raw: Path) -> None:
    """Remove what an earlier attempt left in ``raw/`` (files only)."""
    for path in Path(raw).glob("*"):
        if path.is_file():
            path.unlink()
