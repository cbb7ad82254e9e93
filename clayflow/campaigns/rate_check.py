"""The rate check of an oedometer: the same stages at half the rate, side by side.

A stage is quasi-static when the state it ends in does not depend on how fast it was loaded.
``rate_check`` runs the oedometer's stages twice from the same start state, at the planned
rates (``rate-1/``) and with every lid rate cap and the servo gain halved (``rate-0.5/``),
each a run folder of its own, and compares them stage by stage
(:func:`clayflow.analysis.oedometer.rate_check_rows`): the difference of the void ratios as a
volumetric strain, |e - e_half| / (1 + e), against ``tolerance``, and K0 beside it. Both runs
go to worker processes at once (``jobs``; each is one LAMMPS rank). Writes
``rate_check.csv``, ``rate_check.json``, ``report.md`` and ``figures/rate_check.png`` in the
campaign folder.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from clayflow.analysis.oedometer import RATE_CHECK_COLUMNS, rate_check_rows
from clayflow.campaigns.folder import campaign_folder
from clayflow.campaigns.progress import run_in_workers
from clayflow.errors import ParameterError
from clayflow.present.assembly_figures import rate_check_figure
from clayflow.present.report import rate_check_report_lines
from clayflow.protocols.assembly.oedometer import RATE_CHECK_TOLERANCE, OedometerStages
from clayflow.protocols.runner import run as run_protocol
from clayflow.store import write_csv, write_json, write_text

#: the slower run's rates (caps and gain) relative to the planned ones
HALF_RATE = 0.5


def _stages(protocol, out_dir, overwrite, say) -> list[dict]:
    return run_protocol(protocol, out_dir, overwrite=overwrite, progress=say).analysis.stages


def rate_check(protocol: OedometerStages, out_dir, tolerance: float = RATE_CHECK_TOLERANCE,
               jobs: int = 2, overwrite: bool = False) -> dict:
    """Run ``protocol`` and its half-rate twin into ``out_dir`` (campaign folder), compare
    them stage by stage; returns the summary (rows, passed, stages failing)."""
    if not isinstance(protocol, OedometerStages):
        raise ParameterError("protocol", type(protocol).__name__, "an OedometerStages protocol")
    if not 0.0 < tolerance < 1.0:
        raise ParameterError("tolerance", tolerance, "a volumetric strain in (0, 1)")
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ParameterError("jobs", jobs, "an integer >= 1")
    slow = replace(protocol, rate_scale=protocol.rate_scale * HALF_RATE)
    for p in (protocol, slow):
        p.check()
    out = Path(out_dir)
    inputs = {"protocol": protocol.to_dict(), "half_rate": HALF_RATE, "tolerance": tolerance}
    with campaign_folder(out, "rate-check", inputs, overwrite=overwrite):
        tasks = {"rate-1": (_stages, protocol, out / "rate-1", overwrite),
                 "rate-0.5": (_stages, slow, out / "rate-0.5", overwrite)}
        found = run_in_workers("rate check", tasks, {t: 1 for t in tasks}, jobs)
        rows = rate_check_rows(found["rate-1"], found["rate-0.5"], tolerance)
        failing = [r["stage"] for r in rows if not r["passed"]]
        summary = {"tolerance": tolerance, "half_rate": HALF_RATE, "passed": not failing,
                   "failing_stages": failing, "rows": rows}
        write_csv(out / "rate_check.csv", RATE_CHECK_COLUMNS, rows)
        write_json(out / "rate_check.json", summary)
        figure = rate_check_figure(found["rate-1"], found["rate-0.5"],
                                   out / "figures" / "rate_check.png")
        write_text(out / "report.md", "\n".join(rate_check_report_lines(summary, figure, out)))
    return summary
