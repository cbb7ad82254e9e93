"""The paper study: regular lattice vs jittered platelets, approached at 12 rotations (Fig. 5).

``reproduce_fig5`` runs the approach protocol on the same scene with the regular lattice
(jitter 0), the paper's jitter (0.4) and, as an extension, a stronger jitter (0.8), each in
its own run folder, then writes a study-level figure, ``summary.json`` and ``report.md``. The
paper's finding is reproduced when the jittered curves collapse (spread of zero-force
separation and peak attraction across rotations at least 2x smaller than the lattice's).
Why 0.8: the residual lattice order after uniform jitter j is sinc(G_u j l/2) sinc(G_v j l/2)
per platelet (about 0.7 at 0.4, 0.13 at 0.8); see benchmarks/results/jitter_sweep.md.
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

PAPER_JITTER = 0.4
STRONG_JITTER = 0.8


def arrangement_protocols(base: ApproachProtocol,
                          jitters=(0.0, PAPER_JITTER, STRONG_JITTER)) -> dict[str, ApproachProtocol]:
    """One protocol per jitter, named 'lattice' (jitter 0) or 'jitter-<j>'."""
    out = {}
    for j in jitters:
        name = "lattice" if j == 0 else f"jitter-{j:g}"
        out[name] = replace(base, big=replace(base.big, jitter=j), small=replace(base.small, jitter=j))
    return out


def quick_protocol() -> ApproachProtocol:
    """A small scene (0.6 and 0.3 um platelets, 6 rotations) for trying things in a minute.

    Its small platelets have few spheres: curves are noisier than the default scene's.
    """
    base = ApproachProtocol()
    return replace(base, big=replace(base.big, diameter_um=0.6), small=replace(base.small, diameter_um=0.3),
                   rotations_deg=tuple(15.0 * k for k in range(0, 12, 2)), n_steps=8000,
                   dump_every=200, sample_every=50)


def reproduce_fig5(out_dir, base: ApproachProtocol | None = None,
                   jitters=(0.0, PAPER_JITTER, STRONG_JITTER), overwrite: bool = False,
                   progress=None) -> dict:
    """Run every arrangement into ``out_dir/<name>/`` and compare each jitter with the lattice."""
    out_dir = Path(out_dir)
    protocols = arrangement_protocols(base or ApproachProtocol(), jitters)
    for protocol in protocols.values():
        protocol.check()  # all validated before any starts
    analyses: dict[str, ApproachAnalysis] = {}
    timings = {}
    for name, protocol in protocols.items():
        started = time.perf_counter()
        result = protocol.run(out_dir / name, overwrite=overwrite, progress=progress)
        timings[name] = time.perf_counter() - started
        analyses[name] = result.analysis
    figure = approach_figure({_title(protocols[n].small.jitter): a.curves for n, a in analyses.items()},
                             out_dir / "figures" / "fig5.png")
    verdicts = {name: compare(analyses["lattice"], analyses[name])
                for name in analyses if name != "lattice"}
    summary = {"arrangements": {n: a.across for n, a in analyses.items()},
               "verdicts": verdicts, "wall_time_s": timings,
               "runs": {n: str(out_dir / n) for n in protocols}}
    write_json(out_dir / "summary.json", summary)
    for a in analyses.values():
        a.figures = [figure]
    write_approach_report(out_dir, next(iter(protocols.values())).to_dict(), analyses, [figure],
                          extra="\n".join(f"- {n}: {v['text']}" for n, v in verdicts.items()))
    return summary


def _title(jitter: float) -> str:
    if jitter == 0:
        return "regular lattice (jitter 0)"
    return f"jitter {jitter:g}" + (" (paper)" if jitter == PAPER_JITTER else "")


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
