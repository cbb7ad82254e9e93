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

from clayflow.store import write_gzip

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
    write_gzip(path, b"\n".join(lines[:frames * per_frame]) + (b"\n" if frames else b""))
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
    write_gzip(path, b"".join(b"ITEM: TIMESTEP\n" + frames[step] for step in sorted(frames)))
    return len(frames)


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
