"""Report text: every ``report.md`` (runs, campaigns, the study) is written from here."""

from __future__ import annotations

import functools
import json
import math
import os
from pathlib import Path

from clayflow.analysis.approach import ApproachAnalysis
from clayflow.analysis.assembly import AssemblyAnalysis
from clayflow.analysis.fabric import STACK_ANGLE_DEG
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
             f"| solids fraction | {last['solids_fraction']:.4f} (solid volume {s['solid_volume_um3']:.4g} "
             f"um^3: {_solid_volume_words(s)}) |",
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
    shear = analysis.results.get("shear", {})
    if "phi_peak_deg" in shear:
        lines += ["", shear_strength_line(shear)]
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
            every = c["breakdown"].get("steps_per_list_build")
            skin = inputs["plan"].get("skin", {})
            if every:
                planned = skin.get("expected_rebuild_steps")
                lines.append(f"Neighbour list rebuilt every {every:.3g} steps"
                             + (f" (the plan's skin {inputs['plan']['skin_um']:g} um expected "
                                f"{planned:.3g})." if planned else "."))
        if "atoms_per_rank" in c:
            n = c["atoms_per_rank"]
            lines.append(f"Spheres per rank at the end: most {n['max']}, fewest {n['min']} "
                         f"(mean {n['ave']:.6g}).")
    lines += ["", "Plan (statepoint.json):", ""]
    lines += [f"- {key}: {why}" for key, why in inputs["plan"]["reasons"].items()]
    return lines + [""] + figure_links(analysis.run_dir, figures)


def oedometer_report_lines(analysis, indices: dict, figures=()) -> list[str]:
    """The oedometer part of report.md: the stage table, Cc, Cs, Cc/Cs, K0, and the published
    behaviour beside them (set beside, not tuned to)."""
    s, inputs = analysis.start, analysis.inputs
    periodic = s.get("boundary") == "periodic"
    which = "|P_zz - target|" if periodic else "|lid - target| and |floor - target|"
    scale = float(inputs.get("density_scale", 1.0))
    scaled = scale != 1.0
    lines = [f"# clayflow {analysis.kind} report", "",
             f"{s['n_platelets']} platelets, {s['n_spheres']} spheres ({s['boundary']} box"
             + ("; the z edge servoed on the virial P_zz, x and y fixed, K0 = (P_xx + P_yy) / "
                "2 P_zz" if periodic else "") + "). "
             f"Equilibrium: {which} < {inputs['stress_tolerance']:g} "
             f"x target, kinetic energy < {inputs['kinetic_ratio_max']:g} x target x solid "
             f"volume" + (f" and the {'z edge' if periodic else 'lid'}'s mean rate over the "
                          f"checks below I = {inputs['creep_inertial_max']:g}"
                          if "creep_inertial_max" in inputs else "")
             + f" at {inputs['checks']} checks in a row (every {inputs['check_every']} "
             f"steps), or at most {inputs['stage_max_steps']} steps per stage; "
             f"{indices['stages_in_equilibrium']} of {indices['stages']} stages reached it, in "
             f"{sum(x['steps'] for x in analysis.stages)} steps of "
             f"{inputs['plan']['timestep_us']:.4g} us in all. Lid rate caps: "
             f"{inputs['plan']['reasons'].get('lid_rate_caps', 'n/a')}; I = peak |lid rate| "
             "x d sqrt(rho_s / target) over the stage"
             + (f" (true density; I scaled: with density_scale {scale:g} x rho_s, the one the "
                "run's dynamics feel)." if scaled else "."), "",
             "| stage | branch | target kPa | lid kPa | floor kPa | virial P_zz kPa | e | K0 walls "
             "| K0 virial | OCR | steps | equilibrium | rate cap /us | I | "
             + ("I scaled | " if scaled else "") + "KE ratio | Z | S_z |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
             + ("---|" if scaled else "")]
    for x in analysis.stages:
        lines.append(f"| {x['stage']} | {x['branch']} | {x['target_kPa']:g} | "
                     f"{_fmt(x['lid_stress_kPa'])} | {_fmt(x['floor_stress_kPa'])} | "
                     f"{_fmt(x['virial_pzz_kPa'])} | {x['void_ratio']:.4f} | {_fmt(x['K0_walls'])} | {_fmt(x['K0_virial'])} | "
                     f"{x['OCR']:.3g} | {x['steps']} | {'yes' if x['equilibrium'] else 'NO'} | "
                     f"{_fmt(x['max_rate_per_us'])} | {_fmt(x['inertial_number'])} | "
                     + (f"{_fmt(x['inertial_number_scaled'])} | " if scaled else "")
                     + f"{_fmt(x['kinetic_ratio'])} | "
                     f"{_fmt(x['coordination'])} | {_fmt(x['S_z'])} |")
    cc, cs = indices["Cc"], indices["Cs"]
    lines += ["", "Cc (loading stages " + (", ".join(map(str, cc["stages"])) if cc else "-")
              + f"): {_fmt(cc['index']) if cc else 'n/a (fewer than 2 loading stages)'}; "
              "Cs (first unloading branch " + (", ".join(map(str, cs["stages"])) if cs else "-")
              + f"): {_fmt(cs['index']) if cs else 'n/a (no unloading)'}; "
              f"Cc/Cs: {_fmt(indices['Cc_over_Cs'])}"
              + ("" if (not cc or cc["all_in_equilibrium"]) and (not cs or cs["all_in_equilibrium"])
                 else " (a fitted stage was not in equilibrium)") + ".",
              "",
              unloading_line(indices.get("unloading_exponent")),
              "",
              "Published, beside (not tuned to): K0 close to 1 for frictionless platelets "
              "(Bandera et al. 2024); with friction K0 = 1 - sin(phi') (Jaky; Mesri and Hayat "
              "1993), rising on unloading as OCR^sin(phi') (Mayne and Kulhawy 1982); Cc/Cs 6 to "
              "9 for clay-mineral mixtures (Jin et al. 2013).", ""]
    return lines


