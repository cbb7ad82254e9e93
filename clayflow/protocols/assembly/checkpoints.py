"""Checkpoints and snapshots of a resumable (assembly) run, as the runner resumes it.

- checkpoints ``raw/ckpt.<step>.restart`` are written on odd steps; while a run goes all but
  the two newest are pruned (the newest may be cut short by a kill), after it all but one;
- a resumed run starts from the newest checkpoint LAMMPS can read: one cut short is set aside
  as ``*.broken`` and the one before it is used;
- the snapshot file a kill left with a cut gzip stream is cut back to its last whole frame
  before the resumed run appends to it, and afterwards rewritten as one gzip stream with one
  frame per step, the last written (OVITO reads only the first stream of a file that LAMMPS
  appended to).
"""

from __future__ import annotations

import gzip
import re
import zlib
from dataclasses import dataclass
from pathlib import Path

from clayflow.store import open_atomic, write_gzip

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


@dataclass
class CheckpointPruner:
    """Reporter: after each chunk, all but the newest checkpoints are deleted."""

    raw: Path

    def report(self, step: int, total_steps: int, watched: dict) -> None:
        prune_checkpoints(self.raw)


class _Frames:
    """The whole frames of a gzipped LAMMPS text dump, streamed: iterating yields (step, frame
    bytes); afterwards ``intact`` says whether the file read to its end with nothing left over
    (a kill leaves a gzip member cut short, or a frame cut in the middle)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.intact = True

    def __iter__(self):
        try:
            with gzip.open(self.path, "rb") as handle:
                while True:
                    head = [handle.readline() for _ in range(4)]
                    if not head[0]:
                        return
                    if head[0] != b"ITEM: TIMESTEP\n" or not head[3].strip().isdigit():
                        self.intact = False
                        return
                    rest = [handle.readline() for _ in range(5 + int(head[3]))]
                    if not rest[-1].endswith(b"\n"):
                        self.intact = False
                        return
                    yield int(head[1]), b"".join(head + rest)
        except (EOFError, OSError, zlib.error):
            self.intact = False


def repair_dump(path: Path) -> int:
    """Cut a gzipped LAMMPS text dump back to its whole frames (a kill leaves the last gzip
    member unfinished, and anything appended after it unreadable); returns the frames kept.
    A dump that reads to its end is left as it is. Streams: a frame at a time in memory."""
    path = Path(path)
    if not path.exists():
        return 0
    frames = _Frames(path)
    count = sum(1 for _ in frames)
    if frames.intact:
        return count
    with open_atomic(path, "wb") as raw, gzip.open(raw, "wb") as out:
        for kept, (_, frame) in enumerate(_Frames(path)):
            if kept == count:
                break
            out.write(frame)
    return count


def consolidate_dump(path: Path) -> int:
    """Rewrite a gzipped dump that runs appended to as one gzip stream, one frame per step (the
    last written wins, steps ascending); returns the frames kept. OVITO 3.17 reads only the
    first stream of a multi-stream file; Python's gzip and MDAnalysis read them all. Streams:
    a first pass finds the last frame of each step, a second writes them."""
    path = Path(path)
    if not path.exists():
        return 0
    last = {step: index for index, (step, _) in enumerate(_Frames(path))}
    in_file_order = sorted(last, key=last.get)
    if in_file_order != sorted(last):  # not one ascending run: sort in memory
        frames = {step: frame for step, frame in _Frames(path)}
        write_gzip(path, b"".join(frames[step] for step in sorted(frames)))
        return len(frames)
    wanted = set(last.values())
    with open_atomic(path, "wb") as raw, gzip.open(raw, "wb") as out:
        for index, (_, frame) in enumerate(_Frames(path)):
            if index in wanted:
                out.write(frame)
    return len(wanted)


def read_tail(path: Path, n_bytes: int = 200) -> str:
    """The last ``n_bytes`` of a text file (a log's closing lines), without reading it all."""
    with open(path, "rb") as handle:
        handle.seek(0, 2)
        handle.seek(max(handle.tell() - n_bytes, 0))
        return handle.read().decode(errors="replace")


def unreadable_checkpoint(log: Path, message: str) -> bool:
    """Did a resume fail while reading its checkpoint (before any run set up)?"""
    try:
        with open(log) as handle:
            started = any(line.split()[:1] == ["Step"] for line in handle)
    except OSError:
        started = False
    return not started and "restart" in message.lower()
