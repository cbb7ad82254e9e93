"""The one runner: a protocol's cases into its run folder, in-process or under ``mpirun``.

``run(protocol, run_dir)``: check everything before LAMMPS starts; open (or reopen for the same
inputs) and lock the run folder; write the deck once; run each case not yet complete; analyse
the raw outputs into a results object (the kind's analysis in the registry) and present it
(curves, summary, figures, report); mark the folder complete.

Each case is one deck (``protocol.case_deck``) writing into its output folder
(``protocol.case_output``). In-process runs go in chunks: after each the runner reads the
protocol's watched variables and calls its reporters: a NaN watch that stops a blown-up run
with its cause and fix, a progress line, and the protocol's own (crop drift, checkpoint
pruning). ``nprocs`` > 1 runs the same deck as ``mpirun -np N lmp -in`` in its own process
group, which inherits the folder's lock and ends with this process. A resumable protocol
(assemblies) continues an unfinished case from its newest readable checkpoint with its resume
deck (:mod:`clayflow.protocols.assembly.checkpoints`); other cases start afresh. Whatever
happens, what LAMMPS wrote stays in ``raw/`` and the status says how the run ended.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from clayflow import engine
from clayflow.engine.failures import with_fix
from clayflow.engine.inprocess import CHUNK_STEPS
from clayflow.errors import ParameterError, SimulationError
from clayflow.protocols.assembly.checkpoints import (DUMP_FILE, checkpoints, consolidate_dump,
                                                     prune_checkpoints, repair_dump,
                                                     unreadable_checkpoint)
from clayflow.protocols.base import Protocol
from clayflow.protocols.registry import lookup
from clayflow.store import RunFolder

#: a progress line every this many chunks
PROGRESS_EVERY_CHUNKS = 5
#: how a case's end is said in the progress lines (run, or kept from an earlier run)
CASE_DONE, CASE_KEPT = "done", "already complete, kept"


def is_case_end(line: str) -> bool:
    """Whether a progress line of :func:`run` says that a case ended (ran or was kept).

    >>> is_case_end("[2/12] rot_015.0: done (0.6 s)"), is_case_end("rot_015.0: step 10/20")
    (True, False)
    """
    return f": {CASE_DONE} (" in line or line.endswith(f": {CASE_KEPT}")


@dataclass
class RunResult:
    """What :func:`run` returns: the folder, the pre-run checks, the results object."""

    folder: RunFolder
    checks: dict
    analysis: object = None


def open_run_folder(protocol: Protocol, run_dir, overwrite: bool = False) -> RunFolder:
    """The run folder of a protocol (locked): its statepoint holds every input, the versions
    and what this machine resolved (the tangential backend)."""
    return RunFolder.open(run_dir, inputs={"protocol": protocol.kind, **protocol.to_dict()},
                          overwrite=overwrite, resolved=protocol.resolved())


def write_deck_only(protocol: Protocol, run_dir, overwrite: bool = False) -> RunFolder:
    """Check the protocol and write its run folder with the standalone deck, running nothing."""
    protocol.check()
    with open_run_folder(protocol, run_dir, overwrite) as folder:
        protocol.write_deck(folder.deck)
    return folder


def run(protocol: Protocol, run_dir, overwrite: bool = False, progress=None,
        chunk_steps: int = CHUNK_STEPS, nprocs: int = 1, analyse: bool = True,
        figures: bool = True) -> RunResult:
    """Check, open the folder, write the deck (once), run the cases, analyse, present.

    ``progress`` takes one line of text (default: stderr). ``nprocs`` > 1 runs each case under
    ``mpirun -np nprocs lmp``. ``analyse=False`` leaves the raw outputs only;
    ``figures=False`` presents without figures (what calibration iterates need).
    """
    say = progress or (lambda text: print(text, file=sys.stderr, flush=True))
    if not (isinstance(nprocs, int) and nprocs >= 1):
        raise ParameterError("nprocs", nprocs, "an integer >= 1 (MPI ranks)")
    if not (isinstance(chunk_steps, int) and chunk_steps >= 1):
        raise ParameterError("chunk_steps", chunk_steps, "an integer >= 1")
    kind = lookup(protocol.kind)
    checks = protocol.check()
    with open_run_folder(protocol, run_dir, overwrite) as folder:
        if overwrite:
            _empty(folder.raw)
        if overwrite or not (folder.deck / f"in.{protocol.kind}.lmp").exists():
            protocol.write_deck(folder.deck)
        done, message = _run_cases(folder, protocol, say, chunk_steps, nprocs, overwrite)
        result = RunResult(folder=folder, checks=checks)
        if analyse:
            result.analysis = kind.analysis(folder.path).run()
            kind.present(result.analysis, folder, figures=figures)
        folder.set_status("complete", done, message)
    return result


def _run_cases(folder: RunFolder, protocol: Protocol, say, chunk_steps: int, nprocs: int,
               overwrite: bool) -> tuple[list[str], str]:
    """Run each case not yet complete; return the completed tags and the status message."""
    tags = protocol.case_tags()
    status = folder.status
    done = [] if overwrite else list(status.get("completed", []))
    message = "" if overwrite else status.get("message", "")
    folder.set_status("running", done, message)
    try:
        for index, tag in enumerate(tags, start=1):
            label = f"[{index}/{len(tags)}] {tag}" if len(tags) > 1 else tag
            if tag in done or protocol.case_finished(protocol.case_output(folder.raw, tag)):
                say(f"{label}: {CASE_KEPT}")
                if tag not in done:  # LAMMPS finished it; the status had not said so yet
                    done.append(tag)
                continue
            message = _run_case(folder, protocol, tag, label, say, chunk_steps, nprocs, done)
            done.append(tag)
            folder.set_status("running", done, message)
    except KeyboardInterrupt:
        folder.set_status("interrupted", done, "interrupted by the user; rerun the same command "
                          "to resume" + (" from the newest checkpoint" if protocol.resumable else ""))
        raise
    except SimulationError as exc:
        # the run folder, whichever engine raised (mpirun names the folder it ran in, deck/),
        # and the protocol's fix where it knows why (spheres inside their table, through a wall)
        better = with_fix(exc, protocol.failure_fix(exc.cause) or exc.fix, folder.path)
        folder.set_status("failed", done, str(better))
        raise better from None
    return done, message


def _run_case(folder: RunFolder, protocol: Protocol, tag: str, label: str, say,
              chunk_steps: int, nprocs: int, done: list[str]) -> str:
    """Run (or resume) one case; return its status message."""
    out = protocol.case_output(folder.raw, tag)
    out.mkdir(parents=True, exist_ok=True)
    resume = protocol.resume_deck(folder.deck, tag) if protocol.resumable else None
    found = checkpoints(out) if resume is not None and resume.exists() else []
    while True:
        variables = {"deck": folder.deck.resolve(), "out": folder.raw.resolve()}
        if found:
            repair_dump(out / DUMP_FILE)
            step, ckpt = found[-1]
            deck, log = resume, out / f"log.resume-{step}.lammps"
            variables["ckpt"] = ckpt.resolve()
            message, timing = f"resumed from {ckpt.name}", f"resume-{step}"
            say(f"{label}: resuming from {ckpt.name} (step {step})")
        else:
            _empty(out)  # an unfinished earlier attempt at this case
            deck, log = protocol.case_deck(folder.deck, tag), out / "log.lammps"
            message, timing = "", tag
        folder.set_status("running", done, message)
        try:
            wall = _execute(folder, protocol, tag, label, deck, variables, log, say, chunk_steps,
                            nprocs, found[-1][0] if found else 0)
        except SimulationError as exc:
            if found and unreadable_checkpoint(log, exc.lammps_message + str(exc)):
                broken = found.pop()[1]
                broken.replace(broken.with_name(broken.name + ".broken"))
                say(f"{label}: {broken.name} is unreadable (cut short?), set aside")
                continue
            raise
        folder.record_case_time(timing, wall)
        if found:
            consolidate_dump(out / DUMP_FILE)
        if protocol.resumable:
            prune_checkpoints(out, keep=1)
        return message


def _execute(folder: RunFolder, protocol: Protocol, tag: str, label: str, deck: Path,
             variables: dict, log: Path, say, chunk_steps: int, nprocs: int,
             first_step: int) -> float:
    """Run one deck from ``first_step``, in-process in chunks or under mpirun; return its wall
    time (s)."""
    started = time.perf_counter()
    if nprocs > 1:
        say(f"{label}: mpirun -np {nprocs} lmp -in {deck.name}")
        engine.run_lmp(deck.resolve(), cwd=folder.deck.resolve(), nprocs=nprocs,
                       variables=variables, log_file=log.resolve(),
                       keep_fds=(folder.lock_fd,) if folder.lock_fd is not None else ())
    else:
        reporters = [NanWatch(label, *protocol.blowup(), folder.path),
                     ProgressLine(label, say, protocol.describe, first_step,
                                  PROGRESS_EVERY_CHUNKS * chunk_steps, started),
                     *protocol.reporters(tag, folder.path)]

        def on_chunk(p):
            for reporter in reporters:
                reporter.report(p.step, p.total_steps, p.watched)

        engine.run_deck(deck, variables=variables, log_file=log, chunk_steps=chunk_steps,
                        watch=protocol.watch, on_chunk=on_chunk, run_dir=folder.path)
    wall = time.perf_counter() - started
    say(f"{label}: {CASE_DONE} ({wall:.1f} s)")
    return wall


@dataclass
class NanWatch:
    """Stops a run whose watched values became NaN, with the likely cause and the fix."""

    label: str
    what: str
    fix: str
    run_dir: Path

    def report(self, step: int, total_steps: int, watched: dict) -> None:
        if not all(math.isfinite(v) for v in watched.values()):
            raise SimulationError(f"{self.label}: {self.what} became NaN at step {step} of this "
                                  "run (it blew up)", run_dir=self.run_dir, fix=self.fix)


@dataclass
class ProgressLine:
    """One progress line every ``every`` steps and at the end (steps counted from the run's
    first step, so a resumed run reads on from its checkpoint)."""

    label: str
    say: object
    describe: object
    first_step: int
    every: int
    started: float

    def report(self, step: int, total_steps: int, watched: dict) -> None:
        if step == total_steps or step % self.every == 0:
            self.say(f"{self.label}: step {self.first_step + step}/{self.first_step + total_steps}"
                     f"  {self.describe(watched)}  ({time.perf_counter() - self.started:.1f} s)")


def _empty(folder: Path) -> None:
    """Remove the files an earlier attempt left in a case's output folder."""
    for path in Path(folder).glob("*"):
        if path.is_file():
            path.unlink()


def worker_process_init() -> None:
    """Initializer of worker processes that run protocols (the study's pool): each ends when
    the process that started it dies, instead of running on as an orphan that keeps writing
    its run folders."""
    engine.die_with_parent()


def _kind_of(folder: RunFolder):
    """The registered kind of a run folder: its statepoint says which."""
    return lookup(folder.statepoint["inputs"].get("protocol", "approach"))


def read_results(run_dir):
    """The results object of a run folder, recomputed from its raw outputs; writes nothing
    (for a run already presented, e.g. a calibration's best iterate)."""
    folder = RunFolder(run_dir)
    return _kind_of(folder).analysis(folder.path).run()


def analyse(run_dir, figures: bool = True):
    """Recompute a run folder's results from its raw outputs and present them again (curves,
    summary, figures, report); returns the results object. Any kind: the statepoint says which."""
    folder = RunFolder(run_dir)
    analysis = read_results(run_dir)
    _kind_of(folder).present(analysis, folder, figures=figures)
    return analysis