def unloading_line(fit) -> str:
    """K0 against OCR on the first unloading branch, in words."""
    if not fit:
        return "K0 = K0_NC OCR^m on unloading: n/a (no unloading branch of 2+ stages)."
    return (f"K0 = K0_NC OCR^m on the first unloading branch (stages "
            f"{', '.join(map(str, fit['stages']))}, K0 from the {fit['source']}): m = "
            f"{fit['exponent']:.3f}, K0_NC = {fit['K0_NC_fit']:.3f}"
            + ("" if fit["all_in_equilibrium"] else " (a stage was not in equilibrium)")
            + "; Mayne and Kulhawy (1982): m = sin(phi').")


def shear_strength_line(shear: dict) -> str:
    """The friction angles of an assembly shear (results["shear"]), in words."""
    lo, hi = shear["phi_cs_spread_deg"]
    line = (f"Strength: peak stress ratio tau/sigma_n {shear['peak_stress_ratio']:.3f} at shear "
            f"strain {shear['shear_strain_at_peak_ratio']:.3g}, phi'_peak = "
            f"{shear['phi_peak_deg']:.1f} deg; critical state (last quarter of the strain, "
            f"{shear['critical_state_rows']} rows) tau/sigma_n = "
            f"{shear['critical_state_stress_ratio']:.3f} +- {shear['critical_state_ratio_sd']:.3f}, "
            f"phi'_cs = {shear['phi_cs_deg']:.1f} deg ({lo:.1f} to {hi:.1f}); Jaky 1 - "
            f"sin(phi'_cs) = {1.0 - math.sin(math.radians(shear['phi_cs_deg'])):.3f}")
    if "inertial_number" in shear:
        line += (f"; shear rate {shear['shear_rate_per_us']:.3g} /us, I = "
                 f"{shear['inertial_number']:.3g} at the mean sigma_n "
                 f"{shear['normal_stress_mean_kPa']:.3g} kPa")
    return line + "."


def _solid_volume_words(start: dict) -> str:
    """What the solid volume is, with the nominal one beside it (older run folders: nominal)."""
    if "nominal_solid_volume_um3" not in start:
        return "hexagon area x thickness"
    return (f"the union of each platelet's spheres, {start['union_over_nominal_volume']:.3f} x the "
            f"nominal hexagon area x thickness, {start['nominal_solid_volume_um3']:.4g} um^3")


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
             + ", ".join(f"{v:.3f}" for v in q["eigenvalues"]),
             f"stacks (FF contacts, normals within {STACK_ANGLE_DEG:g} deg): mean size "
             f"{c['stack_mean_size']:.2f} platelets, largest {c['stack_max_size']}, "
             f"{c['stacked_fraction']:.1%} of platelets stacked"]
    costs = s.get("costs") or {}
    if costs:
        lines.append(f"cost {costs['ms_per_step']:.3g} ms/step on {costs['procs']} rank(s): "
                     f"{costs['us_per_platelet_step']:.3g} us per platelet-step, "
                     f"{costs['ns_per_sphere_step']:.3g} ns per sphere-step")
    shear = s.get("shear", {})
    if "phi_peak_deg" in shear:
        lines.append(shear_strength_line(shear))
    return lines + [f"run folder: {run_dir} (curves.csv, fabric.csv, summary.json, figures/, "
                    "report.md)"]


