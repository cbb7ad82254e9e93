"""The run index: what the run folders under a runs folder hold, read without locking them.

Each entry names the folder, its kind (a protocol's ``inputs["protocol"]`` or a campaign's
``inputs["campaign"]``), its state (a folder whose status says running but whose lock nobody
holds was left by a process that died: ``stale``), the pid holding its lock, the LAMMPS time its
cases took (s), when it was made, its inputs and its summary. ``diff_inputs`` compares two
folders' inputs key by key.
"""

from __future__ import annotations

import fcntl
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from clayflow.errors import RunFolderError
from clayflow.store.runfolder import RunFolder


@dataclass
class RunEntry:
    """One run folder of the index (see the module docstring)."""

    name: str
    path: Path
    kind: str
    state: str
    pid: int | None
    lammps_s: float | None  # None: no case ran in this folder itself (a campaign)
    made: str  # local time the statepoint was written, YYYY-MM-DD HH:MM
    inputs: dict = field(repr=False)
    summary: dict = field(repr=False)


def lock_holder(path) -> int | None:
    """The pid holding a run folder's lock, or None when nobody does (the lock is only tried,
    never kept)."""
    lock = Path(path) / ".lock"
    if not lock.exists():
        return None
    with lock.open("a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            text = handle.read().strip()
            return int(text) if text.isdigit() else -1
        fcntl.flock(handle, fcntl.LOCK_UN)
    return None


def read_entry(path, root) -> RunEntry:
    """The index entry of one run folder (RunFolderError if it is not one)."""
    folder = RunFolder(path)
    statepoint = folder.statepoint
    inputs = statepoint["inputs"]
    status = folder.status
    pid = lock_holder(folder.path)
    state = status.get("state", "created")
    if state == "running" and pid is None:
        state = "stale"
    summary = {}
    for name in ("summary.json", "calibration.json"):  # runs and studies; calibrations
        try:
            summary = json.loads((folder.path / name).read_text())
            break
        except (OSError, ValueError):
            continue
    made = time.strftime("%Y-%m-%d %H:%M",
                         time.localtime((folder.path / "statepoint.json").stat().st_mtime))
    return RunEntry(name=str(folder.path.relative_to(root)), path=folder.path,
                    kind=str(inputs.get("protocol") or inputs.get("campaign") or "?"),
                    state=state, pid=pid,
                    lammps_s=(float(sum(status["case_wall_s"].values()))
                              if status.get("case_wall_s") else None), made=made,
                    inputs=inputs, summary=summary if isinstance(summary, dict) else {})


def list_runs(runs_dir, depth: int = 1) -> list[RunEntry]:
    """The run folders under ``runs_dir`` down to ``depth`` levels (1: its own children), by
    name; folders that are not run folders are skipped."""
    root = Path(runs_dir)
    found = []

    def visit(folder: Path, level: int) -> None:
        for child in sorted(p for p in folder.iterdir() if p.is_dir()):
            if (child / "statepoint.json").is_file():
                try:
                    found.append(read_entry(child, root))
                except RunFolderError:
                    pass  # damaged or edited: RunFolder says so when it is opened
            if level < depth and child.name not in ("raw", "deck", "figures"):
                visit(child, level + 1)

    if root.is_dir():
        visit(root, 1)
    return found


def flatten(data, prefix: str = "") -> dict:
    """Nested dicts as ``{"a.b.c": value}`` (lists kept whole).

    >>> flatten({"big": {"seed": 1}, "loads_nN": [0.0, 1.0]})
    {'big.seed': 1, 'loads_nN': [0.0, 1.0]}
    """
    out = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict) and value:
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def diff_inputs(a: RunEntry, b: RunEntry) -> list[tuple[str, object, object]]:
    """(key, value in a, value in b) for every input that differs; a missing key is None."""
    fa, fb = flatten(a.inputs), flatten(b.inputs)
    return [(key, fa.get(key), fb.get(key)) for key in sorted(set(fa) | set(fb))
            if fa.get(key) != fb.get(key)]
