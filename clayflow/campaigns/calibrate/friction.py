"""Sphere mu_s (and F_s0) for a target platelet mu_p (and strength): the shear protocol, inverted.

``calibrate_friction`` runs the shear protocol with the Coulomb tangential law at trial values
of mu_s, fits each envelope for mu_p, and closes in on the target with the anchored secant of
:mod:`clayflow.campaigns.calibrate.solvers`: the anchor is mu_s = 0 (the same scene with no
tangential law, a cheap ``pair_style table`` run), the first guess mu_s = target - mu_p(0)
(every contact sliding: mu_p - mu_p(0) = mu_s), then secant steps. mu_p is nearly linear in
mu_s from 0 (the study's calibrations: within 0.001 of the line), so the second Coulomb run
usually lands within tolerance. With a target strength at zero load it goes on to the
offset F_s0 too (the paper: "the shear strength under zero normal load can also be calibrated
by applying an offset"): a Broyden search on (mu_s, F_s0) from the 1-D result, because the
envelope's intercept is nearly linear in F_s0 and its slope nearly linear in mu_s. Every
iterate keeps its own run folder.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from clayflow.errors import CalibrationError, ParameterError
from clayflow.geometry import build_platelet
from clayflow.laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM, TangentialLaw
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.campaigns.calibrate.solvers import anchored_secant, broyden
from clayflow.campaigns.folder import campaign_folder
from clayflow.campaigns.calibrate.iterates import Iterates
from clayflow.protocols.runner import analyse

MEASURES = ("peak", "steady")
#: accepted |strength - target| when none is given: this fraction of the target (or 0.05 nN)
STRENGTH_TOLERANCE = 0.02

#: the columns of calibration.csv
ITERATE_COLUMNS = ["mu_s", "offset_nN", "mu_p", "mu_p_std_error", "intercept_nN"]


@dataclass
class FrictionCalibration:
    """Iterates (mu_s, F_s0, mu_p and its standard error, strength, run folder) and the result."""

    target_mu_p: float
    target_strength_nN: float | None = None
    tolerance: float = 0.005
    strength_tolerance_nN: float | None = None
    iterates: list = field(default_factory=list)
    mu_s: float = math.nan
    offset_nN: float = 0.0
    mu_p: float = math.nan
    mu_p_std_error: float = math.nan
    strength_nN: float = math.nan
    converged: bool = False

    def misfit(self, iterate: dict) -> float:
        """Largest |miss| / tolerance of an iterate (1 = just within tolerance)."""
        miss = abs(iterate["mu_p"] - self.target_mu_p) / self.tolerance
        if self.target_strength_nN is not None:
            miss = max(miss, abs(iterate["intercept_nN"] - self.target_strength_nN)
                       / self.strength_tolerance_nN)
        return miss

    @property
    def best(self) -> dict:
        """The iterate closest to the target(s)."""
        return min(self.iterates, key=self.misfit)

    def to_dict(self) -> dict:
        return asdict(self)


def interacting_pairs_estimate(protocol: ShearProtocol) -> float:
    """Sphere pairs between the platelets within the cutoff at the start (continuum estimate):
    N_small * n_big * pi (cutoff^2 - D^2), D the mid-plane distance. Every pair in slip carries
    F_s0 along the shear, so this is about d(strength)/d(F_s0)."""
    n_big = build_platelet(protocol.big).sphere_density_per_um2
    n_small = build_platelet(protocol.small).n_spheres
    d = protocol.thickness_um + protocol.start_separation_um
    return n_small * n_big * math.pi * max(protocol.law.cutoff_um ** 2 - d ** 2, 0.0)


#: the anchor iterate's folder: mu_s = 0, run with no tangential law at all
ANCHOR_NAME = "mu_s_0_no_tangential"


def calibrate_friction(base: ShearProtocol, target_mu_p: float, out_dir,
                       bracket=(0.0, 0.5), tolerance: float = 0.005, max_iterations: int = 8,
                       measure: str = "peak", progress=None, target_strength_nN: float | None = None,
                       strength_tolerance_nN: float | None = None,
                       overwrite: bool = False, case_progress=None) -> FrictionCalibration:
    """Find mu_s (and F_s0) such that the platelets' envelope has slope ``target_mu_p`` (and
    intercept ``target_strength_nN``, the strength at zero load, nN).

    ``base`` gives the scene, normal law, loads, tangential stiffness (its face-face law's k_t,
    or DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM) and backend; the calibrated face-face law is
    Coulomb, and edge pairs follow it unless ``base`` sets their own. Converged when
    |mu_p - target| <= tolerance (and |strength - target| <= strength_tolerance_nN, default
    2 % of the target). ``measure``: 'peak' (the paper's strength, max tangential force) or
    'steady' (mean sliding force) envelope. First mu_s at F_s0 = 0 (anchored secant from
    mu_s = 0, every step inside ``bracket``; the anchor is iterate 0); then, for a strength,
    Broyden on (mu_s, F_s0) from there, which needs the clayflow/table plugin (``auto``
    takes it for every iterate). Iterates run without figures; the best one is analysed with
    them at the end. A completed iterate with the same
    inputs is reused unless ``overwrite``. ``progress`` takes a line per iterate,
    ``case_progress`` (default: nowhere) the lines of every iterate's runs.
    """
    if measure not in MEASURES:
        raise ParameterError("measure", measure, "'peak' or 'steady'")
    if not (isinstance(target_mu_p, (int, float)) and math.isfinite(target_mu_p) and target_mu_p > 0):
        raise ParameterError("target_mu_p", target_mu_p, "a finite number > 0")
    lo, hi = (float(x) for x in bracket)
    if not 0 <= lo < hi:
        raise ParameterError("bracket", bracket, "two values 0 <= low < high (the mu_s the "
                             "search may try)")
    backend = base.tangential_backend
    if target_strength_nN is not None:
        if not (isinstance(target_strength_nN, (int, float)) and math.isfinite(target_strength_nN)):
            raise ParameterError("target_strength_nN", target_strength_nN, "a finite number (nN)")
        if backend == "granular":
            raise ParameterError("tangential_backend", backend, "auto or plugin: calibrating the "
                                 "strength needs the offset F_s0, which granular cannot express")
        backend = "plugin"  # one backend for every iterate, F_s0 = 0 ones included
        if strength_tolerance_nN is None:
            strength_tolerance_nN = max(STRENGTH_TOLERANCE * abs(target_strength_nN), 0.05)
        if not (math.isfinite(strength_tolerance_nN) and strength_tolerance_nN > 0):
            raise ParameterError("strength_tolerance_nN", strength_tolerance_nN, "a number > 0")
    inputs = {"base": base.to_dict(), "target_mu_p": float(target_mu_p),
              "target_strength_nN": target_strength_nN, "bracket": [lo, hi],
              "tolerance": tolerance, "strength_tolerance_nN": strength_tolerance_nN,
              "max_iterations": max_iterations, "measure": measure, "backend": backend}
    with campaign_folder(out_dir, "calibrate-friction", inputs, overwrite=overwrite):
        return _calibrate(base, float(target_mu_p), Path(out_dir), lo, hi, tolerance,
                          max_iterations, measure, progress or (lambda text: None),
                          target_strength_nN, strength_tolerance_nN, backend, overwrite,
                          case_progress)


def _calibrate(base, target_mu_p, out_dir, lo, hi, tolerance, max_iterations, measure, say,
               target_strength_nN, strength_tolerance_nN, backend, overwrite,
               case_say) -> FrictionCalibration:
    k_t = base.tangential.stiffness_nN_per_um if base.tangential.active \
        else DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM

    tension = base.tangential.tension  # the base's convention ("offset" unless it is Coulomb)

    def trial(mu_s: float, offset: float = 0.0) -> ShearProtocol:
        return replace(base, tangential=TangentialLaw("coulomb", k_t, mu_s, offset_nN=offset,
                                                      tension=tension),
                       tangential_backend=backend)

    trial(hi, 0.0 if target_strength_nN is None else 1e-3).check()  # before the first run
    iterates = Iterates(out_dir, "calibration.csv", ITERATE_COLUMNS, overwrite, say=case_say)
    result = FrictionCalibration(target_mu_p=float(target_mu_p), tolerance=tolerance,
                                 target_strength_nN=target_strength_nN,
                                 strength_tolerance_nN=strength_tolerance_nN)

    def envelope(mu_s: float, offset: float = 0.0) -> dict:
        if mu_s == 0.0 and offset == 0.0:
            name, protocol = ANCHOR_NAME, anchor_protocol(base)
        else:
            name, protocol = f"mu_s_{mu_s:.6f}_fs0_{offset:.6f}", trial(mu_s, offset)
            # iterates closer than the name's digits (a search stalled at a bracket end) get
            # a folder each: the same sequence, so the same names, on resume
            same = [it for it in result.iterates if Path(it["run_dir"]).name.startswith(name)
                    and (it["mu_s"], it["offset_nN"]) != (mu_s, offset)]
            if same:
                name = f"{name}_{len(same) + 1}"
        run = iterates.run(protocol, name)
        env = run.analysis.envelope if measure == "peak" else run.analysis.envelope_steady
        result.iterates.append({"mu_s": mu_s, "offset_nN": offset, "mu_p": env["mu_p"],
                                "mu_p_std_error": env["mu_p_std_error"],
                                "intercept_nN": env["intercept_nN"], "run_dir": str(run.folder.path)})
        say(f"mu_s = {mu_s:.4f}, F_s0 = {offset:.5g} nN: mu_p = {env['mu_p']:.4f} +- "
            f"{env['mu_p_std_error']:.4f}, strength at zero load {env['intercept_nN']:.4g} nN")
        iterates.save(result, result.iterates)
        return env

    try:
        anchor = envelope(0.0)["mu_p"] - target_mu_p
        guess = min(max(-anchor, lo, 1e-3), hi)
        anchored_secant(lambda mu_s: envelope(mu_s)["mu_p"] - target_mu_p, 0.0, anchor, guess,
                        tolerance, max_iterations, lo, hi)
    except CalibrationError as exc:
        raise CalibrationError(f"target mu_p = {target_mu_p}: {exc} (--bracket LOW,HIGH); "
                               f"iterates in {out_dir / 'calibration.json'}") from None
    if target_strength_nN is not None:
        try:
            _offset_search(result, envelope, base, max_iterations)
        except CalibrationError as exc:
            at_zero = min(result.iterates, key=lambda it: abs(it["mu_p"] - target_mu_p))
            raise CalibrationError(f"target strength {target_strength_nN} nN: {exc} (with "
                                   f"F_s0 = 0 the strength is {at_zero['intercept_nN']:.4g} nN; "
                                   "an offset only raises it); iterates in "
                                   f"{out_dir / 'calibration.json'}") from None
    best = result.best
    result.mu_s, result.offset_nN, result.mu_p = best["mu_s"], best["offset_nN"], best["mu_p"]
    result.mu_p_std_error, result.strength_nN = best["mu_p_std_error"], best["intercept_nN"]
    result.converged = result.misfit(best) <= 1.0
    iterates.save(result, result.iterates)
    if not result.converged:
        raise CalibrationError(f"no (mu_s, F_s0) within {max_iterations} iterations reached the "
                               f"target (closest: mu_s = {result.mu_s:.4f}, F_s0 = "
                               f"{result.offset_nN:.4g} nN: mu_p = {result.mu_p:.4f}, strength "
                               f"{result.strength_nN:.4g} nN); see {out_dir / 'calibration.json'}")
    analyse(best["run_dir"])  # figures and report of the calibrated run
    return result


def anchor_protocol(base: ShearProtocol) -> ShearProtocol:
    """The calibration's anchor: the scene of ``base`` with no tangential law on any type pair
    (mu_s = 0 exactly, on ``pair_style table``)."""
    return replace(base, tangential=TangentialLaw(), edge_face_tangential=None,
                   edge_edge_tangential=None, tangential_backend="auto")


def _offset_search(result: FrictionCalibration, envelope, base: ShearProtocol,
                   max_iterations: int) -> None:
    """Broyden on (mu_s, F_s0) from the best F_s0 = 0 iterate; residuals in tolerances.

    The first Jacobian: d mu_p / d mu_s and d strength / d mu_s from the secant of the two
    best 1-D iterates, d strength / d F_s0 from the pairs in range
    (:func:`interacting_pairs_estimate`), d mu_p / d F_s0 = 0.
    """
    tol = np.array([result.tolerance, result.strength_tolerance_nN])
    target = np.array([result.target_mu_p, result.target_strength_nN])

    def scaled(env: dict) -> np.ndarray:
        return (np.array([env["mu_p"], env["intercept_nN"]]) - target) / tol

    a, b = sorted(result.iterates, key=result.misfit)[:2]
    if result.target_strength_nN < a["intercept_nN"] - result.strength_tolerance_nN:
        raise CalibrationError("the target is below what F_s0 >= 0 can give")
    dmu = b["mu_s"] - a["mu_s"]
    slope = [(b["mu_p"] - a["mu_p"]) / dmu, (b["intercept_nN"] - a["intercept_nN"]) / dmu] \
        if dmu else [1.0, 0.0]
    jacobian = np.array([[slope[0], 0.0], [slope[1], interacting_pairs_estimate(base)]]) / tol[:, None]
    broyden(lambda x: scaled(envelope(float(x[0]), float(x[1]))), [a["mu_s"], 0.0], scaled(a),
            jacobian, max_iterations, lower=[0.0, 0.0])
