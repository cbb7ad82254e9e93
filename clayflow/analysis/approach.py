"""Approach runs: from raw outputs to curves.csv, summary.json, figures and report.md.

The curve of each case is LAMMPS's own record (``forces.dat``: separation, normal and in-plane
forces on the driven platelet from the reduction over the fixed one, drift, twist, torque, in
double precision). Where a case also dumped its driven platelet (dynamic runs), MDAnalysis
reads the dump (:class:`~clayflow.analysis.dump.PlateletCurve`) as an independent cross-check
of the force and the motion. Every case then goes through the failure detectors of
:mod:`clayflow.analysis.failures`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import AnalysisError
from ..runfolder import RunFolder, write_csv, write_json
from . import failures
from .forces import read_forces_dat
from .metrics import curve_metrics, outliers, spread_metrics

CURVE_COLUMNS = ["rotation_deg", "offset_um", "method", "step", "time_us", "separation_um",
                 "normal_force_nN", "inplane_force_y_nN", "inplane_force_z_nN", "drift_y_um",
                 "drift_z_um", "twist_deg", "torque_x_nN_um", "applied_force_nN"]


@dataclass
class ApproachAnalysis:
    """Curves, metrics and flags of an approach run, recomputed from its raw outputs."""

    run_dir: Path
    curves: dict = field(default_factory=dict)  # tag -> list of rows
    per_case: dict = field(default_factory=dict)  # tag -> metrics
    across: dict = field(default_factory=dict)
    cross_check: dict = field(default_factory=dict)  # tag -> dump vs LAMMPS
    flags: list = field(default_factory=list)
    figures: list = field(default_factory=list)

    def summary(self) -> dict:
        return {"per_case": self.per_case, "across_cases": self.across,
                "dump_vs_lammps_reduction": self.cross_check,
                "flags": [f.to_dict() for f in self.flags],
                "figures": [str(Path(p).relative_to(self.run_dir)) for p in self.figures]}


def analyse_approach(run_dir, figures: bool = True) -> ApproachAnalysis:
    """Recompute curves.csv, summary.json, figures and report.md from ``raw/``.

    Cases without raw outputs (a run that failed before them) are skipped and listed.
    """
    folder = RunFolder(run_dir)
    inputs = folder.statepoint["inputs"]
    plan = inputs["plan"]
    result = ApproachAnalysis(run_dir=folder.path)
    rows_all, missing = [], []
    for case in plan["cases"]:
        tag = case["tag"]
        forces_file = folder.raw / tag / "forces.dat"
        if not forces_file.exists():
            missing.append(tag)
            continue
        data = read_forces_dat(forces_file)
        rows = [{"rotation_deg": case["rotation_deg"], "offset_um": case["offset_um"],
                 "method": case["method"],
                 **{c: (int(data[c][i]) if c == "step" else float(data[c][i]))
                    for c in CURVE_COLUMNS[3:]}} for i in range(data["step"].size)]
        result.curves[tag] = rows
        rows_all += rows
        result.per_case[tag] = {**curve_metrics(data["separation_um"], data["normal_force_nN"]),
                                "method": case["method"]}
        result.flags += _flags(tag, data, case, inputs["control"])
        dump = folder.raw / tag / "dump.lammpstrj.gz"
        if dump.exists():
            result.cross_check[tag] = cross_check(dump, data, plan["timestep_us"],
                                                  inputs["control"] == "load")
    if not result.curves:
        raise AnalysisError(f"{folder.path} has no raw outputs to analyse (raw/ is empty)")
    result.across = spread_metrics(list(result.per_case.values()))
    result.across["missing_cases"] = missing
    completed = set(folder.status.get("completed", []))
    result.across["incomplete_cases"] = [t for t in result.curves if t not in completed]
    result.across["outlier_cases"] = outliers(result.per_case)
    write_csv(folder.path / "curves.csv", CURVE_COLUMNS, rows_all)
    if figures:
        from ..plots import approach_figure
        from ..report import write_approach_report

        result.figures = [approach_figure({folder.path.name: result.curves},
                                          folder.figures / "approach.png")]
        write_approach_report(folder.path, inputs, {folder.path.name: result})
    write_json(folder.path / "summary.json", result.summary())
    return result


def _flags(tag: str, data: dict, case: dict, control: str) -> list:
    found = [failures.interpenetration(tag, data)]
    if control == "load":
        found.append(failures.load_jump(tag, data))
    else:
        found.append(failures.inplane_imbalance(tag, data, tuple(case["free_force"]),
                                                case["free_twist"], case["radius_um"],
                                                case["method"], case["registry_sensitive"]))
    return [f for f in found if f is not None]


def cross_check(dump, lammps_side: dict, timestep_us: float, loaded: bool) -> dict:
    """The dump read by MDAnalysis against LAMMPS's record at the shared steps.

    ``force``: max |F_dump - F_LAMMPS| / max |F| (float32 in the dump); ``separation``: the
    largest change of (dump separation - LAMMPS separation) over the run, um (the two measure
    from different origins, so only changes count); ``twist_deg``: largest difference.
    """
    from .dump import open_dump, platelet_curve

    applied = None
    if loaded:
        applied = lambda step: np.interp(step, lammps_side["step"], lammps_side["applied_force_nN"])  # noqa: E731
    try:
        rows = platelet_curve(open_dump(dump, timestep_us), 0.0, applied).results.rows
    except (OSError, ValueError, EOFError) as exc:
        raise AnalysisError(f"cannot read dump {dump}: {exc}") from exc
    index = {int(s): i for i, s in enumerate(lammps_side["step"])}
    shared = [(row, index[row["step"]]) for row in rows if row["step"] in index]
    if not shared:
        return {"force": 0.0, "separation_um": 0.0, "twist_deg": 0.0, "frames": 0}
    scale = max(float(np.abs(lammps_side["normal_force_nN"]).max()), 1e-300)
    force = max(abs(r["normal_force_nN"] - lammps_side["normal_force_nN"][i]) for r, i in shared)
    gaps = [r["separation_um"] - lammps_side["separation_um"][i] for r, i in shared]
    twist = max(abs(r["twist_deg"] - lammps_side["twist_deg"][i]) for r, i in shared)
    return {"force": float(force / scale), "separation_um": float(np.ptp(gaps)),
            "twist_deg": float(twist), "frames": len(shared)}
