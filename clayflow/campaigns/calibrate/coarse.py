"""Coarse platelets calibrated to fine ones: fewer spheres, the fine platelet's own laws.

A coarse platelet is the fine one with its lattice spacing multiplied by a factor F > 1 (so
about 1/F^2 of its spheres); everything else stays (diameter, thickness, arrangement, seed,
mass) but the rim, which is placed where the fine one is and, with Poisson disks, kept
straight (:func:`coarse_platelet`). The sphere diameter stays the thickness: the separation
h, the mass, the data files and the tables' inner end (half the thickness) all take it so,
and with tabulated laws a sphere's "size" is its law, which the calibration sets anyway. So F must keep the coarse spacing below
the diameter (F < thickness / spacing, 1.6 for the default 0.025 um and 0.04 um): the spheres
still overlap into a closed platelet, with no holes for another platelet's spheres.

``calibrate_coarse`` (lengths um, forces nN):

1. targets: the fine platelets, with their own sphere laws, scanned statically at the
   calibration's cases of face-face, edge-face and edge-edge (:func:`case_lists`); the mean
   over cases is the target (``targets/<interaction>.csv``: h_um, force_nN). The fine
   platelets are scanned on the held-out cases too: how far that mean lies from the target is
   the fine platelet's own floor, the best a coarse one could be judged to do;
2. the coarse sphere laws, each by :func:`~clayflow.campaigns.calibrate.normal.calibrate_normal`
   (continuum first guess, refinement to :func:`fit_tolerance`, held-out cases) in
   ``<interaction>/``: face-face first,
   one law for every pair as the fine default has; then edge-face with that face-face law
   known; then edge-edge with both;
3. validation (``validation/``): the coarse laws together on every interaction's held-out
   cases. The face-face curve moves once edge-face has its own law (the driven platelet's rim
   spheres meet the fixed face with it), so these are the errors that stand, and the
   tolerances are judged on them;
4. cost per platelet-step (``cost/``, when an assembly is given): the same assembly built of
   fine and of coarse platelets and compressed isotropically for the same simulated time:
   spheres, sphere pairs within the cutoff between platelets at the end, LAMMPS seconds per
   step and the timestep each plan chose;
5. friction (``friction/``, when a shear is given, :func:`friction_scene`): mu_p and the
   strength at zero load of the fine platelets and of the coarse ones with the same mu_s,
   and optionally the coarse mu_s recalibrated to the fine mu_p.

The coarse laws are ``<interaction>-law.csv`` (r_um, force_nN), for ``--law``,
``--edge-face-law`` and ``--edge-edge-law`` of every command; ``calibration.json`` holds every
number, ``report.md`` and ``figures/coarse.png`` the curves, errors and costs.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from clayflow.analysis.logs import read_log
from clayflow.errors import CalibrationError, ParameterError
from clayflow.geometry import build_platelet
from clayflow.laws import TabulatedLaw, TangentialLaw
from clayflow.laws.targets import PlateletTarget
from clayflow.campaigns.calibrate.iterates import Iterates
from clayflow.campaigns.calibrate.normal import (calibrate_normal, case_forces, measure_iterate,
                                                 held_out_cases)
from clayflow.campaigns.folder import campaign_folder
from clayflow.protocols.assembly.build import BuildAssembly
from clayflow.protocols.assembly.compress import IsotropicCompression
from clayflow.protocols.pair.shear import DEFAULT_LOADS_NN, ShearProtocol
from clayflow.protocols.runner import run as run_protocol
from clayflow.store import write_text

INTERACTIONS = ("face-face", "edge-face", "edge-edge")
#: the calibrated pair of each interaction, as the protocols name its law
LAW_FIELD = {"face-face": "law", "edge-face": "edge_face_law", "edge-edge": "edge_edge_law"}
#: edge-face cases: rotations (deg) and offsets as fractions of the coarse spacing, so the
#: coarse rim's registry is sampled over its own period (held out: the points between)
EDGE_FACE_ROTATIONS_DEG = (0.0, 30.0, 60.0, 90.0)
EDGE_FACE_OFFSETS = (0.0, 1.0 / 3.0, 2.0 / 3.0)
#: edge-edge: coplanar rims at offsets along the rim over one coarse spacing
EDGE_EDGE_OFFSETS = (0.0, 0.25, 0.5, 0.75)
#: accepted held-out error of the coarse laws together (max |coarse - target| / max |target|
#: outside contact): face-face twice the fine floor of the assembly-size platelets (2.4 % at 12
#: rotations); edges are known to a few tenths of max |F| at best (docs/calibration.md)
DEFAULT_TOLERANCES = {"face-face": 0.05, "edge-face": 0.25, "edge-edge": 0.25}
#: the closest a coarse law is fitted (calibrate normal's default tolerance)
DEFAULT_FIT_TOLERANCE = 0.005
#: the cost assembly: isotropic compression at this true strain rate (1/us) for this time (us)
COST_STRAIN_RATE_PER_US = -0.3
COST_TIME_US = 1.0

#: the columns of errors.csv: one row per interaction
ERROR_COLUMNS = ["interaction", "fine_floor", "fitted", "held_out_calibration", "held_out",
                 "tolerance", "spread_fine", "spread_coarse", "within", "contact_pairs_fine",
                 "contact_pairs_coarse"]


@dataclass
class CoarseCalibration:
    """The coarse laws, their errors per interaction and the costs (see the module docstring)."""

    factor: float
    spheres: dict  # {"fine" | "coarse": {"big": N, "small": N, "small_edge": N}}
    interactions: dict = field(default_factory=dict)  # interaction -> errors, files, message
    laws: dict = field(default_factory=dict)  # interaction -> law CSV
    cost: dict = field(default_factory=dict)  # {"fine" | "coarse": measured, "ratio": ...}
    friction: dict = field(default_factory=dict)  # {"fine" | "coarse" | "recalibrated": envelope}
    converged: bool = False
    message: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


def coarse_platelet(spec, factor: float):
    """The platelet spec with ``factor`` x its spacing, its outermost row where the fine one's
    is to within half a coarse spacing.

    Rim spheres are the lattice row within half a row of the hexagon the sites are cut from
    (D/2 + rim offset), so the rim offset is set to put a whole number of coarse spacings
    there: with the fine rim offset kept, a 0.4 um platelet at 0.0375 um would have no rim.

    >>> from clayflow.geometry import PlateletSpec
    >>> coarse = coarse_platelet(PlateletSpec(diameter_um=0.4, arrangement="poisson-disk"), 1.5)
    >>> round(coarse.spacing_um, 6), round(coarse.rim_offset_um, 6)
    (0.0375, 0.025)
    >>> coarse.jitter  # Poisson disks jitter their rim only: a straight rim
    0.0
    """
    spacing = spec.spacing_um * factor
    half = spec.diameter_um / 2
    rings = max(round((half + spec.rim_offset) / spacing), math.ceil(half / spacing - 1e-9))
    # Poisson disks jitter only their rim, along it; at a corner "along" is the next edge, so
    # a corner sphere sits up to j l sin 60 / 2 off its row (5 nm at j 0.4, l 0.031 um), and
    # the edge-face inverse, which takes a rim with spheres off its row as the row, then
    # misses the contact by that much (factor 1.25: first guess 1.4 x max |F|): a straight rim
    jitter = 0.0 if spec.arrangement == "poisson-disk" else spec.jitter
    return replace(spec, spacing_um=spacing, rim_offset_um=rings * spacing - half, jitter=jitter)


def check_coarsening(fine, factor: float, interactions, tolerances: dict) -> None:
    """Everything checkable before LAMMPS: ParameterError naming what to change."""
    if not (isinstance(factor, (int, float)) and math.isfinite(factor) and factor > 1):
        raise ParameterError("factor", factor, "a number > 1 (the coarse spacing is factor x "
                             "the fine one)")
    if fine.interaction != "face-face":
        raise ParameterError("interaction", fine.interaction, "face-face (the fine scene; the "
                             "edge scenes are made from it)")
    thickness = fine.thickness_um
    for spec in (fine.big, fine.small):
        spacing = spec.spacing_um * factor
        if not spacing < thickness:
            raise ParameterError("factor", factor, f"below {thickness / spec.spacing_um:.4g}: the "
                                 f"coarse spacing {spacing:.4g} um must stay below the sphere "
                                 f"diameter (the thickness, {thickness:g} um), so the spheres "
                                 "still overlap into a closed platelet")
    small = build_platelet(coarse_platelet(fine.small, factor))
    if small.n_spheres - small.n_edge < 1:
        raise ParameterError("factor", factor, f"a spacing that leaves the {fine.small.diameter_um:g} "
                             "um platelet face spheres inside its rim")
    unknown = [i for i in interactions if i not in INTERACTIONS]
    if unknown or not interactions or interactions[0] != "face-face":
        raise ParameterError("interactions", ",".join(interactions),
                             "face-face first, then any of edge-face, edge-edge (each edge law is "
                             "calibrated with the face-face law known)")
    for name, value in tolerances.items():
        if name not in INTERACTIONS or not (isinstance(value, (int, float)) and 0 < value < 1):
            raise ParameterError("tolerance", f"{name}={value}", "INTERACTION=FRACTION with an "
                                 "interaction of " + ", ".join(INTERACTIONS) + " and 0 < FRACTION < 1")


def case_lists(fine, interaction: str, coarse_spacing_um: float) -> dict:
    """Rotations (deg) and offsets (um) of one interaction's fitted cases: face-face the fine
    scene's own; edges :data:`EDGE_FACE_ROTATIONS_DEG` with offsets over one coarse spacing."""
    if interaction == "face-face":
        return {"rotations_deg": tuple(fine.rotations_deg), "offsets_um": tuple(fine.offsets_um)}
    if interaction == "edge-face":
        return {"rotations_deg": EDGE_FACE_ROTATIONS_DEG,
                "offsets_um": tuple(round(f * coarse_spacing_um, 10) for f in EDGE_FACE_OFFSETS)}
    return {"rotations_deg": (0.0,),
            "offsets_um": tuple(round(f * coarse_spacing_um, 10) for f in EDGE_EDGE_OFFSETS)}


