"""Approach runs: from raw outputs to curves.csv, summary.json, figures and report.md.

The dump of each rotation holds the small platelet's spheres plus one anchor sphere of the
fixed platelet; :class:`~clayflow.analysis.dump.PlateletCurve` gives the curve per frame and
LAMMPS's own reduction (``forces.dat``, force on the fixed platelet) is the cross-check.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import AnalysisError
from ..runfolder import RunFolder, rotation_tag, write_csv, write_json
from .forces import read_forces_dat
from .metrics import curve_metrics, outliers, spread_metrics

CURVE_COLUMNS = ["rotation_deg", "step", "time_us", "separation_um", "normal_force_nN",
                 "drift_y_um", "drift_z_um", "twist_deg", "tilt_rad"]


@dataclass
class ApproachAnalysis:
    """Curves and metrics of an approach run, recomputed from its raw outputs."""

    run_dir: Path
    curves: dict = field(default_factory=dict)  # tag -> list of rows
    per_rotation: dict = field(default_factory=dict)  # tag -> metrics
    across: dict = field(default_factory=dict)
    cross_check: dict = field(default_factory=dict)  # tag -> max |dump - LAMMPS| / max |F|
    figures: list = field(default_factory=list)

    def summary(self) -> dict:
        return {"per_rotation": self.per_rotation, "across_rotations": self.across,
                "dump_vs_lammps_reduction": self.cross_check,
                "figures": [str(p.relative_to(self.run_dir)) for p in self.figures]}


def analyse_approach(run_dir, figures: bool = True) -> ApproachAnalysis:
    """Recompute curves.csv, summary.json, figures and report.md from ``raw/``.

    Rotations without raw outputs (a run that failed before them) are skipped and listed.
    """
    folder = RunFolder(run_dir)
    inputs = folder.statepoint["inputs"]
    thickness = float(inputs["big"]["thickness_um"])
    result = ApproachAnalysis(run_dir=folder.path)
    rows_all, missing = [], []
    for angle in inputs["rotations_deg"]:
        tag = rotation_tag(float(angle))
        dump = folder.raw / tag / "dump.lammpstrj.gz"
        forces_file = folder.raw / tag / "forces.dat"
        if not (dump.exists() and forces_file.exists()):
            missing.append(tag)
            continue
        lammps_side = read_forces_dat(forces_file)
        applied = None
        if inputs["control"] == "load":
            applied = lambda step, s=lammps_side: np.interp(step, s["step"], s["applied_force_nN"])  # noqa: E731
        from .dump import open_dump, platelet_curve

        try:
            curve = platelet_curve(open_dump(dump, float(inputs["timestep_us"])), thickness, applied)
        except (OSError, ValueError, EOFError) as exc:
            raise AnalysisError(f"cannot read dump {dump}: {exc}") from exc
        rows = [{"rotation_deg": float(angle), **row} for row in curve.results.rows]
        result.curves[tag] = rows
        rows_all += rows
        result.per_rotation[tag] = curve_metrics([r["separation_um"] for r in rows],
                                                 [r["normal_force_nN"] for r in rows])
        result.cross_check[tag] = _cross_check(rows, lammps_side)
    if not result.curves:
        raise AnalysisError(f"{folder.path} has no raw outputs to analyse (raw/ is empty)")
    result.across = spread_metrics(list(result.per_rotation.values()))
    result.across["missing_rotations"] = missing
    completed = set(folder.status.get("completed", []))
    result.across["incomplete_rotations"] = [t for t in result.curves if t not in completed]
    result.across["outlier_rotations"] = outliers(result.per_rotation)
    write_csv(folder.path / "curves.csv", CURVE_COLUMNS, rows_all)
    if figures:
        from ..plots import approach_figure
        from ..report import write_approach_report

        result.figures = [approach_figure({folder.path.name: result.curves},
                                          folder.figures / "approach.png")]
        write_json(folder.path / "summary.json", result.summary())
        write_approach_report(folder.path, inputs, {folder.path.name: result})
    else:
        write_json(folder.path / "summary.json", result.summary())
    return result


def _cross_check(rows: list[dict], lammps_side: dict) -> float:
    """Max |F_dump - F_LAMMPS| over shared steps, relative to max |F| (0 if no shared step)."""
    steps = {int(s): i for i, s in enumerate(lammps_side["step"])}
    diffs, scale = [], 1e-300
    for row in rows:
        i = steps.get(row["step"])
        if i is not None:
            diffs.append(abs(row["normal_force_nN"] - lammps_side["normal_force_nN"][i]))
            scale = max(scale, abs(lammps_side["normal_force_nN"][i]))
    return float(max(diffs) / scale) if diffs else 0.0
