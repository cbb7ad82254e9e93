"""Where methods fail: maps over the knobs that break them.

- :func:`timestep_map`: load-controlled approaches at timesteps that are fractions of the
  *predicted* critical timestep (:mod:`clayflow.protocols.timestep`), for several contact
  stiffnesses. Each run is stable, unsettled (it ends far from carrying its load) or blows up
  (NaN, lost atoms, spheres inside the table: the runner and the engine say which). The
  measured critical fraction is bracketed by bisection between the largest stable and the
  smallest failing fraction; 1.0 means the prediction is exact.
- :func:`load_rate_map`: load control at ramp rates (step counts) around the planned one: the
  lag of the interaction force behind the load and the jumps over unstable branches.
The strain-controlled drive speed map (curve error against a slow reference) is a sweep of
``velocity_factor`` (:func:`clayflow.campaigns.tradeoff.sweep.run_sweep`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from clayflow.analysis.forces import read_forces_dat
from clayflow.errors import ClayflowError, RunFolderError, SimulationError
from clayflow.protocols.runner import run as run_protocol

#: a load-controlled run that ends with |F - load| above this fraction of the load is unsettled
UNSETTLED_FRACTION = 0.1


@dataclass
class TimestepRun:
    """One run of the timestep map."""

    stiffness_nN_per_um: float
    fraction: float  # of the predicted critical timestep
    timestep_us: float
    predicted_critical_us: float
    outcome: str  # stable | unsettled | blew up
    cause: str = ""


def timestep_map(base, stiffnesses_nN_per_um, fractions, out_dir, bisections: int = 3,
                 progress=None, overwrite: bool = False) -> tuple[list[TimestepRun], dict]:
    """Run ``base`` (a load-controlled approach) at each contact stiffness x timestep fraction;
    then bisect the stable/failing boundary. Returns (runs, {stiffness: measured fraction}).

    ``base.law`` must be a barrier-well law (its contact stiffness is what varies). A trial
    folder already holding the same trial is kept (its outcome read again); ``overwrite``
    replaces trial folders holding other inputs.
    """
    say = progress or (lambda text: None)
    runs, measured = [], {}
    for k in stiffnesses_nN_per_um:
        protocol = replace(base, law=replace(base.law, contact_stiffness_nN_per_um=float(k)),
                           timestep_us=None, timestep_limit=math.inf)
        critical = protocol.plan.timestep["critical_timestep_us"]
        done = {}
        for f in fractions:
            done[f] = _run_at(protocol, k, f, critical, Path(out_dir) / f"k{k:g}_f{f:.4f}",
                              overwrite)
            say(f"k = {k:g} nN/um, dt = {f:g} x predicted: {done[f].outcome} {done[f].cause}")
        for _ in range(bisections):
            stable = [f for f, r in done.items() if r.outcome == "stable"]
            failing = [f for f, r in done.items() if r.outcome != "stable" and f > max(stable, default=0)]
            if not stable or not failing:
                break
            f = 0.5 * (max(stable) + min(failing))
            done[f] = _run_at(protocol, k, f, critical, Path(out_dir) / f"k{k:g}_f{f:.4f}",
                              overwrite)
            say(f"k = {k:g} nN/um, dt = {f:.4g} x predicted: {done[f].outcome} {done[f].cause}")
        stable = [f for f, r in done.items() if r.outcome == "stable"]
        failing = [f for f, r in done.items() if r.outcome != "stable" and f > max(stable, default=0)]
        measured[float(k)] = {"largest_stable": max(stable, default=math.nan),
                              "smallest_failing": min(failing, default=math.nan),
                              "predicted_critical_us": critical}
        runs += [done[f] for f in sorted(done)]
    return runs, measured


def _run_at(protocol, k: float, fraction: float, critical: float, run_dir: Path,
            overwrite: bool = False) -> TimestepRun:
    run = TimestepRun(stiffness_nN_per_um=float(k), fraction=float(fraction),
                      timestep_us=fraction * critical, predicted_critical_us=critical, outcome="stable")
    trial = replace(protocol, timestep_us=fraction * critical,
                    n_steps=max(int(round(protocol.plan.n_steps / fraction)), 10))
    try:
        run_protocol(trial, run_dir, overwrite=overwrite, progress=lambda line: None,
                     analyse=False)
    except RunFolderError:
        raise  # the folder, not the method: a trial folder holding other inputs
    except SimulationError as exc:
        run.outcome, run.cause = "blew up", exc.cause
        return run
    except ClayflowError as exc:
        run.outcome, run.cause = "blew up", str(exc).split(";")[0]
        return run
    data = read_forces_dat(next(Path(run_dir, "raw").glob("*/forces.dat")))
    tail = data["step"] >= 0.9 * data["step"].max()
    load = data["applied_force_nN"][tail]
    miss = np.abs(data["normal_force_nN"][tail] - load).max() / max(np.abs(load).max(), 1e-300)
    if miss > UNSETTLED_FRACTION:
        run.outcome, run.cause = "unsettled", f"ends {miss:.2g} of the load away from it"
    return run


def load_rate_map(base, step_factors, out_dir, progress=None, overwrite: bool = False) -> list[dict]:
    """Load-controlled approaches with n_steps = factor x the planned number.

    Per run: the lag of the interaction force behind the load, |F - load| / load range, as its
    median over the run and over the last 10 % of the steps (the largest lag is the jump over
    an unstable branch, which load control cannot follow at any rate, so it is kept apart as
    ``max_lag``), and the flags the analysis raised.
    """
    say = progress or (lambda text: None)
    rows = []
    for factor in step_factors:
        trial = replace(base, n_steps=max(int(round(base.plan.n_steps * factor)), 10))
        run_dir = Path(out_dir) / f"steps_x{factor:g}"
        analysis = run_protocol(trial, run_dir, overwrite=overwrite, progress=lambda line: None,
                                figures=False).analysis
        kinds = sorted({f.kind for f in analysis.flags})
        median, end, largest = [], [], []
        for rows_case in analysis.curves.values():
            f = np.array([r["normal_force_nN"] for r in rows_case])
            load = np.array([r["applied_force_nN"] for r in rows_case])
            lag = np.abs(f - load) / max(float(np.ptp(load)), 1e-300)
            median.append(float(np.median(lag)))
            end.append(float(lag[-max(len(lag) // 10, 1):].max()))
            largest.append(float(lag.max()))
        rows.append({"step_factor": factor, "n_steps": trial.plan.n_steps, "median_lag": max(median),
                     "end_lag": max(end), "max_lag": max(largest), "flags": ",".join(kinds)})
        say(f"load ramp over {trial.plan.n_steps} steps: lag {max(median):.3g} (median), "
            f"{max(end):.3g} (end), {max(largest):.3g} (largest) of the load range, "
            f"flags {kinds or 'none'}")
    return rows


def small_load_scene():
    """The timestep map's scene: 0.6 and 0.3 um platelets, jitter 0.8, a load ramp to 5 nN
    (through the barrier and the well onto the contact branch)."""
    from clayflow.geometry import PlateletSpec
    from clayflow.protocols.pair.approach import ApproachProtocol

    return ApproachProtocol(big=PlateletSpec(0.6, seed=1, jitter=0.8),
                            small=PlateletSpec(0.3, seed=2, jitter=0.8), rotations_deg=(0.0,),
                            control="load", load_start_nN=0.0, load_end_nN=5.0)


def small_strain_scenes() -> dict:
    """The drive-speed map's scenes: 0.6 and 0.3 um platelets at rotation 0, dynamic strain
    control: the aligned regular lattice (registry sensitive: the free platelet's in-plane
    motion matters most) and jitter 0.8 (registry insensitive)."""
    from clayflow.geometry import PlateletSpec
    from clayflow.protocols.pair.approach import ApproachProtocol

    return {name: ApproachProtocol(big=PlateletSpec(0.6, seed=1, jitter=jitter),
                                   small=PlateletSpec(0.3, seed=2, jitter=jitter),
                                   rotations_deg=(0.0,), method="dynamic")
            for name, jitter in (("aligned lattice", 0.0), ("jitter 0.8", 0.8))}
