"""The tradeoff chart, the repeatability map and the stability map, each into its own folder.

Each function runs its sweep and writes ``points.csv`` (every point), figures, ``summary.json``
and ``report.md`` into ``out_dir``; the settings and their reasons are in the docstrings of
:mod:`.settings` and :mod:`.stability`. Costs are wall times (s) measured on this machine.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from clayflow.errors import SimulationError
from clayflow.present.report import (repeatability_report_lines, stability_report_lines,
                                     tradeoff_report_lines, write_report)
from clayflow.campaigns.folder import campaign_folder
from clayflow.store import machine, write_csv, write_json
from clayflow.campaigns.tradeoff.pareto import cheapest_within, pareto_front
from clayflow.campaigns.tradeoff.settings import setting_label
from clayflow.campaigns.tradeoff.stability import load_rate_map, timestep_map
from clayflow.campaigns.tradeoff.sweep import measure_setting, run_sweep

#: the slow reference: dynamic, uncropped, 0.2 of the critical timestep, 1/32 of the planned
#: drive velocity (64x the planned steps; slower than every drive that slides into registry)
REFERENCE = {"method": "dynamic", "crop": False, "timestep_fraction": 0.2, "velocity_factor": 1 / 32}
REFERENCE_LABEL = "dynamic, whole platelets, 0.2 x the critical timestep, 1/32 of the planned velocity"
#: the settings of the default tradeoff chart: one knob at a time around the automatic plan
DEFAULT_SETTINGS = [
    {"method": "auto"},
    {"method": "static"}, {"method": "static", "scan_points": 40},
    {"method": "static", "scan_points": 80}, {"method": "static", "crop": False},
    {"method": "static", "relax_steps": 200}, {"method": "static", "table_points": 1000},
    {"method": "dynamic"}, {"method": "dynamic", "velocity_factor": 0.25},
    {"method": "dynamic", "velocity_factor": 0.5}, {"method": "dynamic", "velocity_factor": 2.0},
    {"method": "dynamic", "velocity_factor": 4.0}, {"method": "dynamic", "timestep_fraction": 0.2},
    {"method": "dynamic", "crop": False},
]


def tradeoff_chart(base, out_dir, settings=None, reference=None, tolerance: float = 0.01,
                   target=None, progress=None, overwrite: bool = False) -> dict:
    """Error against cost of ``settings`` around ``base``; the Pareto front; the cheapest
    setting within ``tolerance`` (relative curve error against the slow reference)."""
    inputs = {"base": base.to_dict(), "settings": settings, "reference": reference,
              "tolerance": tolerance}
    with campaign_folder(out_dir, "tradeoff", inputs, overwrite=overwrite):
        return _tradeoff_chart(base, out_dir, settings, reference, tolerance, target, progress)


def _tradeoff_chart(base, out_dir, settings=None, reference=None, tolerance: float = 0.01,
                   target=None, progress=None) -> dict:
    from clayflow.present.figures import tradeoff_figure

    out_dir = Path(out_dir)
    reference = reference or REFERENCE
    ref, points = run_sweep(base, settings or DEFAULT_SETTINGS, out_dir / "runs", reference,
                            target, progress)
    rows = [p.to_row() for p in points]
    front = pareto_front([(p.wall_s, p.curve_error) for p in points])
    chosen = cheapest_within([(p.wall_s, p.curve_error) for p in points], tolerance)
    columns = sorted({k for row in rows for k in row}, key=lambda k: (not k.startswith("knob_"), k))
    write_csv(out_dir / "points.csv", columns, rows + [{**ref.to_row(), "label": "REFERENCE " + ref.label}])
    figure = tradeoff_figure(rows, front, out_dir / "tradeoff.png", chosen, tolerance,
                             title=f"reference: {ref.label} ({ref.wall_s:.1f} s)")
    summary = {"machine": machine(), "reference": ref.to_row(), "tolerance": tolerance,
               "pareto_front": [points[i].label for i in front],
               "cheapest_within_tolerance": points[chosen].to_row() if chosen is not None else None,
               "points": rows}
    write_json(out_dir / "summary.json", summary)
    cheapest = {within: cheapest_within([(p.wall_s, p.curve_error) for p in points], within)
                for within in (tolerance, 3 * tolerance, 10 * tolerance)}
    write_report(out_dir / "report.md",
                 tradeoff_report_lines(out_dir, summary, ref, points, front, cheapest, [figure]))
    return summary


def repeatability_map(base, out_dir, arrangements=(("jitter", 0.0), ("jitter", 0.4),
                                                   ("jitter", 0.8), ("poisson-disk", 0.4)),
                      spacings_um=(0.025,), widths=(1.0, 2.0), progress=None,
                      overwrite: bool = False) -> dict:
    """Spread across ``base.rotations_deg`` over arrangement x spacing x law width / spacing.

    The spread of the peak attraction (max - min over rotations, relative to the mean) and of
    the zero-force separation (um). Every point runs with the automatic plan; jitter 0 is the
    regular lattice. A point whose run fails keeps its reason; if every point fails, the first
    reason is raised.
    """
    inputs = {"base": base.to_dict(), "arrangements": [list(a) for a in arrangements],
              "spacings_um": list(spacings_um), "widths": list(widths)}
    with campaign_folder(out_dir, "repeatability", inputs, overwrite=overwrite):
        return _repeatability_map(base, out_dir, arrangements, spacings_um, widths, progress)


def _repeatability_map(base, out_dir, arrangements=(("jitter", 0.0), ("jitter", 0.4),
                                                   ("jitter", 0.8), ("poisson-disk", 0.4)),
                      spacings_um=(0.025,), widths=(1.0, 2.0), progress=None) -> dict:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda text: None)
    settings = [{"arrangement": a, "jitter": j, "spacing_um": s, "law_width": w}
                for a, j in arrangements for s in spacings_um for w in widths]
    rows = []
    for setting in settings:
        point, _ = measure_setting(base, setting, out_dir / "runs" / setting_label(setting))
        rows.append({**setting, "spread_attraction": point.spread_attraction,
                     "spread_zero_force_um": point.spread_zero_force_um, "wall_s": point.wall_s,
                     "methods": point.methods, "failed": point.failed})
        say(f"{setting_label(setting)}: attraction spread {point.spread_attraction:.3g}"
            + (f" FAILED ({point.failed})" if point.failed else ""))
    if all(row["failed"] for row in rows):
        raise SimulationError(f"every point of the repeatability map failed: {rows[0]['failed']}",
                              run_dir=str(out_dir), fix="check the base protocol and the settings")
    write_csv(out_dir / "points.csv", list(rows[0]), rows)
    from clayflow.present.figures import repeatability_figure

    figure = repeatability_figure(rows, out_dir / "repeatability.png")
    summary = {"machine": machine(), "rotations_deg": list(base.rotations_deg), "points": rows}
    write_json(out_dir / "summary.json", summary)
    write_report(out_dir / "report.md",
                 repeatability_report_lines(out_dir, summary, base.rotations_deg, rows, [figure]))
    return summary


def stability_map(load_base, strain_bases: dict, out_dir, stiffness_factors=(1.0, 4.0),
                  fractions=(0.5, 1.0, 1.5, 2.0), velocity_factors=(0.25, 1.0, 4.0, 16.0),
                  step_factors=(0.25, 1.0, 4.0), progress=None, overwrite: bool = False) -> dict:
    """The timestep map (load control), the drive-speed map (strain control, one series per
    scene of ``strain_bases``, name -> protocol: curve error against the slow reference) and
    the load-rate map, into one folder."""
    inputs = {"load_base": load_base.to_dict(),
              "strain_bases": {k: v.to_dict() for k, v in strain_bases.items()},
              "stiffness_factors": list(stiffness_factors), "fractions": list(fractions),
              "velocity_factors": list(velocity_factors), "step_factors": list(step_factors)}
    with campaign_folder(out_dir, "stability", inputs, overwrite=overwrite):
        return _stability_map(load_base, strain_bases, out_dir, stiffness_factors, fractions,
                              velocity_factors, step_factors, progress, overwrite)


def _stability_map(load_base, strain_bases: dict, out_dir, stiffness_factors=(1.0, 4.0),
                  fractions=(0.5, 1.0, 1.5, 2.0), velocity_factors=(0.25, 1.0, 4.0, 16.0),
                  step_factors=(0.25, 1.0, 4.0), progress=None, overwrite: bool = False) -> dict:
    from clayflow.present.figures import drive_map_figure, timestep_map_figure

    out_dir = Path(out_dir)
    k0 = load_base.law.contact_stiffness
    runs, measured = timestep_map(load_base, [k0 * f for f in stiffness_factors], fractions,
                                  out_dir / "timestep", progress=progress, overwrite=overwrite)
    write_csv(out_dir / "timestep.csv", list(asdict(runs[0])), [asdict(r) for r in runs])
    drive_rows = []
    for name, strain_base in strain_bases.items():
        ref, points = run_sweep(strain_base, [{"method": "dynamic", "velocity_factor": v}
                                              for v in velocity_factors],
                                out_dir / "drive" / name.replace(" ", "-"), REFERENCE, progress=progress)
        drive_rows += [{"scene": name, "velocity_factor": p.setting["velocity_factor"],
                        "curve_error": p.curve_error, "max_drift_um": p.max_drift_um,
                        "reference_drift_um": ref.max_drift_um,
                        "flags": ";".join(sorted({f.split(':')[0] for f in p.flags}))} for p in points]
    write_csv(out_dir / "drive.csv", list(drive_rows[0]), drive_rows)
    rate_rows = load_rate_map(load_base, step_factors, out_dir / "load_rate", progress, overwrite)
    write_csv(out_dir / "load_rate.csv", list(rate_rows[0]), rate_rows)
    figures = [timestep_map_figure(runs, measured, out_dir / "timestep_map.png"),
               drive_map_figure(drive_rows, out_dir / "drive_map.png", "velocity_factor",
                                "Drive velocity / planned quasi-static velocity", "curve_error",
                                "Curve error against the slow reference", series="scene"),
               drive_map_figure(rate_rows, out_dir / "load_rate_map.png", "step_factor",
                                "Load ramp steps / planned steps", "median_lag",
                                "Median lag |F - load| / load range")]
    summary = {"machine": machine(), "timestep": {f"{k:g}": m for k, m in measured.items()},
               "drive": drive_rows, "load_rate": rate_rows}
    write_json(out_dir / "summary.json", summary)
    write_report(out_dir / "report.md",
                 stability_report_lines(out_dir, summary, runs, measured, drive_rows, rate_rows,
                                        REFERENCE_LABEL, figures))
    return summary
