"""Report text: every ``report.md`` (runs, campaigns, the study) is written from here."""

from __future__ import annotations

import functools
import json
import math
import os
from pathlib import Path

from clayflow.analysis.approach import ApproachAnalysis
from clayflow.analysis.assembly import AssemblyAnalysis
from clayflow.analysis.shear import ShearAnalysis
from clayflow.store import write_lines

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
    return write_lines(path, lines)


def approach_report_lines(folder: Path, inputs: dict, analyses: dict, figures=(),
                          extra: str = "") -> list[str]:
    """The approach report: metrics table, notes per arrangement, figures."""
    folder = Path(folder)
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


def shear_report_lines(folder: Path, inputs: dict, analyses: dict, figures=(),
                       extra: str = "", resolved: dict | None = None) -> list[str]:
    """The shear report: envelope table, per-load strengths, figures."""
    folder = Path(folder)
    lines = ["# clayflow shear report", "",
             f"Shear direction {inputs.get('direction_deg', 0):g} deg; loads "
             f"{', '.join(f'{x:g}' for x in inputs.get('loads_nN', []))} nN "
             "(positive pushes the platelets together)."
             + (f" Tangential backend: {resolved['backend']['backend']} "
                f"({resolved['backend']['reason']})." if resolved and "backend" in resolved else ""),
             "",
             "Envelope of the peak tangential force per load (the paper's strength); the "
             "steady column fits the mean sliding force beyond the first lattice spacing instead.", "",
             "| case | mu_p | +- | strength at zero load (nN) | +- | R^2 | mu_p (steady) | "
             "not mobilised |", "|---|---|---|---|---|---|---|---|"]
    for name, a in analyses.items():
        e = a.envelope
        bad = [f"{k:g}" for k, v in a.per_load.items() if not v["mobilised"]]
        if e:
            lines.append(f"| {name} | {e['mu_p']:.4f} | {e['mu_p_std_error']:.4f} | "
                         f"{e['intercept_nN']:.4g} | {e['intercept_std_error_nN']:.3g} | "
                         f"{e['r_squared']:.3f} | {a.envelope_steady.get('mu_p', math.nan):.4f} | "
                         f"{', '.join(bad) if bad else 'none'} |")
    lines += ["", "| case | load (nN) | strength (nN) | steady (nN) | mean h (um) | mobilised |",
              "|---|---|---|---|---|---|"]
    for name, a in analyses.items():
        for load, m in sorted(a.per_load.items()):
            lines.append(f"| {name} | {load:g} | {m['strength_nN']:.4g} | "
                         f"{m['steady_tangential_nN']:.4g} | {m['mean_separation_um']:.5f} | "
                         f"{'yes' if m['mobilised'] else 'NO: longer travel or stiffer k_t'} |")
    if extra:
        lines += ["", extra]
    return lines + [""] + figure_links(folder, figures)


def assembly_report_lines(analysis, inputs: dict, figures=()) -> list[str]:
    """report.md of an assembly run."""
    s, f, c = analysis.start, analysis.final, analysis.costs
    last = {k: float(v[-1]) for k, v in analysis.curves.items()}
    q = f["orientation"]
    lines = [f"# clayflow {analysis.kind} report", "",
             f"{s['n_platelets']} platelets, {s['n_spheres']} spheres ({s['boundary']} box); "
             f"{inputs['n_steps']} steps of {inputs['plan']['timestep_us']:.4g} us.", "",
             "| end state | value |", "|---|---|",
             f"| solids fraction | {last['solids_fraction']:.4f} |",
             f"| void ratio | {last['void_ratio']:.4f} |",
             f"| mean virial stress (kPa) | {last['pressure_kPa']:.4g} |",
             f"| P_xx, P_yy, P_zz (kPa) | {last['pxx_kPa']:.4g}, {last['pyy_kPa']:.4g}, "
             f"{last['pzz_kPa']:.4g} |",
             f"| contacts FF / EF / EE | {f['contacts']['FF']} / {f['contacts']['EF']} / "
             f"{f['contacts']['EE']} (fractions {f['fractions']['FF']:.3f} / "
             f"{f['fractions']['EF']:.3f} / {f['fractions']['EE']:.3f}) |",
             f"| coordination Z, free platelets | {f['coordination']:.3f}, "
             f"{f['free_fraction']:.3f} |",
             f"| orientation S_z, eigenvalues of Q | {q['S_z']:.3f}, "
             + ", ".join(f"{v:.3f}" for v in q["eigenvalues"]) + " |"]
    if "lid_stress_kPa" in last:
        lines.append(f"| lid stress (kPa) | {last['lid_stress_kPa']:.4g} |")
    for key, value in analysis.results.items():
        lines += ["", f"{key}: `{json.dumps(value, default=float)[:600]}`"]
    if c:
        lines += ["", f"Cost: {c['ms_per_step']:.3g} ms per step on {c['procs']} rank(s) = "
                      f"{c['us_per_platelet_step']:.3g} us per platelet-step = "
                      f"{c['ns_per_sphere_step']:.3g} ns per sphere-step."]
        if "breakdown" in c:
            b = c["breakdown"]["ms_per_step_avg"]
            lines.append("Breakdown (ms per step, average rank): "
                         + ", ".join(f"{k} {v:.3g}" for k, v in b.items()) + ".")
    lines += ["", "Plan (statepoint.json):", ""]
    lines += [f"- {key}: {why}" for key, why in inputs["plan"]["reasons"].items()]
    return lines + [""] + figure_links(analysis.run_dir, figures)


