"""Run a sweep of settings of an approach protocol and measure cost and error of each.

For every setting the protocol runs into its own run folder (no figures); then:

- cost: wall time of the whole ``run`` (s, checks, deck, LAMMPS, analysis), the LAMMPS time of
  its cases (s), timesteps, spheres and sphere pairs (neighbour pairs at the closest approach,
  from the LAMMPS logs);
- error against the reference setting (the most accurate one, run first): the largest curve
  distance over the cases (:func:`~clayflow.laws.curves.curve_distance`, relative to
  the reference's largest force outside contact, both ways) and the metric errors (zero-force separation
  um, peak attraction and barrier relative);
- error against a target platelet curve (h um, F nN), if one is given;
- spread across cases (rotations, offsets): of the zero-force separation (um) and the peak
  attraction (relative to its mean);
- how far the driven platelet moved where it is free: the largest in-plane drift (um) and
  twist (deg) over the cases (zero for static scans, which hold it in place).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from clayflow.analysis.logs import read_log
from clayflow.laws.curves import curve_distance
from clayflow.errors import SimulationError
from clayflow.campaigns.tradeoff.settings import Setting, apply_setting, setting_label
from clayflow.protocols.runner import run as run_protocol


@dataclass
class SweepPoint:
    """One setting's cost and error (see the module docstring for units)."""

    setting: dict
    label: str
    run_dir: str
    wall_s: float = math.nan
    lammps_s: float = math.nan
    steps: int = 0
    spheres: int = 0
    sphere_pairs: int = 0
    methods: str = ""
    curve_error: float = math.nan
    zero_force_error_um: float = math.nan
    attraction_error: float = math.nan
    barrier_error: float = math.nan
    target_error: float = math.nan
    spread_zero_force_um: float = math.nan
    spread_attraction: float = math.nan
    max_drift_um: float = math.nan
    max_twist_deg: float = math.nan
    flags: list = field(default_factory=list)
    failed: str = ""

    def to_row(self) -> dict:
        row = {k: v for k, v in asdict(self).items() if k not in ("setting", "flags")}
        row.update({f"knob_{k}": v for k, v in self.setting.items()})
        row["flags"] = ";".join(self.flags)
        return row


def run_sweep(base, settings: list[Setting], out_dir, reference: Setting | None = None,
              target: tuple | None = None, progress=None) -> tuple[SweepPoint, list[SweepPoint]]:
    """Run the reference and every setting; return (reference point, points).

    A setting whose run fails (a blow-up, a refused input) is kept with its ``failed`` reason:
    where a method fails is part of the answer. ``target`` = (h um, F nN) arrays.
    """
    out_dir = Path(out_dir)
    say = progress or (lambda text: None)
    ref_point, ref_curves = measure_setting(base, reference or {}, out_dir / "reference")
    if ref_point.failed:
        raise SimulationError(f"the reference setting failed: {ref_point.failed}",
                              fix="choose a reference setting that runs")
    _errors(ref_point, ref_curves, ref_curves, target)
    points = []
    for setting in settings:
        point, curves = measure_setting(base, setting, out_dir / setting_label(setting))
        if not point.failed:
            _errors(point, curves, ref_curves, target)
        points.append(point)
        say(f"{point.label}: {point.wall_s:.2f} s, curve error {point.curve_error:.3g}"
            + (f" FAILED ({point.failed})" if point.failed else ""))
    return ref_point, points


def measure_setting(base, setting: Setting, run_dir: Path) -> tuple[SweepPoint, dict]:
    """Run one setting; its point (cost, spreads, flags; errors not yet) and its curves."""
    from clayflow.errors import ClayflowError

    point = SweepPoint(setting=dict(setting), label=setting_label(setting), run_dir=str(run_dir))
    try:
        protocol = apply_setting(base, setting)
        started = time.perf_counter()
        result = run_protocol(protocol, run_dir, overwrite=True, progress=lambda line: None, figures=False)  # cost is measured: always run
        point.wall_s = time.perf_counter() - started
    except ClayflowError as exc:
        point.failed = str(exc).split(";")[0]
        return point, {}
    status = json.loads((Path(run_dir) / "status.json").read_text())
    point.lammps_s = float(sum(status.get("case_wall_s", {}).values()))
    logs = [read_log(Path(run_dir) / "raw" / tag / "log.lammps") for tag in result.analysis.curves]
    point.steps = int(sum(log["steps"] for log in logs))
    point.spheres = int(max(log["atoms"] for log in logs))
    point.sphere_pairs = int(max((log["neighbor_pairs"] or 0) for log in logs))
    point.methods = ",".join(sorted({m["method"] for m in result.analysis.per_case.values()}))
    point.flags = [f.kind + ":" + f.case for f in result.analysis.flags]
    across = result.analysis.across
    point.spread_zero_force_um = _get(across, "zero_force_separation_um", "spread")
    spread, mean = _get(across, "peak_attraction_nN", "spread"), _get(across, "peak_attraction_nN", "mean")
    point.spread_attraction = abs(spread / mean) if mean else math.nan
    samples = [r for rows in result.analysis.curves.values() for r in rows]
    point.max_drift_um = max((math.hypot(r["drift_y_um"], r["drift_z_um"]) for r in samples),
                             default=math.nan)
    point.max_twist_deg = max((abs(r["twist_deg"]) for r in samples), default=math.nan)
    curves = {tag: (np.array([r["separation_um"] for r in rows]),
                    np.array([r["normal_force_nN"] for r in rows]),
                    result.analysis.per_case[tag]) for tag, rows in result.analysis.curves.items()}
    return point, curves


def _errors(point: SweepPoint, curves: dict, ref: dict, target) -> None:
    """Fill the errors of a point against the reference curves (same case tags) and target."""
    errors = {"curve": [], "h0": [], "att": [], "rep": [], "target": []}
    for tag, (h, f, metrics) in curves.items():
        if tag in ref:
            hr, fr, mr = ref[tag]
            errors["curve"].append(curve_distance(h, f, hr, fr))
            errors["h0"].append(abs(metrics["zero_force_separation_um"] - mr["zero_force_separation_um"]))
            errors["att"].append(_relative(metrics["peak_attraction_nN"], mr["peak_attraction_nN"]))
            errors["rep"].append(_relative(metrics["peak_repulsion_nN"], mr["peak_repulsion_nN"]))
        if target is not None:
            errors["target"].append(curve_distance(h, f, target[0], target[1]))
    point.curve_error = _worst(errors["curve"])
    point.zero_force_error_um = _worst(errors["h0"])
    point.attraction_error = _worst(errors["att"])
    point.barrier_error = _worst(errors["rep"])
    point.target_error = _worst(errors["target"])


def _relative(value: float, ref: float) -> float:
    return abs(value - ref) / abs(ref) if ref and math.isfinite(ref) else math.nan


def _worst(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return max(finite) if finite else math.nan


def _get(across: dict, metric: str, key: str) -> float:
    value = across.get(metric, {}).get(key)
    return float(value) if value is not None else math.nan
