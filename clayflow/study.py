"""The paper study: regular lattice vs jittered platelets, approached at 12 rotations (Fig. 5).

``reproduce_fig5`` runs the approach protocol twice on the same scene, once with the regular
lattice (jitter 0) and once jittered (paper: 0.4), each in its own run folder, then writes a
study-level figure, ``summary.json`` and ``report.md`` comparing the spread of the curves
across rotations. The paper's finding is reproduced when the jittered curves collapse (small
spread of zero-force separation and peak attraction) while the lattice curves scatter.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from .analysis import ApproachAnalysis
from .plots import approach_figure
from .protocols.approach import ApproachProtocol
from .report import write_approach_report
from .runfolder import write_json

ARRANGEMENTS = ("lattice", "jittered")


def arrangement_protocols(base: ApproachProtocol, jitter: float = 0.4) -> dict[str, ApproachProtocol]:
    """The lattice (jitter 0) and jittered versions of one protocol."""
    return {
        "lattice": replace(base, big=replace(base.big, jitter=0.0), small=replace(base.small, jitter=0.0)),
        "jittered": replace(base, big=replace(base.big, jitter=jitter),
                            small=replace(base.small, jitter=jitter)),
    }


def quick_protocol() -> ApproachProtocol:
    """A small scene (0.6 and 0.3 um platelets, 6 rotations) for trying things in a minute."""
    base = ApproachProtocol()
    return replace(base, big=replace(base.big, diameter_um=0.6), small=replace(base.small, diameter_um=0.3),
                   rotations_deg=tuple(15.0 * k for k in range(0, 12, 2)), n_steps=8000,
                   dump_every=200, sample_every=50)


def reproduce_fig5(out_dir, base: ApproachProtocol | None = None, jitter: float = 0.4,
                   overwrite: bool = False, progress=None) -> dict:
    """Run both arrangements into ``out_dir/<arrangement>/`` and compare them."""
    out_dir = Path(out_dir)
    base = base or ApproachProtocol()
    protocols = arrangement_protocols(base, jitter)
    for protocol in protocols.values():
        protocol.check()  # both validated before either starts
    analyses: dict[str, ApproachAnalysis] = {}
    timings = {}
    for name, protocol in protocols.items():
        started = time.perf_counter()
        result = protocol.run(out_dir / name, overwrite=overwrite, progress=progress)
        timings[name] = time.perf_counter() - started
        analyses[name] = result.analysis
    figure = approach_figure({f"{n} (jitter {protocols[n].small.jitter:g})": a.curves
                              for n, a in analyses.items()}, out_dir / "figures" / "fig5.png")
    verdict = compare(analyses)
    summary = {"arrangements": {n: a.across for n, a in analyses.items()},
               "verdict": verdict, "wall_time_s": timings,
               "runs": {n: str(out_dir / n) for n in protocols}}
    write_json(out_dir / "summary.json", summary)
    for a in analyses.values():
        a.figures = [figure]
    write_approach_report(out_dir, protocols["jittered"].to_dict(), analyses, [figure],
                          extra=verdict["text"])
    return summary


def compare(analyses: dict[str, ApproachAnalysis]) -> dict:
    """Is the paper's finding reproduced? Spread ratios lattice / jittered."""
    lat, jit = analyses["lattice"].across, analyses["jittered"].across
    ratios = {}
    for key in ("zero_force_separation_um", "peak_attraction_nN"):
        lj, jj = lat[key]["spread"], jit[key]["spread"]
        ratios[key] = (lj / jj) if (lj is not None and jj) else None
    reproduced = all(r is not None and r > 2.0 for r in ratios.values())
    text = ("Paper finding (jittered curves collapse, lattice curves scatter): "
            + ("REPRODUCED" if reproduced else "NOT reproduced")
            + "; spread across rotations, lattice / jittered: "
            + ", ".join(f"{k} x{v:.1f}" if v is not None else f"{k} n/a" for k, v in ratios.items()))
    return {"reproduced": reproduced, "spread_ratio_lattice_over_jittered": ratios, "text": text}