@functools.singledispatch
def headline_lines(analysis, run_dir) -> list[str]:
    """The few lines a command prints when a run ends (per results type)."""
    return [f"run folder: {run_dir} (summary.json, report.md)"]


@headline_lines.register
def _(analysis: ApproachAnalysis, run_dir) -> list[str]:
    lines = []
    z = analysis.across["zero_force_separation_um"]
    a = analysis.across["peak_attraction_nN"]
    if z["mean"] is not None:
        lines.append(f"zero-force separation {z['mean']:.5f} um (spread {z['spread']:.2e} um)")
    if a["mean"] is not None:
        lines.append(f"peak attraction {a['mean']:.4g} nN (CV {a['cv']:.3f})")
    lines += [f"warning: {flag.kind}: {flag}" for flag in analysis.flags]
    return lines + [f"run folder: {run_dir} (curves.csv, summary.json, figures/, report.md)"]


@headline_lines.register
def _(analysis: ShearAnalysis, run_dir) -> list[str]:
    lines = []
    e = analysis.envelope
    if e:
        lines.append(f"mu_p = {e['mu_p']:.4f} +- {e['mu_p_std_error']:.4f}, strength at zero load "
                     f"{e['intercept_nN']:.4g} +- {e['intercept_std_error_nN']:.3g} nN "
                     f"(R^2 {e['r_squared']:.3f})")
    bad = [f"{k:g}" for k, v in analysis.per_load.items() if not v["mobilised"]]
    if bad:
        lines.append(f"warning: peak not mobilised at loads {', '.join(bad)} nN: lengthen "
                     "--travel or raise --kt")
    return lines + [f"run folder: {run_dir} (curves.csv, summary.json, figures/, report.md)"]


@headline_lines.register
def _(analysis: AssemblyAnalysis, run_dir) -> list[str]:
    s = analysis.summary()
    last, c, q = s["final_record"], s["final_contacts"], s["final_orientation"]
    f = c["fractions"]
    lines = [f"{s['kind']}: {s['start']['n_platelets']} platelets, {s['start']['n_spheres']} "
             f"spheres; solids fraction {last['solids_fraction']:.4f}, void ratio "
             f"{last['void_ratio']:.4f}, mean stress {last['pressure_kPa']:.4g} kPa"
             + (f", lid stress {last['lid_stress_kPa']:.4g} kPa" if "lid_stress_kPa" in last else ""),
             f"contacts {c['n_contacts']} (FF {f['FF']:.3f}, EF {f['EF']:.3f}, EE {f['EE']:.3f}), "
             f"coordination {c['coordination']:.3f}; orientation S_z {q['S_z']:.3f}, eigenvalues "
             + ", ".join(f"{v:.3f}" for v in q["eigenvalues"])]
    costs = s.get("costs") or {}
    if costs:
        lines.append(f"cost {costs['ms_per_step']:.3g} ms/step on {costs['procs']} rank(s): "
                     f"{costs['us_per_platelet_step']:.3g} us per platelet-step, "
                     f"{costs['ns_per_sphere_step']:.3g} ns per sphere-step")
    return lines + [f"run folder: {run_dir} (curves.csv, fabric.csv, summary.json, figures/, "
                    "report.md)"]
