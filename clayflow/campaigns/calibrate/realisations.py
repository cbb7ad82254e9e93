"""Friction calibration over platelet realisations: mu_s (and F_s0) with their spread, and the
mean judged on realisations the calibration never saw.

Every platelet of an assembly is a new realisation of its arrangement, so a sphere mu_s is
only as good as it is on platelets it was not fitted to. ``calibrate_friction_realisations``
calibrates each of N realisations (the same specs with other seeds) on its own, reports
mu_s as mean +- standard deviation (and the standard error of the mean), then runs the mean
mu_s (and F_s0) on held-out realisations and judges the tolerance there. Realisations and
held-out runs go to a pool of worker processes; each keeps its own folder.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from clayflow.campaigns.calibrate.friction import calibrate_friction
from clayflow.campaigns.calibrate.seeds import SEED_STRIDE, realisation  # noqa: F401 (SEED_STRIDE re-exported for this module's callers)
from clayflow.campaigns.folder import campaign_folder
from clayflow.campaigns.progress import run_in_workers
from clayflow.errors import CalibrationError, ParameterError
from clayflow.laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM, TangentialLaw
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.protocols.runner import run as run_protocol
from clayflow.store import write_csv, write_json

#: the columns of realisations.csv
COLUMNS = ["role", "index", "big_seed", "small_seed", "mu_s", "offset_nN", "mu_p",
           "mu_p_std_error", "strength_nN", "converged", "folder"]


@dataclass
class FrictionRealisations:
    """Per-realisation calibrations, their spread, and the held-out check of the mean."""

    target_mu_p: float
    tolerance: float
    rows: list = field(default_factory=list)  # COLUMNS, calibrated and held out
    mu_s_mean: float = math.nan
    mu_s_std: float = math.nan
    mu_s_std_error: float = math.nan
    offset_nN_mean: float = 0.0
    offset_nN_std: float = 0.0
    held_out_error: float = math.nan  # max |mu_p - target| over the held-out realisations
    passed: bool = False

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def calibrated(self) -> list[dict]:
        return [r for r in self.rows if r["role"] == "calibrated"]

    @property
    def held_out(self) -> list[dict]:
        return [r for r in self.rows if r["role"] == "held out"]


def _calibrate_one(protocol, target, out_dir, options, say) -> dict:
    try:
        result = calibrate_friction(protocol, target, out_dir, progress=say, case_progress=say,
                                    **options)
    except CalibrationError as exc:
        say(f"not calibrated: {exc}")
        return {"mu_s": math.nan, "offset_nN": math.nan, "mu_p": math.nan,
                "mu_p_std_error": math.nan, "strength_nN": math.nan, "converged": False}
    return {"mu_s": result.mu_s, "offset_nN": result.offset_nN, "mu_p": result.mu_p,
            "mu_p_std_error": result.mu_p_std_error, "strength_nN": result.strength_nN,
            "converged": result.converged}


def _run_one(protocol, target, out_dir, options, say) -> dict:
    analysis = run_protocol(protocol, out_dir, overwrite=options.get("overwrite", False),
                            progress=say, figures=False).analysis
    env = analysis.envelope if options.get("measure", "peak") == "peak" else analysis.envelope_steady
    t = protocol.tangential
    return {"mu_s": t.mu_s, "offset_nN": t.offset_nN, "mu_p": env["mu_p"],
            "mu_p_std_error": env["mu_p_std_error"], "strength_nN": env["intercept_nN"],
            "converged": abs(env["mu_p"] - target) <= options["tolerance"]}


def calibrate_friction_realisations(base: ShearProtocol, target_mu_p: float, out_dir,
                                    realisations: int = 5, held_out: int = 2, jobs: int = 2,
                                    tolerance: float = 0.005, progress=None,
                                    overwrite: bool = False, **options) -> FrictionRealisations:
    """Calibrate mu_s (and F_s0, with ``target_strength_nN`` in ``options``) for platelet mu_p
    ``target_mu_p`` on each of ``realisations`` platelet realisations, then run their mean on
    ``held_out`` others (dimensionless mu, forces nN).

    ``options`` go to :func:`~clayflow.campaigns.calibrate.friction.calibrate_friction`
    (bracket, measure, target strength, ...). Passed when every realisation converged and
    every held-out mu_p is within ``tolerance`` of the target; otherwise
    :class:`CalibrationError` (exit 4 on the CLI) after everything is written:
    ``realisations.csv`` and ``realisations.json`` in ``out_dir``.
    """
    for name, value, least in (("realisations", realisations, 2), ("held_out", held_out, 0),
                               ("jobs", jobs, 1)):
        if not (isinstance(value, int) and value >= least):
            raise ParameterError(name, value, f"an integer >= {least}")
    options = {**options, "tolerance": tolerance, "overwrite": overwrite}
    inputs = {"base": base.to_dict(), "target_mu_p": float(target_mu_p),
              "realisations": realisations, "held_out": held_out,
              "options": {k: v for k, v in options.items() if k != "overwrite"}}
    say = progress or (lambda text: None)
    with campaign_folder(out_dir, "calibrate-friction-realisations", inputs, overwrite=overwrite):
        return _realisations(base, float(target_mu_p), Path(out_dir), realisations, held_out,
                             jobs, options, say)


def _realisations(base, target, out_dir, n, n_held, jobs, options, say) -> FrictionRealisations:
    result = FrictionRealisations(target_mu_p=target, tolerance=options["tolerance"])
    loads = len(base.case_tags())
    tasks = {f"realisation-{k}": (_calibrate_one, realisation(base, k), target,
                                  out_dir / f"realisation-{k}", options) for k in range(n)}
    found = run_in_workers("calibrate friction", tasks, {t: 3 * loads for t in tasks}, jobs)
    for k, (name, row) in enumerate(found.items()):
        protocol = realisation(base, k)
        result.rows.append({"role": "calibrated", "index": k, "big_seed": protocol.big.seed,
                            "small_seed": protocol.small.seed, **row, "folder": name})
    fitted = [r for r in result.calibrated if r["converged"]]
    if fitted:
        mu = np.array([r["mu_s"] for r in fitted])
        offsets = np.array([r["offset_nN"] for r in fitted])
        result.mu_s_mean, result.mu_s_std = float(mu.mean()), float(mu.std(ddof=1)) if mu.size > 1 else 0.0
        result.mu_s_std_error = result.mu_s_std / math.sqrt(mu.size)
        result.offset_nN_mean = float(offsets.mean())
        result.offset_nN_std = float(offsets.std(ddof=1)) if offsets.size > 1 else 0.0
        say(f"mu_s = {result.mu_s_mean:.4f} +- {result.mu_s_std:.4f} (standard deviation over "
            f"{mu.size} realisations; standard error of the mean {result.mu_s_std_error:.4f})")
        k_t = (base.tangential.stiffness_nN_per_um if base.tangential.active
               else DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM)  # as calibrate_friction takes it
        law = TangentialLaw("coulomb", k_t, result.mu_s_mean, offset_nN=result.offset_nN_mean,
                            tension=base.tangential.tension)
        held = {f"held-out-{j}": (_run_one, replace(realisation(base, n + j), tangential=law,
                                                    tangential_backend=_backend(base, options)),
                                  target, out_dir / f"held-out-{j}", options)
                for j in range(n_held)}
        for j, (name, row) in enumerate(run_in_workers("held out", held, {t: loads for t in held},
                                                       jobs).items()):
            protocol = realisation(base, n + j)
            result.rows.append({"role": "held out", "index": n + j, "big_seed": protocol.big.seed,
                                "small_seed": protocol.small.seed, **row, "folder": name})
    errors = [abs(r["mu_p"] - target) for r in result.held_out]
    result.held_out_error = max(errors) if errors else math.nan
    result.passed = (len(fitted) == n and all(r["converged"] for r in result.held_out))
    write_csv(out_dir / "realisations.csv", COLUMNS, result.rows)
    write_json(out_dir / "realisations.json", result.to_dict())
    if not result.passed:
        why = (f"{n - len(fitted)} of {n} realisations did not calibrate" if len(fitted) < n
               else f"the mean mu_s = {result.mu_s_mean:.4f} misses the target on held-out "
                    f"realisations by up to {result.held_out_error:.4f} (tolerance "
                    f"{options['tolerance']:g}): the realisations differ more than the "
                    "tolerance allows; a denser or less regular platelet, or a wider tolerance")
        raise CalibrationError(f"{why}; see {out_dir / 'realisations.csv'}")
    return result


def _backend(base: ShearProtocol, options: dict) -> str:
    """The backend the calibrations used: the plugin for a strength target, else the base's."""
    return "plugin" if options.get("target_strength_nN") is not None else base.tangential_backend