def calibrate_coarse(fine, factor: float, out_dir, interactions=INTERACTIONS,
                     tolerances: dict | None = None, max_iterations: int = 6,
                     cost_assembly=None, shear=None, recalibrate_mu_s: bool = False,
                     progress=None, overwrite: bool = False) -> CoarseCalibration:
    """Coarse sphere laws whose platelets reproduce the fine platelets' laws (module docstring).

    ``fine`` is a face-face :class:`~clayflow.protocols.pair.approach.ApproachProtocol`: the
    fine platelets, their laws and the face-face rotations. ``factor`` multiplies the spacing.
    ``tolerances``: {interaction: fraction of max |F|} over :data:`DEFAULT_TOLERANCES`,
    judged on the held-out cases with every coarse law in place. ``cost_assembly``: an
    :class:`~clayflow.scenes.assembly.AssemblySpec` of fine platelets whose cost per
    platelet-step is measured against the same one of coarse platelets (None: not measured).
    ``shear``: a :class:`~clayflow.protocols.pair.shear.ShearProtocol` of fine platelets with
    their laws and a Coulomb tangential law: its envelope (mu_p, strength at zero load) is
    measured against the same shear of coarse platelets with the coarse laws and the same
    mu_s, and with ``recalibrate_mu_s`` the coarse mu_s is calibrated to the fine mu_p
    (:func:`~clayflow.campaigns.calibrate.friction.calibrate_friction`; None: no friction).
    Raises :class:`CalibrationError` (after writing everything) when an interaction misses its
    tolerance, with the cause.
    """
    tolerances = {**DEFAULT_TOLERANCES, **(tolerances or {})}
    interactions = tuple(interactions)
    check_coarsening(fine, factor, interactions, tolerances)
    coarse_spacing = fine.small.spacing_um * factor
    for interaction in interactions:  # the fine scans' laws and tables, before any run
        replace(fine, interaction=interaction, method="static",
                **case_lists(fine, interaction, coarse_spacing)).check()
    if shear is not None:
        if not (shear.tangential.kind == "coulomb" and shear.tangential.mu_s > 0):
            raise ParameterError("tangential", shear.tangential.kind, "coulomb with mu_s > 0 (the "
                                 "fine platelets' friction is what the coarse ones must give)")
        _coarse_shear(shear, {}, factor).check()  # its travel and loads suit the coarse platelets
    inputs = {"fine": fine.to_dict(), "factor": float(factor), "interactions": list(interactions),
              "tolerances": tolerances, "max_iterations": max_iterations,
              "cost_assembly": None if cost_assembly is None else asdict(cost_assembly),
              "shear": None if shear is None else shear.to_dict(),
              "recalibrate_mu_s": bool(recalibrate_mu_s)}
    with campaign_folder(out_dir, "calibrate-coarse", inputs, overwrite=overwrite):
        return _calibrate(fine, float(factor), Path(out_dir), interactions, tolerances,
                          max_iterations, cost_assembly, shear, recalibrate_mu_s,
                          progress or (lambda text: None), overwrite)


