"""From a run's raw outputs to platelet-level curves and metrics (MDAnalysis + numpy).

The dump of each rotation holds the small platelet's spheres plus one anchor sphere of the
fixed platelet (MDAnalysis shifts dump coordinates so the box starts at 0; distances to the
anchor are unaffected). Per frame, :class:`PlateletCurve` gives the separation h (um), the
normal force on the small platelet (nN, positive repulsive), in-plane drift (um), twist about
the normal (deg) and tilt of its normal from x (rad). LAMMPS's own reduction
(``forces.dat``, force on the fixed platelet) is the cross-check.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import AnalysisError
from .runfolder import RunFolder, rotation_tag, write_csv, write_json

CURVE_COLUMNS = ["rotation_deg", "step", "time_us", "separation_um", "normal_force_nN",
                 "drift_y_um", "drift_z_um", "twist_deg", "tilt_rad"]
#: separations below -this count as interpenetration (dump positions are float32 in MDAnalysis)
INTERPENETRATION_TOLERANCE_UM = 1e-6
METRICS = ["zero_force_separation_um", "peak_attraction_nN", "peak_attraction_separation_um",
           "peak_repulsion_nN", "peak_repulsion_separation_um", "min_separation_um"]


def read_forces_dat(path) -> dict[str, np.ndarray]:
    """Columns of a ``forces.dat`` written by the deck's ``fix print`` (units in the names)."""
    path = Path(path)
    try:
        with path.open() as handle:
            header = handle.readline().lstrip("#").split()
        data = np.loadtxt(path, comments="#", ndmin=2)
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"cannot read {path}: {exc}") from exc
    if data.size == 0:
        raise AnalysisError(f"{path} holds no samples: the rotation did not start")
    return {name: data[:, i] for i, name in enumerate(header)}


def _analysis_base():
    from MDAnalysis.analysis.base import AnalysisBase

    return AnalysisBase


def open_dump(dump_file, timestep_us: float):
    """An MDAnalysis Universe over a clayflow dump (``dt`` given explicitly, in us)."""
    import MDAnalysis as mda

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # masses guessed: not used here
        return mda.Universe(str(dump_file), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                            additional_columns=["mol"], dt=timestep_us)


def platelet_curve(universe, thickness_um: float, applied_force_nN=None):
    """Run :class:`PlateletCurve` (built on MDAnalysis ``AnalysisBase``) over a dump."""

    class PlateletCurve(_analysis_base()):
        """Per-frame platelet quantities of the small platelet (molecule 2)."""

        def _prepare(self):
            mol = self._trajectory.ts.data["mol"]
            self.small = np.flatnonzero(mol == 2)
            self.anchor = np.flatnonzero(mol == 1)[0]
            ref = self._trajectory.ts.positions[self.small].astype(float)
            self.ref_yz = ref[:, 1:] - ref[:, 1:].mean(axis=0)
            self.ref_centre = ref.mean(axis=0)
            self.rows = []

        def _single_frame(self):
            ts = self._ts
            pos = ts.positions.astype(float)
            small = pos[self.small]
            centre = small.mean(axis=0)
            force = ts.forces[self.small].astype(float).sum(axis=0)
            step = int(ts.data["step"])
            load = 0.0 if applied_force_nN is None else float(applied_force_nN(step))
            yz = small[:, 1:] - centre[1:]
            twist = math.atan2(float(np.sum(self.ref_yz[:, 0] * yz[:, 1] - self.ref_yz[:, 1] * yz[:, 0])),
                               float(np.sum(self.ref_yz[:, 0] * yz[:, 0] + self.ref_yz[:, 1] * yz[:, 1])))
            normal = np.linalg.svd(small - centre, full_matrices=False)[2][-1]
            self.rows.append({
                "step": step, "time_us": float(ts.time),
                "separation_um": float(centre[0] - pos[self.anchor, 0] - thickness_um),
                # the dump's forces include the applied load (addforce): take it out
                "normal_force_nN": float(force[0] + load),
                "drift_y_um": float(centre[1] - self.ref_centre[1]),
                "drift_z_um": float(centre[2] - self.ref_centre[2]),
                "twist_deg": math.degrees(twist),
                "tilt_rad": float(math.acos(min(1.0, abs(normal[0])))),
            })

        def _conclude(self):
            self.results.rows = self.rows

    return PlateletCurve(universe.trajectory).run()


