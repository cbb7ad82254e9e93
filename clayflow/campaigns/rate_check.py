"""The rate check of an oedometer: each stage again at half the rate, and at 0.98 x the rate,
from the same state.

A stage is quasi-static when the state it ends in does not depend on how fast it was loaded.
``rate_check`` runs the oedometer's stages at the planned rates (``rate-1/``), then each stage
k twice more on its own from the state stage k - 1 ended in (``raw/stage<k-1>.data`` of
``rate-1/``, or ``stage<k-1>.restart`` with a tangential law's springs; the lid where it was;
stage 0 from the oedometer's own start), on one rank each,
with its lid rate cap and the servo gain x 0.5 (``rate-0.5/stage-<k>/``) and x 0.98
(``rate-0.98/stage-<k>/``). The two reruns start from one file and differ only in the rate:
|e_half - e_0.98| / (1 + e_0.98) is the stage's **rate effect**. |e_0.98 - e| / (1 + e), the
**near-rate difference**, is what a 2 % change of rate does: a stage rerun alone at the
planned rates ends where the planned run did (measured: to 1e-10 in e, frictionless, 60
platelets, 2 ranks against 1; with friction, from the restart file that keeps the springs, to
the last digit written), and a stage whose bed collapses can end elsewhere for any small
change of its path; when that already moves e by more than the tolerance, no rate check
resolves a rate effect at that tolerance (:func:`clayflow.analysis.oedometer.rate_check_rows`
gives the verdicts). Starting every
rerun from the planned run's state keeps the path out of the comparison: a small bed that
collapses one stage earlier at one rate would carry that into every later stage of a second
whole schedule. The planned run goes on ``nprocs`` MPI ranks; the reruns go to worker
processes (``jobs``; each one LAMMPS rank). Writes ``rate_check.csv``, ``rate_check.json``,
``report.md`` and ``figures/rate_check.png`` in the campaign folder.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from clayflow.analysis.oedometer import RATE_CHECK_COLUMNS, rate_check_rows
from clayflow.campaigns.folder import campaign_folder
from clayflow.campaigns.progress import run_in_workers
from clayflow.errors import ParameterError, SimulationError
from clayflow.present.assembly_figures import rate_check_figure
from clayflow.present.report import rate_check_report_lines
from clayflow.protocols.assembly.oedometer import RATE_CHECK_TOLERANCE, OedometerStages
from clayflow.protocols.runner import run as run_protocol
from clayflow.store import write_csv, write_json, write_text

#: the slower run's rates (caps and gain) relative to the planned ones
HALF_RATE = 0.5
#: the control's: a change of rate 1/25 of the half rate's (a rerun at 1.0 reproduces the
#: planned stage, so a control needs some change)
NEAR_RATE = 0.98
#: the reruns of every stage: folder -> rates relative to the planned ones
RERUNS = {"rate-0.5": HALF_RATE, "rate-0.98": NEAR_RATE}


def _stages(protocol, out_dir, overwrite, say, nprocs=1) -> list[dict]:
    return run_protocol(protocol, out_dir, overwrite=overwrite, progress=say,
                        nprocs=nprocs).analysis.stages


def _stage_alone(protocol, out_dir, overwrite, say) -> list[dict]:
    """A rerun stage's row; a stage that fails (platelets pushed through each other, say) is a
    stage that failed the check, with its cause, not the end of the campaign."""
    try:
        return _stages(protocol, out_dir, overwrite, say)
    except SimulationError as exc:
        return [{"target_kPa": protocol.stresses_kPa[0], "sigma_v_kPa": math.nan,
                 "void_ratio": math.nan, "equilibrium": False, "K0_walls": None,
                 "K0_virial": None, "steps": None, "inertial_number": None,
                 "failure": exc.cause}]


def stage_alone(protocol: OedometerStages, planned_dir, k: int,
                rate: float = HALF_RATE) -> OedometerStages:
    """Stage ``k`` of ``protocol`` alone at ``rate`` x its rates, from the state stage k - 1 of
    the planned run in ``planned_dir`` ended in (stage 0: from the protocol's own start)."""
    start = (dict(source=str(planned_dir), start_stage=k - 1) if k
             else dict(source=protocol.source, start_stage=protocol.start_stage))
    return replace(protocol, stresses_kPa=(protocol.stresses_kPa[k],), n_steps=0,  # 0: set anew
                   rate_scale=protocol.rate_scale * rate, **start)


def rate_check(protocol: OedometerStages, out_dir, tolerance: float = RATE_CHECK_TOLERANCE,
               jobs: int = 2, overwrite: bool = False, progress=print, nprocs: int = 1) -> dict:
    """Run ``protocol`` (on ``nprocs`` ranks), each of its stages at half the rate and at 0.98 x
    the rate (in ``jobs`` one-rank workers) into ``out_dir`` (campaign folder), and
    compare them stage by stage; returns the summary (rows, passed, stages by verdict)."""
    if not isinstance(protocol, OedometerStages):
        raise ParameterError("protocol", type(protocol).__name__, "an OedometerStages protocol")
    if not 0.0 < tolerance < 1.0:
        raise ParameterError("tolerance", tolerance, "a volumetric strain in (0, 1)")
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ParameterError("jobs", jobs, "an integer >= 1")
    protocol.check()
    out = Path(out_dir)
    inputs = {"protocol": protocol.to_dict(), "half_rate": HALF_RATE, "tolerance": tolerance}
    with campaign_folder(out, "rate-check", inputs, overwrite=overwrite):
        full = _stages(protocol, out / "rate-1", overwrite, progress, nprocs)
        # the slow reruns first, so the workers finish together
        tasks = {f"{name}/stage-{k}": (_stage_alone, stage_alone(protocol, out / "rate-1", k, rate),
                                       out / name / f"stage-{k}", overwrite)
                 for name, rate in RERUNS.items() for k in range(len(full))}
        found = run_in_workers("rate check", tasks, {t: 1 for t in tasks}, jobs)
        again = {name: [{**found[f"{name}/stage-{k}"][0], "stage": k, "branch": full[k]["branch"]}
                        for k in range(len(full))] for name in RERUNS}
        rows = rate_check_rows(full, again["rate-0.5"], again["rate-0.98"], tolerance)
        summary = {"tolerance": tolerance, "half_rate": HALF_RATE, "near_rate": NEAR_RATE,
                   "passed": all(r["passed"] for r in rows),
                   "failing_stages": [r["stage"] for r in rows if r["verdict"] == "failed"],
                   "unresolved_stages": [r["stage"] for r in rows if r["verdict"] == "unresolved"],
                   "unstable_stages": [r["stage"] for r in rows if not r["stable"]],
                   "rows": rows}
        write_csv(out / "rate_check.csv", RATE_CHECK_COLUMNS, rows)
        write_json(out / "rate_check.json", summary)
        figure = rate_check_figure(full, again["rate-0.5"], again["rate-0.98"],
                                   out / "figures" / "rate_check.png")
        write_text(out / "report.md", "\n".join(rate_check_report_lines(summary, figure, out)))
    return summary