def _calibrate(fine, factor, out_dir: Path, interactions, tolerances, max_iterations,
               cost_assembly, shear, recalibrate_mu_s, say, overwrite) -> CoarseCalibration:
    coarse = replace(fine, big=coarse_platelet(fine.big, factor),
                     small=coarse_platelet(fine.small, factor))
    result = CoarseCalibration(factor, {"fine": _counts(fine), "coarse": _counts(coarse)})
    iterates = Iterates(out_dir, "errors.csv", ERROR_COLUMNS, overwrite)
    say(f"fine platelets {result.spheres['fine']['small']} and {result.spheres['fine']['big']} "
        f"spheres, coarse {result.spheres['coarse']['small']} and "
        f"{result.spheres['coarse']['big']} (factor {factor:g})")
    cases = {i: case_lists(fine, i, coarse.small.spacing_um) for i in interactions}
    curves = {}
    for interaction in interactions:
        scene = replace(fine, interaction=interaction, method="static", **cases[interaction])
        target, fine_fit, fine_held = _fine_target(scene, iterates, out_dir, interaction,
                                                   tolerances[interaction])
        say(f"{interaction}: fine target from {len(scene.case_tags())} cases "
            f"(spread {fine_fit['spread']:.3g} of max |F|); fine held out {fine_held['error_max']:.3g}")
        curves[interaction] = {"target": target, "fine held out": fine_held}
        result.interactions[interaction] = {
            "target_csv": str(out_dir / "targets" / f"{interaction}.csv"),
            "fine_floor": fine_held["error_max"], "spread_fine": fine_fit["spread"],
            "contact_pairs_fine": fine_held["contact_pairs"],
            "tolerance": tolerances[interaction]}
    laws = {}  # the coarse laws so far, by the protocol field they go into
    # face-face again once the edges have laws of their own: the rim of its driven platelet
    # meets the fixed face with the edge-face law (0.3 um, factor 1.5: a third of its spheres)
    passes = list(interactions) + (["face-face"] if len(interactions) > 1 else [])
    for k, interaction in enumerate(passes):
        folder = interaction if k < len(interactions) else f"{interaction}-with-edge-laws"
        base = replace(coarse, interaction=interaction, method="static", **cases[interaction],
                       law=laws.get("law", coarse.law), edge_face_law=laws.get("edge_face_law"),
                       edge_edge_law=laws.get("edge_edge_law"))
        record = _coarse_law(base, curves[interaction]["target"], out_dir / folder,
                             fit_tolerance(tolerances[interaction],
                                           result.interactions[interaction]["fine_floor"]),
                             max_iterations, say, overwrite)
        law_csv = out_dir / f"{interaction}-law.csv"
        write_text(law_csv, Path(record.pop("law_source")).read_text())
        laws[LAW_FIELD[interaction]] = TabulatedLaw.from_csv(law_csv)
        result.laws[interaction] = str(law_csv)
        result.interactions[interaction].update(record, calibration=str(out_dir / folder))
    for interaction in interactions:  # every coarse law together, on the held-out cases
        entry = result.interactions[interaction]
        scene = replace(coarse, interaction=interaction, method="static", **laws,
                        separations_um=tuple(curves[interaction]["fine held out"]["h"]),
                        **dict(zip(("rotations_deg", "offsets_um"),
                                   held_out_cases(replace(coarse, interaction=interaction,
                                                          **cases[interaction])))))
        measured = _scan(scene, iterates, f"validation/{interaction}", curves[interaction]["target"],
                         tolerances[interaction])
        entry.update(held_out=measured["error_max"], spread_coarse=measured["spread"],
                     contact_pairs_coarse=measured["contact_pairs"],
                     within=measured["error_max"] <= entry["tolerance"])
        curves[interaction]["coarse held out"] = measured
        say(f"{interaction}: coarse laws together, held out {measured['error_max']:.3g} of max |F| "
            f"(fitted {entry['fitted']:.3g}; fine floor {entry['fine_floor']:.3g}; tolerance "
            f"{entry['tolerance']:g})")
    _save(iterates, result)
    if cost_assembly is not None:
        result.cost = _costs(cost_assembly, fine, laws, factor, out_dir / "cost", say, overwrite)
    if shear is not None:
        result.friction = _friction(shear, laws, factor, out_dir / "friction", recalibrate_mu_s,
                                    iterates, say, overwrite)
    missed = [i for i, e in result.interactions.items() if not e["within"]]
    result.converged = not missed
    result.message = ("every interaction within its tolerance on the held-out cases" if not missed
                      else "; ".join(_miss(i, result.interactions[i], result.spheres) for i in missed))
    _save(iterates, result)
    _present(out_dir, result, curves)
    if missed:
        raise CalibrationError(f"{result.message}; laws, errors and report in {out_dir}")
    return result


