"""The paper study (``clayflow reproduce``): Fig. 5 (approach), Fig. 6b/8 (shear, friction),
and the methods behind them (speed against accuracy, where methods fail).

Approach: the same scene with the regular lattice (jitter 0), the paper's jitter (0.4) and, as
extensions, a stronger jitter (0.8) and Poisson disks (no lattice order at the same density),
12 rotations each. The paper's finding is reproduced when the jittered curves collapse:
spreads of zero-force separation and peak attraction across rotations at least 2x smaller than
the lattice's. Why 0.8: the residual lattice order after uniform jitter j is
sinc(G_u j l/2) sinc(G_v j l/2) per platelet (about 0.7 at 0.4, 0.13 at 0.8); see
benchmarks/results/jitter_sweep.md.

Shear: envelopes with no tangential law (jittered and lattice) and with an unlimited linear
spring (Fig. 6b); then the sphere mu_s that gives mu_p = 0.2 (Fig. 8b, 8c). The paper's
tangential cases run on both backends side by side, the same scene and loads: the granular
mapping (tangential forces only in contact) and the clayflow/table plugin (the paper's law
over the whole range). With no tangential law both are ``pair_style table``: one run serves
both, and it is the calibrations' anchor (mu_s = 0): the envelope without a tangential law is
the granular calibration's anchor iterate. Both calibrations then try the same first guess,
so that iterate compares the backends at equal mu_s: the difference is the friction of the
law's repulsive barrier, which granular misses (docs/tangential.md). Each shear case runs its
planned travel (two sphere spacings for Coulomb and no tangential law; 0.1 um for the unlimited
spring, whose strength grows with the travel). Without a C++ compiler the plugin column is
left out, with the reason.

Methods: a compact tradeoff chart (error against cost of the approach's method choices) and
the stability map (:mod:`clayflow.campaigns.tradeoff`). The runs use the recommended settings (each
protocol's plan: static scans, cropped fixed platelets, timesteps from the stiffest mode);
``paper_settings`` restores the paper-faithful dynamic ones (20 000 steps of 1e-4 us, whole
platelets).

Independent runs go to a pool of worker processes (``jobs``, default 2 on this 2-core
machine); each run keeps its own run folder under ``out_dir``.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

from clayflow.analysis import ApproachAnalysis
from clayflow.campaigns.calibrate import calibrate_friction
from clayflow.geometry import PlateletSpec
from clayflow.laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM, TangentialLaw
from clayflow.laws.tangential import PAPER_MU_S
from clayflow.present.figures import approach_figure, envelope_figure, shear_curves_figure
from clayflow.protocols.pair.approach import ApproachProtocol
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.present.report import (approach_report_lines, friction_study_text,
                                     methods_report_lines, shear_report_lines, study_report_lines,
                                     write_report)
from clayflow.store import write_json
from clayflow.campaigns.folder import campaign_folder
from clayflow.campaigns.progress import run_in_workers
from clayflow.protocols.backend import plugin_unavailable
from clayflow.protocols.runner import analyse, read_results, run as run_protocol

PAPER_JITTER = 0.4
STRONG_JITTER = 0.8
TARGET_MU_P = 0.2
SPRING_KT = 1.0  # nN/um: the unlimited spring of Fig. 6b (mu_p grows with k_t, see docs)
COULOMB_KT = DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM  # "suitably high" for Fig. 8
#: iterates a friction calibration usually takes (the anchor at mu_s = 0, the first guess and
#: one secant step: for the progress estimate only)
CALIBRATION_ITERATES_EXPECTED = 3
TANGENTIAL_BACKENDS = ("granular", "plugin")


#: (name, arrangement, jitter) of the Fig. 5 panels
ARRANGEMENTS = (("lattice", "jitter", 0.0), (f"jitter-{PAPER_JITTER:g}", "jitter", PAPER_JITTER),
                (f"jitter-{STRONG_JITTER:g}", "jitter", STRONG_JITTER),
                ("poisson-disk", "poisson-disk", PAPER_JITTER))
#: the compact tradeoff of the report: the reference is a dense static scan, the quasi-static
#: limit of a case without registry (jitter 0.8, 30 deg: docs/speed.md)
TRADEOFF_REFERENCE = {"method": "static", "scan_points": 400, "crop": False}
TRADEOFF_SETTINGS = [{"method": "static"}, {"method": "static", "scan_points": 40},
                     {"method": "static", "scan_points": 80}, {"method": "static", "crop": False},
                     {"method": "static", "table_points": 1000}, {"method": "dynamic"},
                     {"method": "dynamic", "velocity_factor": 0.5},
                     {"method": "dynamic", "velocity_factor": 2.0},
                     {"method": "dynamic", "crop": False}]


def arrangement_protocols(base, arrangements=ARRANGEMENTS) -> dict:
    """One protocol per arrangement, by name ('lattice', 'jitter-0.4', ...)."""
    return {name: replace(base, big=replace(base.big, arrangement=kind, jitter=j),
                          small=replace(base.small, arrangement=kind, jitter=j))
            for name, kind, j in arrangements}


def paper_settings(protocol):
    """The paper-faithful dynamic settings of the first study: a 20 000-step drive of 1e-4 us
    with whole platelets (approach), 3000 + 20 000 steps (shear)."""
    if isinstance(protocol, ApproachProtocol):
        return replace(protocol, method="dynamic", crop=False, timestep_us=1e-4, n_steps=20000,
                       sample_every=100, dump_every=400)
    return replace(protocol, crop=False, timestep_us=1e-4, settle_steps=3000, shear_steps=20000,
                   sample_every=100)


def quick_protocols() -> tuple[ApproachProtocol, ShearProtocol]:
    """A small scene for trying things in a minute or two (noisier than the default scene)."""
    approach = ApproachProtocol()
    approach = replace(approach, big=replace(approach.big, diameter_um=0.6),
                       small=replace(approach.small, diameter_um=0.3),
                       rotations_deg=tuple(15.0 * k for k in range(0, 12, 2)), n_steps=8000,
                       dump_every=200, sample_every=50)
    shear = ShearProtocol(big=PlateletSpec(diameter_um=0.6, seed=1),
                          small=PlateletSpec(diameter_um=0.2, seed=2), loads_nN=(0.0, 1.0, 2.0),
                          shear_travel_um=0.03, shear_steps=4000, settle_steps=2000, sample_every=50)
    return approach, shear


def _run_job(protocol, run_dir: Path, overwrite: bool, say):
    return run_protocol(protocol, run_dir, overwrite=overwrite, progress=say).analysis


def _calibrate_job(protocol, run_dir: Path, overwrite: bool, say):
    return calibrate_friction(protocol, TARGET_MU_P, run_dir, progress=say, overwrite=overwrite,
                              case_progress=say)


def _tradeoff_job(protocol, run_dir: Path, overwrite: bool, say):
    from clayflow.campaigns.tradeoff.charts import tradeoff_chart

    return tradeoff_chart(protocol, run_dir, TRADEOFF_SETTINGS, TRADEOFF_REFERENCE, progress=say,
                          overwrite=overwrite)


def _stability_job(protocol, run_dir: Path, overwrite: bool, say):
    from clayflow.campaigns.tradeoff.charts import stability_map
    from clayflow.campaigns.tradeoff.stability import small_load_scene, small_strain_scenes

    return stability_map(small_load_scene(), small_strain_scenes(), run_dir,
                         velocity_factors=(1.0, 4.0, 16.0), step_factors=(0.25, 1.0),
                         progress=say, overwrite=overwrite)


def _job(job, protocol, run_dir: Path, overwrite: bool, say):
    return job(protocol, run_dir, overwrite, say)


def _expected_cases(job, protocol) -> int:
    """Cases a task is expected to run (its progress lines count them): a run's own, a
    calibration's loads x CALIBRATION_ITERATES_EXPECTED; sweeps and maps run quietly (0)."""
    if job is _run_job:
        return len(protocol.case_tags())
    if job is _calibrate_job:
        return CALIBRATION_ITERATES_EXPECTED * len(protocol.case_tags())
    return 0


