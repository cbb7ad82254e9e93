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
    plan = inputs.get("plan", {})
    methods = sorted({c["method"] for c in plan.get("cases", [])})
    lines = ["# clayflow approach report", "",
             f"Interaction: {inputs.get('interaction', 'face-face')}; control: "
             f"{inputs.get('control', '?')}; method: {', '.join(methods) or '?'}; rotations: "
             f"{', '.join(f'{a:g}' for a in inputs.get('rotations_deg', []))} deg; offsets: "
             f"{', '.join(f'{a:g}' for a in inputs.get('offsets_um', [0.0]))} um.", "",
             "Metrics across cases (forces on the driven platelet, + repulsive):", "",
             metrics_table(analyses), ""]
    for label, analysis in analyses.items():
        flagged = analysis.across.get("interpenetrating_cases", 0)
        missing = analysis.across.get("missing_cases", [])
        partial = analysis.across.get("incomplete_cases", [])
        odd = analysis.across.get("outlier_cases", [])
        worst = max((c["force"] for c in analysis.cross_check.values()), default=None)
        check = ("no dumps (static cases)" if worst is None
                 else f"max relative force difference {worst:.1e}")
        lines.append(f"- {label}: {len(analysis.per_case)} cases analysed"
                     f"{', missing ' + ', '.join(missing) if missing else ''}"
                     f"{', INCOMPLETE (run stopped) ' + ', '.join(partial) if partial else ''}; "
                     f"zero-force separation more than 5 % from the median: "
                     f"{', '.join(odd) if odd else 'none'}; "
                     f"{flagged} reached negative separation (interpenetration); "
                     f"MDAnalysis dump vs LAMMPS record: {check}.")
        for flag in analysis.flags:
            lines.append(f"  - FLAG {flag.kind}: {flag}")
    if plan.get("reasons"):
        lines += ["", "Method choices (recorded in statepoint.json):", ""]
        lines += [f"- {key}: {why}" for key, why in plan["reasons"].items()]
        by_reason = {}
        for case in plan.get("cases", []):
            by_reason.setdefault((case["method"], case["reason"]), []).append(case["tag"])
        lines += [f"- {method} for {', '.join(tags)}: {reason}"
                  for (method, reason), tags in by_reason.items()]
    if extra:
        lines += ["", extra]
    return lines + [""] + figure_links(folder, figures)