def fit_tolerance(tolerance: float, fine_floor: float) -> float:
    """What each coarse law is refined to on its fitted cases: the fine floor (no closer than
    calibrate normal's default 0.5 %: closer than the fine platelets' own noise fits that
    noise) or the tolerance, whichever is smaller.

    >>> fit_tolerance(0.05, 0.0038), fit_tolerance(0.05, 0.024), fit_tolerance(0.25, 0.5)
    (0.005, 0.024, 0.25)
    """
    return min(tolerance, max(fine_floor, DEFAULT_FIT_TOLERANCE))


def _save(iterates, result: CoarseCalibration) -> None:
    iterates.save(result, [{"interaction": i, **{k: e.get(k) for k in ERROR_COLUMNS[1:]}}
                           for i, e in result.interactions.items()])


def _present(out_dir: Path, result: CoarseCalibration, curves: dict) -> None:
    """figures/coarse.png (target, fine and coarse held out per interaction) and report.md."""
    from clayflow.present.figures import coarse_curves_figure
    from clayflow.present.report import coarse_report_lines, write_report

    panels = {i: {"target (fine, fitted cases)": (c["target"].h_um, c["target"].force_nN),
                  **{f"{label} ({c[label]['n_cases']} cases)": (c[label]["h"], c[label]["mean"])
                     for label in ("fine held out", "coarse held out")}}
              for i, c in curves.items()}
    figure = coarse_curves_figure(panels, out_dir / "figures" / "coarse.png")
    write_report(out_dir / "report.md", coarse_report_lines(out_dir, result.to_dict(), [figure]))