def reproduce(out_dir, approach: ApproachProtocol | None = None, shear: ShearProtocol | None = None,
              arrangements=ARRANGEMENTS, with_shear: bool = True, with_approach: bool = True,
              with_methods: bool = True, paper: bool = False, jobs: int = 2,
              overwrite: bool = False) -> dict:
    """Run the whole study into ``out_dir`` and write its summary, figures and report.

    ``paper``: the paper-faithful dynamic settings (:func:`paper_settings`) instead of each
    protocol's recommended plan. The study's folder is a campaign folder (statepoint, status,
    lock): rerunning the same study resumes it, each of its runs keeping what it finished.
    """
    base = approach or ApproachProtocol()
    inputs = {"approach": base.to_dict() if with_approach else None,
              "shear": (shear or ShearProtocol()).to_dict() if with_shear else None,
              "arrangements": [list(x) for x in arrangements],
              "with_methods": with_methods, "paper": paper}
    with campaign_folder(out_dir, "reproduce", inputs, overwrite=overwrite):
        return _reproduce(Path(out_dir), base, shear, arrangements, with_shear, with_approach,
                          with_methods, paper, jobs, overwrite)


def _reproduce(out_dir: Path, base, shear, arrangements, with_shear, with_approach,
               with_methods, paper, jobs, overwrite) -> dict:
    panels = arrangement_protocols(paper_settings(base) if paper else base, arrangements) \
        if with_approach else {}
    tasks = {f"approach/{n}": (_run_job, p) for n, p in panels.items()}
    if with_methods:
        cheap = replace(base, big=replace(base.big, jitter=STRONG_JITTER),
                        small=replace(base.small, jitter=STRONG_JITTER), rotations_deg=(30.0,))
        tasks.update({"methods/tradeoff": (_tradeoff_job, cheap),
                      "methods/stability": (_stability_job, None)})
    backends = study_backends() if with_shear else ()
    if with_shear:
        shear = shear or ShearProtocol()
        shear = paper_settings(shear) if paper else shear
        lattice = replace(shear, big=replace(shear.big, jitter=0.0), small=replace(shear.small, jitter=0.0))
        tasks["shear/none-lattice"] = (_run_job, lattice)
        for b in backends:
            tasks[f"shear/spring-{b}"] = (_run_job, replace(
                shear, tangential=TangentialLaw("spring", SPRING_KT), tangential_backend=b))
            tasks[f"shear/calibrate-mu-{b}"] = (_calibrate_job, replace(
                shear, tangential=TangentialLaw("coulomb", COULOMB_KT, PAPER_MU_S), tangential_backend=b))
    for job, protocol in tasks.values():
        if job is _run_job:
            protocol.check()  # everything validated before anything starts
    started = time.perf_counter()
    # the calibrations are chains of runs: start them first so the other runs fill the pool
    order = sorted(tasks, key=lambda name: tasks[name][0] is not _calibrate_job)
    results = run_in_workers("reproduce", {name: (_job, *tasks[name], out_dir / name, overwrite)
                                           for name in order},
                             {name: _expected_cases(*tasks[name]) for name in tasks}, jobs)
    summary = {"wall_time_s": time.perf_counter() - started, "jobs": jobs,
               "settings": "paper-faithful dynamic" if paper else "recommended (each protocol's plan)"}
    if panels:
        summary["approach"] = _approach_part(out_dir, {n: results[f"approach/{n}"] for n in panels},
                                             panels)
    if with_shear:
        summary["shear"] = _shear_part(out_dir, results, shear, backends)
    if with_methods:
        summary["methods"] = _methods_part(out_dir, results["methods/tradeoff"],
                                           results["methods/stability"])
    parts = {part: summary[part].pop("report_lines")
             for part in ("approach", "shear", "methods") if part in summary}
    write_report(out_dir / "report.md", study_report_lines(summary, jobs, parts))
    write_json(out_dir / "summary.json", summary)
    return summary


