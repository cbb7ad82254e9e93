"""Running a protocol's cases (rotations, loads) one by one into a run folder.

Shared by every protocol: each case is one standalone deck ``deck/<tag>.lmp`` whose outputs
go to ``raw/<tag>/``. Cases already complete are kept (resume); a case is started afresh
otherwise; the status records progress, interruption and failure with its message.
"""

from __future__ import annotations

import math
import time

from ..errors import SimulationError
from ..runfolder import RunFolder


def run_cases(folder: RunFolder, tags: list[str], say, chunk_steps: int = 2000,
              overwrite: bool = False) -> list[str]:
    """Run ``deck/<tag>.lmp`` for each tag not yet complete; return the completed tags.

    Every deck defines equal-style variables ``sep`` (um) and ``fn`` (nN): they are watched
    between chunks, reported, and a NaN stops the run with a clear error.
    """
    from .. import engine  # the only route to LAMMPS

    done = [] if overwrite else list(folder.status.get("completed", []))
    folder.set_status("running", done)
    try:
        for index, tag in enumerate(tags, start=1):
            label = f"[{index}/{len(tags)}] {tag}"
            if tag in done:
                say(f"{label}: already complete, kept")
                continue
            _run_case(engine, folder, tag, label, say, chunk_steps)
            done.append(tag)
            folder.set_status("running", done)
    except KeyboardInterrupt:
        folder.set_status("interrupted", done, "interrupted by the user; rerun to resume")
        raise
    except SimulationError as exc:
        folder.set_status("failed", done, str(exc))
        raise
    return done


def _run_case(engine, folder: RunFolder, tag: str, label: str, say, chunk_steps: int) -> None:
    raw = folder.raw / tag
    raw.mkdir(parents=True, exist_ok=True)
    for stale in raw.glob("*"):
        stale.unlink()  # an unfinished earlier attempt at this case
    started = time.perf_counter()

    def on_chunk(p):
        sep, fn = p.watched["sep"], p.watched["fn"]
        if not (math.isfinite(sep) and math.isfinite(fn)):
            raise SimulationError(f"{tag}: the platelet force became NaN at step {p.step}",
                                  run_dir=folder.path, fix="reduce timestep_us or raise damping")
        if p.step == p.total_steps or p.step % (5 * chunk_steps) == 0:
            say(f"{label}: step {p.step}/{p.total_steps}  h = {sep:.5f} um  "
                f"F = {fn:.4g} nN  ({time.perf_counter() - started:.1f} s)")

    engine.run_deck(folder.deck / f"{tag}.lmp",
                    variables={"deck": folder.deck.resolve(), "out": folder.raw.resolve()},
                    log_file=raw / "log.lammps", chunk_steps=chunk_steps,
                    watch=("sep", "fn"), on_chunk=on_chunk, run_dir=folder.path)