def _counts(protocol) -> dict:
    big, small = build_platelet(protocol.big), build_platelet(protocol.small)
    return {"big": big.n_spheres, "small": small.n_spheres, "small_edge": small.n_edge,
            "spacing_um": protocol.small.spacing_um}


def _fine_target(scene, iterates, out_dir: Path, interaction: str, tolerance: float):
    """(target, fitted-case measure, held-out measure) of the fine platelets: the mean of the
    fitted cases' static scans is the target (written as h_um, force_nN)."""
    run = iterates.run(scene, f"fine/{interaction}")
    h, forces = case_forces(run.analysis.curves)
    order = h.argsort()
    h, forces = h[order], forces[:, order]
    mean = forces.mean(axis=0)
    last = int(max(i for i, f in enumerate(mean) if f != 0.0)) + 1  # keep one zero beyond
    target = PlateletTarget(interaction, tuple(h[:last + 1]), tuple(mean[:last + 1]),
                            source=f"fine platelets ({interaction}, mean of "
                                   f"{len(scene.case_tags())} cases)")
    target.write_csv(out_dir / "targets" / f"{interaction}.csv")
    fitted = measure_iterate(0, h, forces, target, run.folder.path, tolerance)
    rotations, offsets = held_out_cases(scene)
    held = _scan(replace(scene, rotations_deg=rotations, offsets_um=offsets), iterates,
                 f"fine/{interaction}-held-out", target, tolerance)
    return target, fitted, held


def _scan(protocol, iterates, name: str, target, tolerance: float) -> dict:
    """One static-scan run: its mean curve measured against ``target`` (measure_iterate's keys,
    with the curve: h, mean; ``contact_pairs``: sphere pairs in the neighbour list, cutoff +
    skin, between the platelets at the closest separation, mean over cases)."""
    run = iterates.run(protocol, name)
    h, forces = case_forces(run.analysis.curves)
    mean = forces.mean(axis=0)
    # each case's log ends with the neighbour list at its closest point (h = the scan's end)
    pairs = [read_log(log)["neighbor_pairs"] for log in sorted(run.folder.raw.glob("*/log.lammps"))]
    return {**measure_iterate(0, h, forces, target, run.folder.path, tolerance), "h": h.tolist(),
            "mean": mean.tolist(), "n_cases": len(protocol.case_tags()),
            "contact_pairs": float(np.mean([p for p in pairs if p is not None] or [math.nan]))}


