"""Two-sphere checks: each centre distance's record (``raw/r_<distance>/forces.dat``).

``TwoSphereAnalysis(run_dir).run()`` returns itself with ``records`` (tag -> columns as
arrays: tangential displacement and force, normal force, distance, out-of-plane force); the
comparison with the paper's law is the protocol's own (``TwoSphereCheck.compare``), since it
holds the laws.
"""

from __future__ import annotations

from pathlib import Path

from clayflow.analysis.forces import read_forces_dat
from clayflow.errors import AnalysisError
from clayflow.store.runfolder import RunFolder


class TwoSphereAnalysis:
    """The record of every distance of a two-sphere check (module docstring)."""

    def __init__(self, run_dir):
        self.run_dir = Path(run_dir)
        self.records: dict = {}

    def run(self) -> "TwoSphereAnalysis":
        folder = RunFolder(self.run_dir)
        for tag in folder.status.get("completed", []):
            self.records[tag] = read_forces_dat(folder.raw / tag / "forces.dat")
        if not self.records:
            raise AnalysisError(f"{folder.path} has no two-sphere records (raw/ is empty)")
        return self

    def summary(self) -> dict:
        return {"records": {tag: {k: v.tolist() for k, v in data.items()}
                            for tag, data in self.records.items()}}