# ---------------------------------------------------------------- metrics

def curve_metrics(separation_um, force_nN) -> dict:
    """Metrics of one approach curve, samples in approach order (h decreasing).

    zero-force separation: the innermost h where the force turns from attractive (< 0) to
    repulsive (>= 0) as h falls, linearly interpolated (NaN if the curve never attracts);
    peak attraction: the most negative force; peak repulsion: the largest force outside the
    zero-force separation (the barrier); min separation: the smallest h reached.
    """
    h = np.asarray(separation_um, float)
    f = np.asarray(force_nN, float)
    zero = math.nan
    for i in range(len(f) - 1, 0, -1):
        if f[i - 1] < 0.0 <= f[i]:
            zero = float(h[i - 1] + (h[i] - h[i - 1]) * (0.0 - f[i - 1]) / (f[i] - f[i - 1]))
            break
    i_att = int(np.argmin(f))
    outside = h > (zero if math.isfinite(zero) else h[i_att])
    if outside.any():
        i_rep = int(np.flatnonzero(outside)[np.argmax(f[outside])])
        rep, rep_h = float(f[i_rep]), float(h[i_rep])
    else:
        rep, rep_h = math.nan, math.nan
    return {"zero_force_separation_um": zero,
            "peak_attraction_nN": float(f[i_att]) if f[i_att] < 0 else math.nan,
            "peak_attraction_separation_um": float(h[i_att]) if f[i_att] < 0 else math.nan,
            "peak_repulsion_nN": rep, "peak_repulsion_separation_um": rep_h,
            "min_separation_um": float(h.min()),
            "interpenetration": bool(h.min() < -INTERPENETRATION_TOLERANCE_UM)}


def spread_metrics(per_rotation: list[dict]) -> dict:
    """Across rotations: mean, std, spread (max - min) and CV = std/|mean| of each metric."""
    out = {}
    for name in METRICS:
        values = np.array([m[name] for m in per_rotation], float)
        finite = values[np.isfinite(values)]
        if finite.size == 0:
            out[name] = {"mean": None, "std": None, "spread": None, "cv": None, "n": 0}
            continue
        mean, std = float(finite.mean()), float(finite.std(ddof=1)) if finite.size > 1 else 0.0
        out[name] = {"mean": mean, "std": std, "spread": float(finite.max() - finite.min()),
                     "cv": std / abs(mean) if mean != 0 else None, "n": int(finite.size)}
    out["interpenetrating_rotations"] = int(sum(m["interpenetration"] for m in per_rotation))
    return out


def outliers(per_rotation: dict, metric: str = "zero_force_separation_um",
             relative: float = 0.05) -> list[str]:
    """Rotations whose metric differs from the median over rotations by more than ``relative``."""
    values = {tag: m[metric] for tag, m in per_rotation.items() if math.isfinite(m[metric])}
    if not values:
        return []
    median = float(np.median(list(values.values())))
    return [tag for tag, v in values.items() if abs(v - median) > relative * abs(median)]


# ---------------------------------------------------------------- whole runs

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
        from .plots import approach_figure
        from .report import write_approach_report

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


def load_summary(run_dir) -> dict:
    """The summary.json of an analysed run."""
    path = Path(run_dir) / "summary.json"
    if not path.exists():
        raise AnalysisError(f"{run_dir} has no summary.json: run 'clayflow analyze {run_dir}'")
    return json.loads(path.read_text())
