"""Approach runs: from raw outputs to curves, metrics and flags (a results object).

The curve of each case is LAMMPS's own record (``forces.dat``: separation, normal and in-plane
forces on the driven platelet from the reduction over the fixed one, drift, twist, torque, in
double precision). Where a case also dumped its driven platelet (dynamic runs), MDAnalysis
reads the dump (:class:`~clayflow.analysis.dump.PlateletCurve`) as an independent cross-check
of the force and the motion. Every case then goes through the failure detectors of
:mod:`clayflow.analysis.failures`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from clayflow.errors import AnalysisError
from clayflow.scenes.datafile import read_data_state
from clayflow.store.runfolder import RunFolder
from clayflow.analysis import failures
from clayflow.analysis.forces import read_forces_dat
from clayflow.laws.curves import curve_metrics, outliers, spread_metrics

CURVE_COLUMNS = ["rotation_deg", "offset_um", "method", "step", "time_us", "separation_um",
                 "normal_force_nN", "inplane_force_y_nN", "inplane_force_z_nN", "drift_y_um",
                 "drift_z_um", "twist_deg", "torque_x_nN_um", "applied_force_nN"]


class ApproachAnalysis:
    """Curves, metrics and flags of an approach run, recomputed from its raw outputs.

    ``ApproachAnalysis(run_dir).run()`` reads the statepoint and ``raw/`` and returns itself
    with ``curves`` (tag -> rows), ``rows`` (every case's rows, curves.csv), ``per_case``
    metrics, ``across`` cases (mean, spread, missing, incomplete and outlier cases),
    ``cross_check`` (MDAnalysis dump against LAMMPS's record) and ``flags``. It writes nothing.
    Cases without raw outputs (a run that failed before them) are skipped and listed.
    """

    columns = CURVE_COLUMNS

    def __init__(self, run_dir):
        self.run_dir = Path(run_dir)
        self.inputs: dict = {}
        self.curves: dict = {}
        self.rows: list = []
        self.per_case: dict = {}
        self.across: dict = {}
        self.cross_check: dict = {}
        self.flags: list = []
        self.scene: dict | None = None  # the first case's data file (read_data_state)

    def summary(self) -> dict:
        return {"per_case": self.per_case, "across_cases": self.across,
                "dump_vs_lammps_reduction": self.cross_check,
                "flags": [f.to_dict() for f in self.flags]}

    def run(self) -> "ApproachAnalysis":
        folder = RunFolder(self.run_dir)
        self.inputs = inputs = folder.statepoint["inputs"]
        plan = inputs["plan"]
        missing = []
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
            self.curves[tag] = rows
            self.rows += rows
            self.per_case[tag] = {**curve_metrics(data["separation_um"], data["normal_force_nN"]),
                                  "method": case["method"]}
            self.flags += _flags(tag, data, case, inputs["control"])
            dump = folder.raw / tag / "dump.lammpstrj.gz"
            if dump.exists():
                self.cross_check[tag] = cross_check(dump, data, plan["timestep_us"],
                                                    inputs["control"] == "load")
        if not self.curves:
            raise AnalysisError(f"{folder.path} has no raw outputs to analyse (raw/ is empty)")
        self.scene = _scene(folder.deck / "data" / f"{plan['cases'][0]['tag']}.data")
        self.across = spread_metrics(list(self.per_case.values()))
        self.across["missing_cases"] = missing
        completed = set(folder.status.get("completed", []))
        self.across["incomplete_cases"] = [t for t in self.curves if t not in completed]
        self.across["outlier_cases"] = outliers(self.per_case)
        return self


def _scene(data_file: Path) -> dict | None:
    """The scene LAMMPS read (positions, types, molecules), or None without its data file."""
    return read_data_state(data_file) if data_file.is_file() else None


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
    from clayflow.analysis.dump import open_dump, platelet_curve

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