def tradeoff_report_lines(out_dir, summary: dict, ref, points, front, cheapest: dict,
                          figures) -> list[str]:
    """report.md of a tradeoff chart: every setting's cost and error, the Pareto front, the
    cheapest setting within each tolerance (``cheapest``: tolerance -> index or None)."""
    lines = ["# clayflow tradeoff", "", f"Machine: {summary['machine']}.", "",
             f"Reference (most accurate): `{ref.label}`, {ref.wall_s:.2f} s; in it the driven "
             f"platelet drifted up to {ref.max_drift_um:.2g} um in-plane and twisted up to "
             f"{ref.max_twist_deg:.2g} deg. Error = max over cases "
             "of |F - F_ref| / max |F_ref| outside the contact branch.", "",
             "| setting | methods | wall (s) | LAMMPS (s) | steps | spheres | pairs | error | "
             "h0 error (um) | attraction error | spread h0 (um) | drift (um) | twist (deg) | flags |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for i, p in enumerate(points):
        mark = " (front)" if i in front else ""
        lines.append(f"| `{p.label}`{mark} | {p.methods} | {p.wall_s:.2f} | {p.lammps_s:.2f} | "
                     f"{p.steps} | {p.spheres} | {p.sphere_pairs} | {p.curve_error:.3g} | "
                     f"{p.zero_force_error_um:.2g} | {p.attraction_error:.3g} | "
                     f"{p.spread_zero_force_um:.2g} | {p.max_drift_um:.2g} | {p.max_twist_deg:.2g} | "
                     f"{' '.join(p.flags) or p.failed or '-'} |")
    lines.append("")
    for within, index in cheapest.items():
        if index is None:
            lines.append(f"- No setting is within {within:g} of the reference.")
            continue
        c = points[index]
        lines.append(f"- Cheapest within {within:g}: `{c.label}` ({c.wall_s:.2f} s, error "
                     f"{c.curve_error:.3g}), {ref.wall_s / c.wall_s:.1f}x cheaper than the reference.")
    return lines + [""] + figure_links(out_dir, figures)


def repeatability_report_lines(out_dir, summary: dict, rotations_deg, rows, figures) -> list[str]:
    """report.md of a repeatability map: the spread across rotations per setting."""
    lines = ["# clayflow repeatability map", "", f"Machine: {summary['machine']}.", "",
             f"Spread across rotations {', '.join(f'{a:g}' for a in rotations_deg)} deg "
             "(max - min; attraction relative to its mean).", "",
             "| arrangement | jitter | spacing (um) | law width x | attraction spread | "
             "zero-force spread (um) | methods | wall (s) |", "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['arrangement']} | {r['jitter']:g} | {r['spacing_um']:g} | {r['law_width']:g} | "
              f"{r['spread_attraction']:.3g} | {r['spread_zero_force_um']:.2g} | {r['methods']} | "
              f"{r['wall_s']:.1f} |" for r in rows]
    return lines + [""] + figure_links(out_dir, figures)


def stability_report_lines(out_dir, summary: dict, runs, measured: dict, drive_rows, rate_rows,
                           reference_label: str, figures) -> list[str]:
    """report.md of a stability map: timestep, drive speed and load ramp rate."""
    lines = ["# clayflow stability map", "", f"Machine: {summary['machine']}.", "",
             "## Timestep (load control)", "",
             "| contact stiffness (nN/um) | predicted critical dt (us) | largest stable x | "
             "smallest failing x |", "|---|---|---|---|"]
    lines += [f"| {k:g} | {m['predicted_critical_us']:.3g} | {m['largest_stable']:.3g} | "
              f"{m['smallest_failing']:.3g} |" for k, m in measured.items()]
    lines += ["", "| stiffness | dt / predicted | outcome | cause |", "|---|---|---|---|"]
    lines += [f"| {r.stiffness_nN_per_um:g} | {r.fraction:.3g} | {r.outcome} | {r.cause} |" for r in runs]
    lines += ["", "## Drive speed (strain control)", "",
              "Reference: " + reference_label + ". Drift: largest in-plane drift of the driven "
              "platelet (um).", "",
              "| scene | velocity factor | curve error | drift (um) | reference drift (um) | flags |",
              "|---|---|---|---|---|---|"]
    lines += [f"| {r['scene']} | {r['velocity_factor']:g} | {r['curve_error']:.3g} | "
              f"{r['max_drift_um']:.2g} | {r['reference_drift_um']:.2g} | {r['flags'] or '-'} |"
              for r in drive_rows]
    lines += ["", "## Load ramp rate (load control)", "",
              "Lag = |F - load| / load range; the largest lag is the jump over an unstable branch.", "",
              "| steps factor | steps | median lag | lag at the end | largest lag | flags |",
              "|---|---|---|---|---|---|"]
    lines += [f"| {r['step_factor']:g} | {r['n_steps']} | {r['median_lag']:.3g} | {r['end_lag']:.3g} | "
              f"{r['max_lag']:.3g} | {r['flags'] or '-'} |" for r in rate_rows]
    return lines + [""] + figure_links(out_dir, figures)


def study_report_lines(summary: dict, jobs: int, parts: dict) -> list[str]:
    """report.md of ``clayflow reproduce``: its parts (approach, shear, methods) one level down."""
    lines = [f"# clayflow reproduce ({summary['wall_time_s']:.0f} s, {jobs} worker processes, "
             f"{summary['settings']} settings)", ""]
    for part_lines in parts.values():
        lines += ["#" + line if line.startswith("# ") else line for line in part_lines] + [""]
    return lines


def methods_report_lines(out_dir, tradeoff: dict, stability: dict, figures) -> list[str]:
    """The study's methods part: the compact tradeoff chart and the stability map."""
    best = tradeoff["cheapest_within_tolerance"]
    ref = tradeoff["reference"]
    lines = ["# Methods: speed against accuracy, where methods fail", "",
             f"Tradeoff (default scene, jitter 0.8, 30 deg; reference `{ref['label']}`, "
             f"{ref['wall_s']:.2f} s): Pareto front "
             f"{', '.join(f'`{x}`' for x in tradeoff['pareto_front'])}; "
             + (f"cheapest within {tradeoff['tolerance']:g}: `{best['label']}` ({best['wall_s']:.2f} s, "
                f"error {best['curve_error']:.3g})." if best else "no setting within the tolerance."),
             "", "| setting | wall (s) | error | flags |", "|---|---|---|---|"]
    lines += [f"| `{p['label']}` | {p['wall_s']:.2f} | {p['curve_error']:.3g} | "
              f"{p['flags'] or p['failed'] or '-'} |" for p in tradeoff["points"]]
    lines += ["", "Stability (small scenes): load-controlled approaches fail at these fractions of the "
              "predicted critical timestep:", "",
              "| contact stiffness (nN/um) | predicted critical dt (us) | largest stable | "
              "smallest failing |", "|---|---|---|---|"]
    lines += [f"| {k} | {m['predicted_critical_us']:.3g} | {m['largest_stable']:.3g} | "
              f"{m['smallest_failing']:.3g} |" for k, m in stability["timestep"].items()]
    return lines + [""] + figure_links(out_dir, figures)


def friction_study_text(calibrations: dict, ratios: dict, cases: dict, backends, equal_rows,
                        target_mu_p: float, paper_mu_s: float, spring_kt: float) -> str:
    """The study's friction calibration per backend, against the paper's mu_s for mu_p."""
    return "\n".join([f"Calibration for mu_p = {target_mu_p:g} (paper: mu_s = {paper_mu_s:g}, "
                      f"mu_p/mu_s = {target_mu_p:.2f}/{paper_mu_s:.2f} = {target_mu_p / paper_mu_s:.3f}):"]
                     + [f"- {b}: mu_s = {c.mu_s:.4f} gives mu_p = {c.mu_p:.4f} +- {c.mu_p_std_error:.4f}; "
                        f"mu_p/mu_s = {ratios[b]:.3f}. Iterates: "
                        + "; ".join(f"mu_s {it['mu_s']:.4f} -> mu_p {it['mu_p']:.4f}" for it in c.iterates)
                        for b, c in calibrations.items()]
                     + [""] + side_by_side_lines(cases, calibrations, backends, equal_rows, spring_kt))


def side_by_side_lines(cases: dict, calibrations: dict, backends, equal_rows, spring_kt) -> list[str]:
    """The paper's tangential cases per backend (same scene, same loads), as a table."""
    head = " | ".join(f"{b}: mu_p | {b}: strength at zero load (nN)" for b in backends)
    lines = [f"| tangential law | {head} |", "|---" * (1 + 2 * len(backends)) + "|"]

    def cells(names):
        return " | ".join(f"{cases[n].envelope['mu_p']:.4f} | {cases[n].envelope['intercept_nN']:.4g}"
                          for n in names)

    none = cells(["no tangential law (jittered)"] * len(backends))
    lines.append(f"| none (pair_style table on both) | {none} |")
    lines.append(f"| spring k_t = {spring_kt:g} nN/um, no limit | "
                 f"{cells([f'spring k_t = {spring_kt:g} nN/um, no limit, {b}' for b in backends])} |")
    lines.append("| Coulomb, each backend's calibrated mu_s | "
                 + cells([f"Coulomb mu_s = {calibrations[b].mu_s:.3f} (calibrated), {b}" for b in backends])
                 + " |")
    for row in equal_rows:
        lines.append(f"| Coulomb mu_s = {row['mu_s']:g} (both) | "
                     + " | ".join(f"{row[f'{b}_mu_p']:.4f} | {row[f'{b}_intercept_nN']:.4g}"
                                  for b in backends) + " |")
    return lines


def rate_check_report_lines(summary: dict, figure, out_dir) -> list[str]:
    """report.md of an oedometer rate check: per stage the void ratio as planned and rerun
    alone at half the rate and near it, the rate effect and the near-rate difference, K0 of
    all three, and the verdict."""
    tol, half, near = summary["tolerance"], summary["half_rate"], summary["near_rate"]
    verdict = ("every stage passed" if summary["passed"] else "; ".join(
        f"stages {', '.join(map(str, summary[key]))} {word}"
        for key, word in (("failing_stages", "FAILED"), ("unresolved_stages", "unresolved"))
        if summary[key]))
    unstable = summary["unstable_stages"]
    lines = ["# clayflow oedometer rate check", "",
             "The stages at the planned rates (`rate-1/`), then each stage twice more, alone, "
             "from the state the stage before ended in there, on one rank, at "
             f"{half:g} x its lid rate cap and the servo gain (`rate-0.5/stage-<k>/`) and at "
             f"{near:g} x (`rate-0.98/stage-<k>/`). The **rate effect** is |e_half - e_near| "
             "/ (1 + e_near): the two reruns start from one file and differ only in the rate. "
             "The **near-rate difference** |e_near - e| / (1 + e) is what the restart (a "
             "tangential law's springs are not in the data file) and a 2 % change of rate do. "
             "A stage passes when all three reached equilibrium "
             f"and the rate effect is at most {tol:g}; it is unresolved when the near-rate "
             f"difference is larger than {tol:g} too (the stage's end state moves by more than "
             "the tolerance for any small change of its path, so no rate check resolves a rate "
             "effect at that tolerance): " + verdict + ".", "",
             ("Every stage's e holds within the tolerance at the near rate." if not unstable
              else f"Stages {', '.join(map(str, unstable))} move by more than {tol:g} at the "
                   "near rate: their e is uncertain by that much whatever the rate."), "",
             "| stage | branch | target kPa | e | e half rate | e near rate | rate effect | "
             "near-rate difference | K0 walls | half rate | near rate | K0 virial | half rate "
             "| near rate | steps | half rate | near rate | I | half rate | verdict |",
             "|" + "---|" * 20]
    for r in summary["rows"]:
        lines.append(
            f"| {r['stage']} | {r['branch']} | {r['target_kPa']:g} | {r['void_ratio']:.4f} | "
            f"{r['void_ratio_half_rate']:.4f} | {r['void_ratio_near_rate']:.4f} | "
            f"{r['rate_effect']:.2e} | {r['near_rate_difference']:.2e} | "
            + " | ".join(_fmt(r[f"K0_{source}{run}"]) for source in ("walls", "virial")
                         for run in ("", "_half_rate", "_near_rate"))
            + f" | {r['steps']} | {r['steps_half_rate']} | {r['steps_near_rate']} | "
            f"{_fmt(r['inertial_number'])} | {_fmt(r['inertial_number_half_rate'])} | "
            f"{r['verdict'] if r['passed'] else r['verdict'].upper()} |")
    for run in ("half_rate", "near_rate"):
        lines += [f"- stage {r['stage']} at the {run.replace('_', ' ')} stopped: "
                  f"{r[f'failure_{run}']}" for r in summary["rows"] if r.get(f"failure_{run}")]
    lines += ["", f"![rate check]({Path(figure).relative_to(out_dir)})", ""]
    return lines


def coarse_report_lines(out_dir: Path, result: dict, figures=()) -> list[str]:
    """The report of ``calibrate coarse``: spheres, errors per interaction, laws, costs."""
    s = result["spheres"]
    lines = [f"# Coarse platelets, factor {result['factor']:g}", "",
             f"Spacing {s['fine']['spacing_um']:g} -> {s['coarse']['spacing_um']:.4g} um; spheres "
             f"(small / big platelet, rim of the small one): fine {s['fine']['small']} / "
             f"{s['fine']['big']} ({s['fine']['small_edge']}), coarse {s['coarse']['small']} / "
             f"{s['coarse']['big']} ({s['coarse']['small_edge']}).", "",
             "Errors: max |mean - target| / max |target| outside the contact branch; target = the "
             "fine platelets' mean over the fitted cases; fine floor = the fine platelets' own "
             "mean over the held-out cases against it; held out = the coarse laws together on "
             "the held-out cases (the one judged); spread = the largest difference between cases.",
             "Pairs at contact: sphere pairs in the neighbour list (cutoff + skin) between the "
             "two platelets at the closest separation of the scans (h = 0), mean over the "
             "held-out cases.",
             "", "| interaction | fine floor | coarse fitted | coarse held out (own calibration) "
             "| coarse held out, laws together | tolerance | spread fine / coarse | within "
             "| pairs at contact fine / coarse |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, e in result["interactions"].items():
        lines.append(f"| {name} | {e['fine_floor']:.3g} | {e['fitted']:.3g} | "
                     f"{e['held_out_calibration']:.3g} | {e['held_out']:.3g} | {e['tolerance']:g} | "
                     f"{e['spread_fine']:.3g} / {e['spread_coarse']:.3g} | "
                     f"{'yes' if e['within'] else 'no'} | {e['contact_pairs_fine']:.0f} / "
                     f"{e['contact_pairs_coarse']:.0f} |")
    lines += ["", "Coarse laws (r_um, force_nN; `--law`, `--edge-face-law`, `--edge-edge-law`): "
              + ", ".join(f"`{Path(p).name}`" for p in result["laws"].values()), ""]
    cost = result.get("cost") or {}
    if cost:
        lines += ["Cost per platelet-step: the same assembly of fine and of coarse platelets, "
                  "compressed isotropically for the same simulated time (LAMMPS loop time, one "
                  "rank; pairs: sphere pairs within the cutoff between platelets at the end).", "",
                  "| platelets | spheres / platelet | pairs / platelet | timestep (us) | "
                  "us per platelet-step | us per platelet per simulated us | CPU use (%) |",
                  "|---|---|---|---|---|---|---|"]
        for name in ("fine", "coarse"):
            c = cost[name]
            lines.append(f"| {name} | {c['spheres_per_platelet']:.1f} | {c['pairs_per_platelet']:.1f} | "
                         f"{c['timestep_us']:.3g} | {c['us_per_platelet_step']:.3g} | "
                         f"{c['us_per_platelet_per_us']:.4g} | {_fmt(c.get('cpu_percent'))} |")
        r = cost["ratio"]
        lines += ["", "Fine / coarse: " + ", ".join(f"{k.replace('_', ' ')} {v:.2f}x" for k, v in r.items()), ""]
    friction = result.get("friction") or {}
    if friction:
        lines += ["Friction: the same shear (loads, travel, Coulomb law) of fine and of coarse "
                  "platelets with the coarse laws; recalibrated: the coarse mu_s for the fine mu_p.",
                  "", "| platelets | mu_s | mu_p | strength at zero load (nN) |", "|---|---|---|---|"]
        for name, f in friction.items():
            lines.append(f"| {name} | {f['mu_s']:.4g} | {f['mu_p']:.4f} +- {f['mu_p_std_error']:.4f} | "
                         f"{f['strength_nN']:.4g} |" if "mu_p" in f else f"| {name} | {f['message']} | | |")
        lines.append("")
    lines += [f"Result: {result['message']}", ""] + figure_links(out_dir, figures)
    return lines