def _approach_part(out_dir: Path, analyses: dict, protocols: dict) -> dict:
    figure = approach_figure({_title(protocols[n].small): a.curves for n, a in analyses.items()},
                             out_dir / "figures" / "fig5.png")
    verdicts = {n: compare(analyses["lattice"], analyses[n]) for n in analyses if n != "lattice"}
    lines = approach_report_lines(out_dir, next(iter(protocols.values())).to_dict(), analyses,
                                  [figure], extra="\n".join(f"- {n}: {v['text']}"
                                                            for n, v in verdicts.items()))
    return {"arrangements": {n: a.across for n, a in analyses.items()}, "verdicts": verdicts,
            "report_lines": lines}


def study_backends() -> tuple[str, ...]:
    """The tangential backends the study compares: both, or granular alone (said in one line)
    where the plugin cannot be built."""
    why = plugin_unavailable()
    if why:
        print(f"clayflow reproduce: the clayflow/table plugin cannot be built ({why}): the "
              "tangential cases run on the granular mapping only", file=sys.stderr)
        return ("granular",)
    return TANGENTIAL_BACKENDS


def _shear_part(out_dir: Path, results: dict, shear: ShearProtocol, backends) -> dict:
    calibrations = {b: results[f"shear/calibrate-mu-{b}"] for b in backends}
    calibrated = {b: read_results(c.best["run_dir"]) for b, c in calibrations.items()}
    anchor = calibrations[backends[0]].iterates[0]  # mu_s = 0: no tangential law
    cases = {"no tangential law (jittered)": analyse(anchor["run_dir"]),
             "no tangential law (lattice)": results["shear/none-lattice"]}
    for b in backends:
        cases[f"spring k_t = {SPRING_KT:g} nN/um, no limit, {b}"] = results[f"shear/spring-{b}"]
    for b in backends:
        cases[f"Coulomb mu_s = {calibrations[b].mu_s:.3f} (calibrated), {b}"] = calibrated[b]
    exact = backends[-1]  # the plugin where there is one: the paper's law exactly
    figures = [envelope_figure({n: a for n, a in cases.items() if not n.startswith("Coulomb")},
                               out_dir / "figures" / "fig6b.png"),
               shear_curves_figure(calibrated[exact].curves, out_dir / "figures" / "fig8b.png",
                                   title=f"mu_s = {calibrations[exact].mu_s:.3f} ({exact})"),
               envelope_figure({f"mu_s = {c.mu_s:.3f}, {b}": calibrated[b]
                                for b, c in calibrations.items()}, out_dir / "figures" / "fig8c.png")]
    ratios = {b: c.mu_p / c.mu_s for b, c in calibrations.items()}
    text = friction_study_text(calibrations, ratios, cases, backends, equal_mu_s(calibrations),
                               TARGET_MU_P, PAPER_MU_S, SPRING_KT)
    lines = shear_report_lines(out_dir, shear.to_dict(), cases, figures, extra=text)
    return {"envelopes": {name: a.envelope for name, a in cases.items()},
            "envelopes_steady": {name: a.envelope_steady for name, a in cases.items()},
            "backends": list(backends),
            "calibration": {b: c.to_dict() for b, c in calibrations.items()},
            "mu_p_over_mu_s": ratios, "equal_mu_s": equal_mu_s(calibrations), "text": text,
            "report_lines": lines}


