"""Sphere mu_s for a target platelet mu_p (paper Fig. 8): the shear protocol, inverted.

``calibrate_friction`` runs the shear protocol with the Coulomb tangential law at trial values
of mu_s, fits each envelope for mu_p, and closes in on the target with the bracketing root find
of :mod:`clayflow.calibrate.solvers`. Every iterate keeps its own run folder.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from ..errors import CalibrationError, ParameterError
from ..laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM, TangentialLaw
from ..protocols.shear import ShearProtocol
from ..runfolder import write_csv, write_json
from .solvers import illinois

MEASURES = ("peak", "steady")


@dataclass
class FrictionCalibration:
    """Iterates (mu_s, mu_p, its standard error, run folder) and the result."""

    target_mu_p: float
    iterates: list = field(default_factory=list)
    mu_s: float = math.nan
    mu_p: float = math.nan
    mu_p_std_error: float = math.nan
    converged: bool = False

    @property
    def best(self) -> dict:
        """The iterate closest to the target."""
        return min(self.iterates, key=lambda it: abs(it["mu_p"] - self.target_mu_p))

    def to_dict(self) -> dict:
        return asdict(self)


def calibrate_friction(base: ShearProtocol, target_mu_p: float, out_dir,
                       bracket=(0.05, 0.5), tolerance: float = 0.005, max_iterations: int = 8,
                       measure: str = "peak", progress=None) -> FrictionCalibration:
    """Find mu_s such that the platelets' envelope slope mu_p equals ``target_mu_p``.

    ``base`` gives the scene, normal law, loads and the tangential stiffness (its tangential
    law's k_t, or DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM). Converged when
    |mu_p - target| <= tolerance. ``measure``: 'peak' (the paper's strength, max tangential
    force) or 'steady' (mean sliding force) envelope. Iterates run without figures; the best
    one is analysed with them at the end.
    """
    if measure not in MEASURES:
        raise ParameterError("measure", measure, "'peak' or 'steady'")
    if not (isinstance(target_mu_p, (int, float)) and math.isfinite(target_mu_p) and target_mu_p > 0):
        raise ParameterError("target_mu_p", target_mu_p, "a finite number > 0")
    lo, hi = (float(x) for x in bracket)
    if not 0 <= lo < hi:
        raise ParameterError("bracket", bracket, "two values 0 <= low < high")
    say = progress or (lambda text: None)
    k_t = base.tangential.stiffness_nN_per_um if base.tangential.active \
        else DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM
    trial = lambda mu_s: replace(base, tangential=TangentialLaw("coulomb", k_t, mu_s))  # noqa: E731
    trial(hi).check()  # everything checkable before the first run
    out_dir = Path(out_dir)
    result = FrictionCalibration(target_mu_p=float(target_mu_p))

    def residual(mu_s: float) -> float:
        run = trial(mu_s).run(out_dir / f"mu_s_{mu_s:.6f}", progress=lambda line: None,
                              figures=False)
        env = run.analysis.envelope if measure == "peak" else run.analysis.envelope_steady
        result.iterates.append({"mu_s": mu_s, "mu_p": env["mu_p"],
                                "mu_p_std_error": env["mu_p_std_error"],
                                "intercept_nN": env["intercept_nN"], "run_dir": str(run.folder.path)})
        say(f"mu_s = {mu_s:.4f}: mu_p = {env['mu_p']:.4f} +- {env['mu_p_std_error']:.4f}")
        _save(result, out_dir)
        return env["mu_p"] - target_mu_p

    try:
        illinois(residual, lo, hi, tolerance, max_iterations)
    except CalibrationError as exc:
        raise CalibrationError(f"target mu_p = {target_mu_p}: {exc} (--bracket LOW,HIGH); "
                               f"iterates in {out_dir / 'calibration.json'}") from None
    best = result.best
    result.mu_s, result.mu_p = best["mu_s"], best["mu_p"]
    result.mu_p_std_error = best["mu_p_std_error"]
    result.converged = abs(best["mu_p"] - target_mu_p) <= tolerance
    _save(result, out_dir)
    if not result.converged:
        raise CalibrationError(f"no mu_s within {max_iterations} iterations gave mu_p within "
                               f"{tolerance} of {target_mu_p} (closest: mu_s = {result.mu_s:.4f}, "
                               f"mu_p = {result.mu_p:.4f}); see {out_dir / 'calibration.json'}")
    from ..analysis import analyse_shear

    analyse_shear(best["run_dir"])  # figures and report of the calibrated run
    return result


def _save(result: FrictionCalibration, out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(out_dir / "calibration.json", result.to_dict())
    write_csv(out_dir / "calibration.csv", ["mu_s", "mu_p", "mu_p_std_error", "intercept_nN"],
              result.iterates)
