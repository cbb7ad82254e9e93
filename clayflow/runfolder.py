"""Run folders ``runs/<name>/``: an immutable statepoint, a status, atomic writes.

Layout: ``statepoint.json`` (every input, seeds, versions; written once), ``status.json``
(state and what is done), ``deck/`` (standalone LAMMPS deck), ``raw/`` (what LAMMPS wrote),
``curves.csv``, ``summary.json``, ``figures/``, ``report.md``. The id is the SHA-256 of the
sorted statepoint inputs, so re-running the same inputs in the same folder is detected and
resumes; other inputs in an existing folder are refused rather than mixed. A process that
opens a folder holds an exclusive lock on it (``.lock``) until it closes it, so a second
process on the same folder is refused instead of both writing it.
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import json
import os
import re
from pathlib import Path

from .errors import ParameterError, RunFolderError

STATES = ("running", "interrupted", "failed", "complete")
_RUN_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.+=-]*$")


def check_run_name(name: str) -> str:
    """A run name is one folder inside the runs folder: no path separators, no '..'.

    >>> check_run_name("jitter-0.8")
    'jitter-0.8'
    """
    if not (isinstance(name, str) and _RUN_NAME.match(name) and ".." not in name):
        raise ParameterError("--name", name, "a plain folder name: letters, digits and _ . + = -, "
                             "not starting with '.' or '-', without '/' or '..'")
    return name


def software_versions() -> dict:
    """Versions of clayflow and what it runs on (recorded in every statepoint)."""
    import importlib.metadata as md
    import sys

    from . import __version__

    out = {"clayflow": __version__, "python": sys.version.split()[0]}
    for package in ("lammps", "numpy", "MDAnalysis", "matplotlib"):
        try:
            out[package] = md.version(package)
        except md.PackageNotFoundError:
            out[package] = "not installed"
    return out


def rotation_tag(rotation_deg: float) -> str:
    """Sub-folder and deck name of one rotation, e.g. 'rot_015.0'."""
    return f"rot_{rotation_deg:05.1f}"


def load_tag(load_nN: float) -> str:
    """Sub-folder and deck name of one normal load, e.g. 'load_+010.000'."""
    return f"load_{load_nN:+08.3f}"


def statepoint_id(inputs: dict) -> str:
    """SHA-256 of the inputs as sorted JSON (versions excluded: they do not define a run)."""
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def write_json(path: Path, data) -> None:
    """Write JSON atomically (temporary file + rename)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, path)


def write_csv(path: Path, columns: list[str], rows: list[dict]) -> None:
    """Write a CSV atomically, columns in the given order."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in row.items()})
    os.replace(tmp, path)


class RunFolder:
    """One run's folder. ``open`` creates it or resumes it for the same inputs, and locks it.

    Use it as a context manager (or call ``close``) to release the lock; reading a folder
    (``RunFolder(path).statepoint``) needs no lock.
    """

    def __init__(self, path):
        self.path = Path(path)
        self._lock = None

    def __enter__(self) -> "RunFolder":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Release the folder's lock (the process exiting releases it too)."""
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def _acquire(self) -> None:
        handle = (self.path / ".lock").open("a+")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            owner = handle.read().strip() or "?"
            handle.close()
            raise RunFolderError(f"run folder {self.path} is in use by another process (pid "
                                 f"{owner}): wait for it to finish, or choose another name") from None
        handle.truncate(0)
        handle.write(str(os.getpid()))
        handle.flush()
        self._lock = handle

    deck = property(lambda self: self.path / "deck")
    raw = property(lambda self: self.path / "raw")
    figures = property(lambda self: self.path / "figures")

    @classmethod
    def open(cls, path, inputs: dict, versions: dict, overwrite: bool = False) -> "RunFolder":
        folder = cls(path)
        try:
            folder.path.mkdir(parents=True, exist_ok=True)
            probe = folder.path / ".write-test"
            probe.write_text("")
            probe.unlink()
        except OSError as exc:
            raise RunFolderError(f"run folder {folder.path} is not writable ({exc.strerror}): "
                                 "choose another --out/--name") from None
        folder._acquire()
        try:
            folder._write_statepoint(inputs, versions, overwrite)
        except BaseException:
            folder.close()
            raise
        for sub in (folder.deck, folder.raw, folder.figures):
            sub.mkdir(exist_ok=True)
        return folder

    def _write_statepoint(self, inputs: dict, versions: dict, overwrite: bool) -> None:
        sp_file = self.path / "statepoint.json"
        sp_id = statepoint_id(inputs)
        if sp_file.exists() and not overwrite:
            existing = self.statepoint
            if existing.get("id") != sp_id:
                raise RunFolderError(f"{self.path} holds a run with other inputs "
                                     f"(id {str(existing.get('id', '?'))[:12]}): choose another "
                                     "name or pass --overwrite")
            return
        if overwrite:
            for name in ("status.json", "summary.json", "curves.csv", "report.md"):
                (self.path / name).unlink(missing_ok=True)
        write_json(sp_file, {"id": sp_id, "inputs": inputs, "versions": versions})

    @property
    def statepoint(self) -> dict:
        try:
            return json.loads((self.path / "statepoint.json").read_text())
        except (OSError, ValueError) as exc:
            raise RunFolderError(f"{self.path} has no readable statepoint.json ({exc}): it is "
                                 "not a clayflow run folder, or it was damaged (choose another "
                                 "name, or --overwrite)") from None

    @property
    def status(self) -> dict:
        path = self.path / "status.json"
        if not path.exists():
            return {"state": "running", "completed": []}
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise RunFolderError(f"{path} is unreadable ({exc}): delete it to rerun the "
                                 "cases not kept in raw/") from None

    def set_status(self, state: str, completed: list[str], message: str = "") -> None:
        if state not in STATES:
            raise ValueError(f"run state {state!r} is not one of {STATES}")
        times = self.status.get("case_wall_s", {}) if (self.path / "status.json").exists() else {}
        write_json(self.path / "status.json", {"state": state, "completed": list(completed),
                                               "message": message, "case_wall_s": times})

    def record_case_time(self, tag: str, wall_s: float) -> None:
        """Keep a case's wall time (s, in-process LAMMPS run) in status.json."""
        status = self.status
        status.setdefault("case_wall_s", {})[tag] = wall_s
        write_json(self.path / "status.json", status)
