"""The one atomic writer: every file clayflow writes appears whole or not at all.

Each function writes to ``<name>.tmp`` beside the target (same file system), then renames it
over the target, so a reader, a crash or a kill never sees half a file. Folders above the
target are created.
"""

from __future__ import annotations

import contextlib
import csv
import gzip
import json
import os
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; on success it replaces ``path``, on failure it
    is removed (the old ``path``, if any, is left as it was)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text(path, text: str) -> Path:
    """Write text atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_lines(path, lines) -> Path:
    """Write lines (joined by newlines, with a final newline) atomically."""
    return write_text(path, "\n".join(lines) + "\n")


def write_json(path, data) -> Path:
    """Write JSON atomically (sorted keys, indented)."""
    return write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def write_csv(path, columns: list[str], rows: list[dict]) -> Path:
    """Write a CSV atomically, columns in the given order, floats with 10 significant digits."""
    with atomic_path(path) as tmp, tmp.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in row.items()})
    return Path(path)


def write_gzip(path, data: bytes) -> Path:
    """Write bytes as one gzip stream atomically."""
    with atomic_path(path) as tmp, gzip.open(tmp, "wb") as handle:
        handle.write(data)
    return Path(path)


@contextlib.contextmanager
def open_atomic(path, mode: str = "w"):
    """An open file (text ``"w"`` or binary ``"wb"``) whose contents replace ``path`` when the
    block ends without an error."""
    with atomic_path(path) as tmp, open(tmp, mode) as handle:
        yield handle