def _methods_part(out_dir: Path, tradeoff: dict, stability: dict) -> dict:
    """The compact tradeoff chart and the stability map, with their report lines."""
    figures = [out_dir / "methods" / "tradeoff" / "tradeoff.png",
               out_dir / "methods" / "stability" / "timestep_map.png",
               out_dir / "methods" / "stability" / "drive_map.png"]
    return {"tradeoff": {k: v for k, v in tradeoff.items() if k != "points"},
            "stability": stability,
            "report_lines": methods_report_lines(out_dir, tradeoff, stability, figures)}


def equal_mu_s(calibrations: dict) -> list[dict]:
    """The backends at the mu_s > 0 values both calibrations ran (the first guess, which the
    shared anchor makes the same): mu_p and the strength at zero load per backend."""
    if len(calibrations) < 2:
        return []
    runs = [{round(it["mu_s"], 6): it for it in c.iterates} for c in calibrations.values()]
    common = sorted(mu for mu in set(runs[0]).intersection(*runs[1:]) if mu > 0)
    return [{"mu_s": mu, **{f"{b}_{key}": run[mu][key] for b, run in zip(calibrations, runs)
                            for key in ("mu_p", "intercept_nN")}} for mu in common]


def _title(spec) -> str:
    if spec.arrangement == "poisson-disk":
        return "Poisson disks (no lattice)"
    if spec.jitter == 0:
        return "regular lattice (jitter 0)"
    return f"jitter {spec.jitter:g}" + (" (paper)" if spec.jitter == PAPER_JITTER else "")


def compare(lattice: ApproachAnalysis, jittered: ApproachAnalysis) -> dict:
    """Is the paper's finding reproduced? Spread ratios lattice / jittered across rotations."""
    ratios = {}
    for key in ("zero_force_separation_um", "peak_attraction_nN"):
        lj, jj = lattice.across[key]["spread"], jittered.across[key]["spread"]
        ratios[key] = (lj / jj) if (lj is not None and jj) else None
    reproduced = all(r is not None and r > 2.0 for r in ratios.values())
    text = ("jittered curves collapse while lattice curves scatter: "
            + ("REPRODUCED" if reproduced else "NOT reproduced")
            + " (spread across rotations, lattice / jittered: "
            + ", ".join(f"{k} x{v:.1f}" if v is not None else f"{k} n/a" for k, v in ratios.items())
            + ")")
    return {"reproduced": reproduced, "spread_ratio_lattice_over_jittered": ratios, "text": text}