def _coarse_law(base, target, folder: Path, tolerance, max_iterations, say, overwrite) -> dict:
    """calibrate_normal of one coarse interaction; a calibration that misses its own
    tolerance still gives its best law (judged later, with every law in place)."""
    message = ""
    try:
        calibrate_normal(base, target, folder, tolerance=tolerance, max_iterations=max_iterations,
                         progress=lambda line: say(f"  {base.interaction}: {line}"),
                         overwrite=overwrite)
    except CalibrationError as exc:
        if not (folder / "law.csv").is_file():
            raise
        message = str(exc)
    saved = json.loads((folder / "calibration.json").read_text())
    best = min(saved["iterations"], key=lambda it: it["error_max"])
    return {"fitted": best["error_max"], "first_guess": saved["iterations"][0]["error_max"],
            "refinements": best["iteration"], "held_out_calibration": saved["held_out"]["error_max"],
            "calibration_message": message or saved["message"], "law_source": str(folder / "law.csv")}


def _miss(interaction: str, entry: dict, spheres: dict) -> str:
    """Why an interaction missed: cases that do not stand for the ones between (its fit was
    within the tolerance), or the fit itself."""
    if entry["fitted"] <= entry["tolerance"]:
        cause = (f"fitted to {entry['fitted']:.3g}, so the fitted cases do not stand for the cases "
                 f"between them: the coarse cases differ by {entry['spread_coarse']:.3g} of max |F| "
                 f"against {entry['spread_fine']:.3g} for the fine ones, with "
                 f"{spheres['coarse']['small']} spheres ({spheres['coarse']['small_edge']} on the "
                 f"rim) instead of {spheres['fine']['small']} ({spheres['fine']['small_edge']}); "
                 "coarsen less, or fit more cases (--rotations)")
    else:
        cause = f"the fit itself reached {entry['fitted']:.3g} ({entry['calibration_message']})"
    return (f"{interaction}: held-out error {entry['held_out']:.3g} of max |F| > tolerance "
            f"{entry['tolerance']:g} (fine floor {entry['fine_floor']:.3g}): {cause}")


def _costs(assembly, fine, laws: dict, factor: float, folder: Path, say, overwrite) -> dict:
    """Cost per platelet-step of ``assembly`` of fine and of coarse platelets (module docstring)."""
    out = {}
    for name, spec, pair_laws in (
            ("fine", assembly, {k: getattr(fine, k) for k in LAW_FIELD.values()}),
            # each platelet its own diameter: the spacing alone changes (rim offset as the fine's)
            ("coarse", replace(assembly, platelet=replace(
                assembly.platelet, spacing_um=assembly.platelet.spacing_um * factor)),
             {k: laws.get(k) for k in LAW_FIELD.values()})):
        # the approach's table points for both: a coarse law's contact branch is steeper than
        # the assembly default (2000 points) interpolates to its table check
        pair_laws = {**{k: v for k, v in pair_laws.items() if v is not None},
                     "table_points": fine.table_points}
        build = folder / f"{name}-build"
        run_protocol(BuildAssembly(source=spec, **pair_laws), build, overwrite=overwrite,
                     progress=lambda line: None, figures=False)
        compress = IsotropicCompression(source=str(build), strain_rate_per_us=COST_STRAIN_RATE_PER_US,
                                        **pair_laws)
        compress = replace(compress, n_steps=max(int(COST_TIME_US / compress.plan.timestep_us), 10))
        analysis = run_protocol(compress, folder / f"{name}-compress", overwrite=overwrite,
                                progress=lambda line: None, figures=False).analysis
        summary = analysis.summary()
        n = summary["start"]["n_platelets"]
        costs = summary["costs"]
        out[name] = {"platelets": n, "spheres_per_platelet": summary["start"]["n_spheres"] / n,
                     "pairs_per_platelet": summary["final_contacts"]["interacting_pairs"] / n,
                     "contacts": summary["final_contacts"]["n_contacts"],
                     "solids_fraction": summary["final_record"].get("solids_fraction"),
                     "timestep_us": compress.plan.timestep_us, "steps": costs["steps"],
                     "us_per_platelet_step": costs["us_per_platelet_step"],
                     "us_per_platelet_per_us": costs["us_per_platelet_step"] / compress.plan.timestep_us,
                     # LAMMPS's own CPU use in its last timed chunk: below 100 %, the run shared
                     # its core and the time per step reads high
                     "cpu_percent": costs.get("breakdown", {}).get("cpu_percent"),
                     "run_dir": str(folder / f"{name}-compress")}
        say(f"cost ({name}): {out[name]['spheres_per_platelet']:.1f} spheres and "
            f"{out[name]['pairs_per_platelet']:.1f} pairs within the cutoff per platelet, "
            f"{out[name]['us_per_platelet_step']:.3g} us per platelet-step at dt "
            f"{out[name]['timestep_us']:.3g} us")
    out["ratio"] = {k: out["fine"][k] / out["coarse"][k] for k in
                    ("spheres_per_platelet", "pairs_per_platelet", "us_per_platelet_step",
                     "us_per_platelet_per_us") if out["coarse"][k]}
    return out


