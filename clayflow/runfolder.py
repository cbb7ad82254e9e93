"""Run folders ``runs/<name>/``: an immutable statepoint, a status, atomic writes.

Layout: ``statepoint.json`` (every input, seeds, versions; written once), ``status.json``
(state and what is done), ``deck/`` (standalone LAMMPS deck), ``raw/`` (what LAMMPS wrote),
``curves.csv``, ``summary.json``, ``figures/``, ``report.md``. The id is the SHA-256 of the
sorted statepoint inputs, so re-running the same inputs in the same folder is detected and
resumes; other inputs in an existing folder are refused rather than mixed.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
from pathlib import Path

from .errors import RunFolderError

STATES = ("running", "interrupted", "failed", "complete")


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
    """One run's folder. ``open`` creates it or resumes it for the same inputs."""

    def __init__(self, path):
        self.path = Path(path)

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
        sp_file = folder.path / "statepoint.json"
        sp_id = statepoint_id(inputs)
        if sp_file.exists() and not overwrite:
            existing = json.loads(sp_file.read_text())
            if existing.get("id") != sp_id:
                raise RunFolderError(f"{folder.path} holds a run with other inputs "
                                     f"(id {existing.get('id', '?')[:12]}): choose another name "
                                     "or pass --overwrite")
        else:
            if overwrite:
                for name in ("status.json", "summary.json", "curves.csv", "report.md"):
                    (folder.path / name).unlink(missing_ok=True)
            write_json(sp_file, {"id": sp_id, "inputs": inputs, "versions": versions})
        for sub in (folder.deck, folder.raw, folder.figures):
            sub.mkdir(exist_ok=True)
        return folder

    @property
    def statepoint(self) -> dict:
        try:
            return json.loads((self.path / "statepoint.json").read_text())
        except (OSError, ValueError) as exc:
            raise RunFolderError(f"{self.path} has no readable statepoint.json: "
                                 "it is not a clayflow run folder") from exc

    @property
    def status(self) -> dict:
        path = self.path / "status.json"
        if not path.exists():
            return {"state": "running", "completed": []}
        return json.loads(path.read_text())

    def set_status(self, state: str, completed: list[str], message: str = "") -> None:
        assert state in STATES
        write_json(self.path / "status.json",
                   {"state": state, "completed": list(completed), "message": message})
