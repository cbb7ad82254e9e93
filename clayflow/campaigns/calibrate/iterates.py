"""What every calibration does with an iterate: run the trial protocol in a folder of its own
inside the calibration's folder, and record the calibration as it stands after each one.

The solvers differ (a refined inverse for normal laws, root finds for friction); the iterate
is the same: ``run`` (no figures; a finished iterate with the same inputs is kept unless
``overwrite``), then ``save`` (``calibration.json`` and the iterates' CSV, atomically, so a
calibration stopped at any point keeps what it measured).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from clayflow.protocols.runner import RunResult, run as run_protocol
from clayflow.store import write_csv, write_json


@dataclass
class Iterates:
    """The iterates of one calibration in ``out_dir`` (see the module docstring)."""

    out_dir: Path
    csv_name: str  # the iterates' table, e.g. "iterations.csv"
    columns: list[str]
    overwrite: bool = False
    say: object = None  # the trial runs' progress lines go here (default: nowhere)

    def run(self, protocol, name: str) -> RunResult:
        """Run one trial protocol into ``out_dir/name`` (without figures)."""
        return run_protocol(protocol, Path(self.out_dir) / name, overwrite=self.overwrite,
                            progress=self.say or (lambda line: None), figures=False)

    def save(self, calibration, rows: list[dict]) -> None:
        """Write the calibration (``to_dict()``) and the iterates' rows."""
        write_json(Path(self.out_dir) / "calibration.json", calibration.to_dict())
        write_csv(Path(self.out_dir) / self.csv_name, self.columns, rows)