def friction_scene(fine, factor: float, mu_s: float, k_t_nN_per_um: float, margin_um: float = 0.5):
    """The fine shear of the friction comparison: ``fine``'s driven platelet on a fixed one
    ``margin_um`` wider, the paper's loads scaled by the driven face's area (theirs: 1 um), a
    Coulomb law on every pair and a travel of two coarse spacings (the same for fine and
    coarse; the shear needs one spacing at least)."""
    scale = fine.small.area_um2 / replace(fine.small, diameter_um=1.0).area_um2
    return ShearProtocol(
        big=replace(fine.big, diameter_um=fine.small.diameter_um + margin_um), small=fine.small,
        law=fine.law, edge_face_law=fine.edge_face_law, edge_edge_law=fine.edge_edge_law,
        tangential=TangentialLaw("coulomb", k_t_nN_per_um, mu_s),
        loads_nN=tuple(round(load * scale, 6) for load in DEFAULT_LOADS_NN),
        shear_travel_um=2 * factor * fine.small.spacing_um)


def _coarse_shear(shear, laws: dict, factor: float):
    """The fine shear of ``shear`` on coarse platelets with the coarse ``laws`` (by field)."""
    return replace(shear, big=coarse_platelet(shear.big, factor),
                   small=coarse_platelet(shear.small, factor),
                   **{k: laws.get(k) for k in LAW_FIELD.values() if k != "law"},
                   **({"law": laws["law"]} if "law" in laws else {}))


def _friction(shear, laws: dict, factor: float, folder: Path, recalibrate: bool, iterates, say,
              overwrite) -> dict:
    """mu_p and the strength at zero load (nN) of the fine shear and of the coarse one at the
    same mu_s; with ``recalibrate`` the coarse mu_s for the fine mu_p."""
    from clayflow.campaigns.calibrate.friction import calibrate_friction

    out = {}
    coarse = _coarse_shear(shear, laws, factor)
    for name, protocol in (("fine", shear), ("coarse", coarse)):
        envelope = iterates.run(protocol, f"friction/{name}").analysis.envelope
        out[name] = {"mu_s": protocol.tangential.mu_s, "mu_p": envelope["mu_p"],
                     "mu_p_std_error": envelope["mu_p_std_error"],
                     "strength_nN": envelope["intercept_nN"]}
        say(f"friction ({name}, mu_s {protocol.tangential.mu_s:g}): mu_p {envelope['mu_p']:.4f} +- "
            f"{envelope['mu_p_std_error']:.4f}, strength at zero load {envelope['intercept_nN']:.4g} nN")
    if recalibrate:
        tolerance = max(2 * out["fine"]["mu_p_std_error"], 0.005)
        try:
            result = calibrate_friction(coarse, out["fine"]["mu_p"], folder / "mu_s", tolerance=tolerance,
                                        overwrite=overwrite)
            out["recalibrated"] = {"mu_s": result.mu_s, "mu_p": result.mu_p,
                                   "mu_p_std_error": result.mu_p_std_error,
                                   "strength_nN": result.strength_nN, "tolerance": tolerance}
        except CalibrationError as exc:
            out["recalibrated"] = {"message": str(exc), "tolerance": tolerance}
        say(f"friction (coarse, mu_s recalibrated to the fine mu_p within {tolerance:.3g}): "
            f"{out['recalibrated']}")
    return out
