"""Run folders ``runs/<name>/``: an immutable statepoint, a status, a lock.

Layout: ``statepoint.json`` (every input, seeds, versions; written once), ``status.json``
(state and what is done), ``deck/`` (standalone LAMMPS deck), ``raw/`` (what LAMMPS wrote),
``curves.csv``, ``summary.json``, ``figures/``, ``report.md``. The id is the SHA-256 of the
sorted statepoint inputs, re-computed whenever the statepoint is read (an edited statepoint is
refused), so re-running the same inputs in the same folder is detected and resumes; other
inputs in an existing folder are refused rather than mixed. A process that opens a folder
holds an exclusive lock on it (``.lock``) until it closes it, and the processes it starts
(``lmp``, ``mpirun``) inherit the lock, so a second process on the same folder is refused
while any of them still writes it. Campaigns (calibrations, sweeps, the study) open their
folders the same way.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import re
from pathlib import Path

from clayflow.errors import ParameterError, RunFolderError
from clayflow.store.atomic import write_json
from clayflow.store.provenance import software_versions

#: created: opened (deck written) but not run; then running, interrupted, failed or complete
STATES = ("created", "running", "interrupted", "failed", "complete")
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


def rotation_tag(rotation_deg: float) -> str:
    """Sub-folder and deck name of one rotation, e.g. 'rot_015.0'."""
    return f"rot_{rotation_deg:05.1f}"


def load_tag(load_nN: float) -> str:
    """Sub-folder and deck name of one normal load, e.g. 'load_+010.000'."""
    return f"load_{load_nN:+08.3f}"


def statepoint_id(inputs: dict) -> str:
    """SHA-256 of the inputs as sorted JSON (versions excluded: they do not define a run).

    >>> statepoint_id({"b": 1, "a": 2}) == statepoint_id({"a": 2, "b": 1})
    True
    """
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def _choices(resolved: dict) -> dict:
    """What was chosen, without the reasons (whose wording may name this machine)."""
    return {k: (_choices(v) if isinstance(v, dict) else v) for k, v in resolved.items()
            if k != "reason"}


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

    @property
    def lock_fd(self) -> int | None:
        """File descriptor of the held lock: child processes given it keep the folder locked
        until they end (None when this object holds no lock)."""
        return None if self._lock is None else self._lock.fileno()

    def _acquire(self) -> None:
        handle = (self.path / ".lock").open("a+")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            owner = handle.read().strip() or "?"
            handle.close()
            raise RunFolderError(f"run folder {self.path} is in use by another process (pid "
                                 f"{owner}, or a LAMMPS process it started): wait for it to "
                                 "finish, or choose another name") from None
        handle.truncate(0)
        handle.write(str(os.getpid()))
        handle.flush()
        self._lock = handle

    deck = property(lambda self: self.path / "deck")
    raw = property(lambda self: self.path / "raw")
    figures = property(lambda self: self.path / "figures")

    @classmethod
    def open(cls, path, inputs: dict, versions: dict | None = None, overwrite: bool = False,
             resolved: dict | None = None, subfolders: bool = True) -> "RunFolder":
        """Create (or reopen for the same inputs) and lock the folder; ``versions`` default to
        :func:`~clayflow.store.provenance.software_versions`. ``resolved`` is what this
        machine chose from the inputs (the tangential backend): recorded beside them, not
        hashed, so the id is the same everywhere, but a folder is not resumed on a machine
        that resolves the same inputs differently. ``subfolders=False`` (campaigns, whose runs
        have folders of their own inside) makes no deck/, raw/, figures/."""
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
            folder._write_statepoint(inputs, software_versions() if versions is None else versions,
                                     overwrite, resolved or {})
        except BaseException:
            folder.close()
            raise
        for sub in (folder.deck, folder.raw, folder.figures) if subfolders else ():
            sub.mkdir(exist_ok=True)
        if not (folder.path / "status.json").exists():
            folder.set_status("created", [])
        return folder

    def _write_statepoint(self, inputs: dict, versions: dict, overwrite: bool,
                          resolved: dict) -> None:
        sp_file = self.path / "statepoint.json"
        sp_id = statepoint_id(inputs)
        if sp_file.exists() and not overwrite:
            existing = self.statepoint
            if existing["id"] != sp_id:
                raise RunFolderError(f"{self.path} holds a run with other inputs "
                                     f"(id {existing['id'][:12]}): choose another name or pass "
                                     "--overwrite")
            if _choices(existing.get("resolved", {})) != _choices(resolved):
                raise RunFolderError(f"{self.path} was run with {existing.get('resolved')}, this "
                                     f"machine resolves the same inputs to {resolved}: rerun it "
                                     "where it was made, choose another name, or --overwrite")
            return
        if overwrite:
            for name in ("status.json", "summary.json", "curves.csv", "report.md"):
                (self.path / name).unlink(missing_ok=True)
        write_json(sp_file, {"id": sp_id, "inputs": inputs, "versions": versions,
                             "resolved": resolved})

    @property
    def statepoint(self) -> dict:
        """The statepoint, its id checked against its inputs (RunFolderError if edited)."""
        try:
            data = json.loads((self.path / "statepoint.json").read_text())
            inputs, recorded = data["inputs"], data["id"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise RunFolderError(f"{self.path} has no readable statepoint.json ({exc}): it is "
                                 "not a clayflow run folder, or it was damaged (choose another "
                                 "name, or --overwrite)") from None
        if statepoint_id(inputs) != recorded:
            raise RunFolderError(f"{self.path}/statepoint.json was changed after the run was "
                                 f"made (its inputs no longer hash to id {str(recorded)[:12]}): "
                                 "restore it, or rerun with --overwrite")
        return data

    @property
    def status(self) -> dict:
        """``state``, ``completed`` cases, ``message``, ``case_wall_s``; a folder without a
        status file has never been opened by a run (state ``created``)."""
        path = self.path / "status.json"
        if not path.exists():
            return {"state": "created", "completed": [], "message": "", "case_wall_s": {}}
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise RunFolderError(f"{path} is unreadable ({exc}): delete it to rerun the "
                                 "cases not kept in raw/") from None

    def set_status(self, state: str, completed: list[str], message: str = "") -> None:
        if state not in STATES:
            raise ParameterError("run state", state, f"one of {', '.join(STATES)}")
        times = self.status.get("case_wall_s", {})
        write_json(self.path / "status.json", {"state": state, "completed": list(completed),
                                               "message": message, "case_wall_s": times})

    def record_case_time(self, tag: str, wall_s: float) -> None:
        """Keep a case's wall time (s, in-process LAMMPS run) in status.json."""
        status = self.status
        status.setdefault("case_wall_s", {})[tag] = wall_s
        write_json(self.path / "status.json", status)
