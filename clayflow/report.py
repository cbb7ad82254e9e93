"""``report.md``: the metrics table and the figures of a run or a study."""

from __future__ import annotations

import math
import os
from pathlib import Path

ROWS = [("zero_force_separation_um", "zero-force separation (um)"),
        ("peak_attraction_nN", "peak attraction (nN)"),
        ("peak_repulsion_nN", "barrier, peak repulsion (nN)"),
        ("min_separation_um", "min separation (um)")]


def _fmt(value) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.4g}"


def metrics_table(analyses: dict) -> str:
    """Markdown table: each metric's mean, std, spread and CV across rotations per arrangement."""
    lines = ["| arrangement | metric | mean | std | spread (max-min) | CV |",
             "|---|---|---|---|---|---|"]
    for label, analysis in analyses.items():
        for key, name in ROWS:
            m = analysis.across[key]
            cv = "n/a" if m["cv"] is None else f"{m['cv']:.3f}"
            lines.append(f"| {label} | {name} | {_fmt(m['mean'])} | {_fmt(m['std'])}"
                         f" | {_fmt(m['spread'])} | {cv} |")
    return "\n".join(lines)


def figure_links(folder: Path, figures) -> list[str]:
    """Markdown image links, relative to the folder holding the report."""
    return [f"![{Path(p).stem}]({os.path.relpath(p, folder)})" for p in figures]


def write_report(path: Path, lines: list[str]) -> Path:
    """Write a report.md (atomically)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, path)
    return path


def write_approach_report(folder: Path, inputs: dict, analyses: dict, figures=None,
                          extra: str = "") -> Path:
    """Write report.md for one approach run (or several arrangements)."""
    return write_report(Path(folder) / "report.md",
                        approach_report_lines(folder, inputs, analyses, figures, extra))


def approach_report_lines(folder: Path, inputs: dict, analyses: dict, figures=None,
                          extra: str = "") -> list[str]:
    """The approach report: metrics table, notes per arrangement, figures."""
    folder = Path(folder)
    figures = figures or [p for a in analyses.values() for p in a.figures]
    lines = ["# clayflow approach report", "",
             f"Control: {inputs.get('control', '?')}; rotations: "
             f"{', '.join(f'{a:g}' for a in inputs.get('rotations_deg', []))} deg.", "",
             "Metrics across rotations (forces on the small platelet, + repulsive):", "",
             metrics_table(analyses), ""]
    for label, analysis in analyses.items():
        flagged = analysis.across.get("interpenetrating_rotations", 0)
        missing = analysis.across.get("missing_rotations", [])
        partial = analysis.across.get("incomplete_rotations", [])
        odd = analysis.across.get("outlier_rotations", [])
        worst = max(analysis.cross_check.values(), default=0.0)
        lines.append(f"- {label}: {len(analysis.per_rotation)} rotations analysed"
                     f"{', missing ' + ', '.join(missing) if missing else ''}"
                     f"{', INCOMPLETE (run stopped) ' + ', '.join(partial) if partial else ''}; "
                     f"zero-force separation more than 5 % from the median: "
                     f"{', '.join(odd) if odd else 'none'}; "
                     f"{flagged} reached negative separation (interpenetration); "
                     f"dump vs LAMMPS reduction: max relative difference {worst:.1e}.")
    if extra:
        lines += ["", extra]
    return lines + [""] + figure_links(folder, figures)
