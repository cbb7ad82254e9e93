"""Sphere normal laws for a target platelet law: face-face, edge-face, edge-edge.

``calibrate_normal`` finds the sphere law of one type pair whose platelets, in the user's scene
and arrangement, reproduce a target platelet law F(h) (:mod:`clayflow.laws.targets`):

1. first guess: the continuum inverse of :mod:`clayflow.laws.inverse` for the scene's geometry
   (every sphere of the driven platelet against a sheet for face-face and edge-face, rows
   against rows for edge-edge), the other type pairs' laws taken as known; an edge-face rim
   whose spheres' heights cannot be inverted into a law a table carries (jitter spreads them
   across the approach direction) is taken as its row; the target is smoothed over the fewest
   law cells that let the first guess tabulate;
2. refinement, in the spirit of iterative Boltzmann inversion: run static approach scans at
   every rotation and offset with the current law, average them, and add the continuum
   inverse of the residual (target - measured mean) to the law. The same linear model that
   gave the first guess converts a platelet-force error into a sphere-law correction;
3. stop when the error is within tolerance, when it stops improving (less than 10 % better than
   the best so far), or when it grows twice in a row (diverging: the step is halved first).

Errors are over the scanned range outside the target's contact branch (h more than 2 % of the
range above the target's zero-force separation, where the curve is near vertical; the
zero-force separation itself is compared on its own), relative to the target's largest |F|
there: max and RMS of |mean - target|, the spread across cases (max - min), and the standard
error of the mean (SEM: the standard deviation across cases over sqrt(cases), at its largest
h) with the cases a mean known to the tolerance needs (two SEM within it). A result limited by
that spread is reported as unreachable with this sphere density and arrangement.

Cases are rotations x offsets x realisations: ``realisations`` N > 1 runs every case on N
platelet pairs (seeds + k x 1000, :mod:`.seeds`) and holds out the cases between them on N
pairs the fit never saw (seeds + N x 1000 on).

The calibrated law is a tabulated law (r_um, force_nN) without a linear contact branch: with a
tangential law it needs the exact-law pair style (the plugin backend), not the granular mapping.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from clayflow.errors import CalibrationError, LawError, ParameterError
from clayflow.geometry import build_platelet
from clayflow.laws.inverse import Group, invert, tabulated
from clayflow.laws.tables import tabulate, write_table
from clayflow.laws.targets import PlateletTarget
from clayflow.campaigns.calibrate.iterates import Iterates
from clayflow.campaigns.calibrate.seeds import realisation
from clayflow.campaigns.folder import campaign_folder
from clayflow.store import write_csv, write_text
from clayflow.protocols.pair.approach import FLAT_EDGE_TURN_DEG

#: sphere-law grid points of a calibrated law (from half the thickness to the cutoff)
LAW_POINTS = 1601
#: separations scanned per case during the refinement
SCAN_POINTS = 120
#: stop when an iterate is not at least this much better than the best one so far
IMPROVEMENT = 0.9
#: the target is smoothed over the first of these numbers of law-grid cells whose continuum
#: first guess tabulates (a kink in F(h), e.g. DLVO's at its hydration contact, makes the law
#: jump; the default DLVO edge-face target needs 2 cells)
TARGET_SMOOTHING_CELLS = (0.5, 1.0, 2.0, 4.0)
#: the error leaves this fraction of the scanned range above the target's zero-force separation
#: out: the curve is near vertical there (the zero-force separation is measured on its own)
ZERO_BAND = 0.02
#: penalties tried, in order, on a refinement's correction until the law tabulates
CORRECTION_SMOOTHING = (1e-6, 1e-4, 1e-3, 1e-2)

#: held-out cases of a single fitted rotation: this much beyond it (deg; half the paper's step)
HELD_OUT_ROTATION_STEP_DEG = 7.5
#: the mean of the cases counts as known to the tolerance when this many standard errors of
#: the mean fit inside it at every h (about 95 %)
STANDARD_ERRORS = 2.0

#: the columns of iterations.csv: one row per iterate (its law on the fitted cases), then one
#: row for the best law on the held-out cases
ITERATE_COLUMNS = ["iteration", "cases", "n_cases", "wall_s", "error_max", "error_rms", "spread",
                   "sem", "cases_needed", "zero_force_um",
                   "target_zero_force_um", "attraction_nN", "target_attraction_nN",
                   "barrier_nN", "target_barrier_nN"]


@dataclass
class NormalCalibration:
    """Iterations (errors, metrics, run folders) and the resulting law."""

    interaction: str
    pairs: list
    target: dict
    iterations: list = field(default_factory=list)
    law_csv: str = ""
    converged: bool = False
    message: str = ""
    target_smoothing_um: float = 0.0  # the target as calibrated: smoothed over this (um)
    target_smoothing_change: float = 0.0  # max |smoothed - given| / max |given| outside contact
    held_out: dict | None = None  # the best law on cases it was not fitted to (measure_iterate's keys)
    rim_as_row: bool = False  # edge-face: the inverse took the facing rim as its row
    realisations: int = 1  # platelet pairs every fitted case runs on (seeds + k x 1000)

    @property
    def best(self) -> dict:
        return min(self.iterations, key=lambda it: it["error_max"])

    def to_dict(self) -> dict:
        return {"interaction": self.interaction, "pairs": self.pairs, "target": self.target,
                "iterations": self.iterations, "law_csv": self.law_csv,
                "converged": self.converged, "message": self.message,
                "target_smoothing_um": self.target_smoothing_um,
                "target_smoothing_change": self.target_smoothing_change,
                "held_out": self.held_out, "rim_as_row": self.rim_as_row,
                "realisations": self.realisations}

    def rows(self) -> list[dict]:
        """The rows of iterations.csv: every iterate, then the held-out row."""
        return self.iterations + ([self.held_out] if self.held_out else [])


def calibrated_pairs(base) -> list[str]:
    """Type pairs that take the calibrated law: the interaction's own pair, and for face-face
    also the edge pairs that have no law of their own (the paper's one law for all contacts)."""
    if base.interaction == "face-face":
        return ["face-face"] + [p for p, law in (("edge-face", base.edge_face_law),
                                                 ("edge-edge", base.edge_edge_law)) if law is None]
    return [base.interaction]


def continuum_groups(base, rim_as_row: bool = False) -> list[Group]:
    """The driven platelet's spheres as groups against the fixed layer (see laws.inverse).

    ``rim_as_row`` (edge-face): the facing rim's spheres at their lattice sites' height, not
    where they are (what a jittered rim needs, see :func:`calibrate_normal`)."""
    small = build_platelet(base.small)
    n_big = base.big.face_density_per_um2
    pair_of = {True: "edge-face", False: "face-face"}  # a driven sphere against face spheres
    if base.interaction == "face-face":
        n_edge = small.n_edge
        return [Group(small.n_spheres - n_edge, 0.0, "face-face", "sheet", n_big),
                Group(n_edge, 0.0, "edge-face", "sheet", n_big)]
    if base.interaction == "edge-face":
        rim_v = small.site_uv[:, 1].min()
        facing = small.is_edge & (small.site_uv[:, 1] < rim_v + 1e-9 * base.small.spacing_um)
        v = np.where(facing & rim_as_row, small.site_uv[:, 1], small.uv[:, 1])
        heights = v - rim_v
        return [Group(float(count), z, pair_of[edge], "sheet", n_big)
                for (z, edge), count in _rows(heights, small.is_edge, base.max_cutoff_um).items()]
    turned_big = build_platelet(replace(base.big, rotation_deg=FLAT_EDGE_TURN_DEG))
    turned_small = build_platelet(replace(base.small, rotation_deg=FLAT_EDGE_TURN_DEG))
    # rows parallel to the facing rims, binned by distance from them; for the fixed platelet a
    # bin's line density is its count over the hexagon's chord there (s + 2 d / sqrt(3) from a
    # flat edge of side s): 1 / l for a lattice row, and right for Poisson-disk faces too
    depth = turned_big.site_uv[:, 0].max() - turned_big.site_uv[:, 0]
    height = turned_small.site_uv[:, 0] - turned_small.site_uv[:, 0].min()
    side = base.big.diameter_um / 2 + base.big.rim_offset
    fixed_rows = _rows(depth, turned_big.is_edge, base.max_cutoff_um)
    driven_rows = _rows(height, turned_small.is_edge, base.max_cutoff_um)
    spacing = base.big.spacing_um
    cross = math.sin(math.radians(base.rotations_deg[0]))
    groups = []
    coplanar = {}  # (height, pair): driven spheres x fixed line density; the row kernel is
    # linear in both, so the row pairs at one distance and of one law are one group
    for (zf, edge_f), count_f in fixed_rows.items():
        density = count_f / (side + 2 * zf / math.sqrt(3))
        for (zd, edge_d), count_d in driven_rows.items():
            pair = {(True, True): "edge-edge", (False, False): "face-face"}.get(
                (edge_d, edge_f), "edge-face")
            if abs(cross) < 1e-12:
                key = (round(zd + zf, 12), pair)
                coplanar[key] = coplanar.get(key, 0.0) + count_d * density
            elif zd == 0 and zf == 0:
                groups.append(Group(1.0, 0.0, pair, "cross", density / (spacing * abs(cross))))
    return groups + [Group(1.0, z, pair, "row", weight) for (z, pair), weight in coplanar.items()]


def _rows(heights: np.ndarray, is_edge: np.ndarray, reach_um: float, resolution_um: float = 2e-3):
    """{(row height um, edge?): sphere count} for rows within reach, heights binned."""
    rows = {}
    binned = np.round(heights / resolution_um) * resolution_um
    for z, edge in zip(binned, is_edge):
        if z < reach_um:
            rows[(float(z), bool(edge))] = rows.get((float(z), bool(edge)), 0) + 1
    return rows


def calibrate_normal(base, target: PlateletTarget, out_dir, tolerance: float = 0.005,
                     max_iterations: int = 6, progress=None,
                     overwrite: bool = False, realisations: int = 1) -> NormalCalibration:
    """Calibrate the sphere law of ``base``'s interaction to ``target`` (module docstring).

    ``base`` is an :class:`~clayflow.protocols.pair.approach.ApproachProtocol`: platelets,
    arrangement, interaction, rotations and offsets, and the known laws of the other pairs;
    ``realisations`` the platelet pairs each case runs on (held out on as many others).
    Returns the calibration (``law_csv`` loads with ``--law``); raises
    :class:`CalibrationError` when the target is out of reach, keeping every iterate.
    """
    if not (isinstance(tolerance, (int, float)) and 0 < tolerance < 1):
        raise ParameterError("tolerance", tolerance, "a fraction of max |F| in (0, 1)")
    if not (isinstance(max_iterations, int) and max_iterations >= 0):
        raise ParameterError("max_iterations", max_iterations, "an integer >= 0")
    if not (isinstance(realisations, int) and realisations >= 1):
        raise ParameterError("realisations", realisations, "an integer >= 1")
    if target.interaction != base.interaction:
        raise ParameterError("target interaction", target.interaction,
                             f"the protocol's interaction ({base.interaction})")

    inputs = {"base": base.to_dict(), "target": target.to_dict(), "tolerance": tolerance,
              "max_iterations": max_iterations}
    if realisations > 1:  # a single realisation keeps the inputs (and folders) it always had
        inputs["realisations"] = realisations
    with campaign_folder(out_dir, "calibrate-normal", inputs, overwrite=overwrite):
        return _calibrate(base, target, Path(out_dir), tolerance, max_iterations,
                          progress or (lambda text: None), overwrite, realisations)


def _calibrate(base, target, out_dir: Path, tolerance: float, max_iterations: int, say,
               overwrite: bool, realisations: int) -> NormalCalibration:
    iterates = Iterates(out_dir, "iterations.csv", ITERATE_COLUMNS, overwrite)
    thickness = base.thickness_um
    given = target
    pairs = calibrated_pairs(base)
    known = {p: law for p, law in base.laws.items() if p not in pairs}
    rc = thickness + target.range_um
    grid = np.linspace(0.5 * thickness, rc, LAW_POINTS)
    h_grid = grid[:-1] - thickness  # the platelet curve at the grid points (laws.inverse)
    result = NormalCalibration(base.interaction, pairs, given.to_dict(), realisations=realisations)
    # the spheres where they are; for edge-face, if that cannot be tabulated, the facing rim as
    # its row. A jittered rim lies up to j l / 2 off its row, and the inverse of rows a few nm
    # apart is a recurrence that amplifies a 2 nm oscillation into the law (jitter 0.4: table
    # interpolation error 5 % of max |F|); the refinement measures the real rim instead
    for rim_as_row in (False, True) if base.interaction == "edge-face" else (False,):
        groups = [replace(g, pair="calibrated") if g.pair in pairs else g
                  for g in continuum_groups(base, rim_as_row)]
        try:
            target, first, result.target_smoothing_um = _first_guess(
                given, groups, known, grid, thickness, base.table_points)
            break
        except CalibrationError as exc:
            failure = exc
    else:
        result.message = str(failure)
        iterates.save(result, result.rows())
        raise failure
    result.rim_as_row = rim_as_row
    if rim_as_row:
        say("the first guess takes the facing rim as its row (its spheres where they are "
            "cannot be inverted into a law a table carries)")
    result.target_smoothing_change = _relative_change(target, given)
    if result.target_smoothing_um > 1.01 * TARGET_SMOOTHING_CELLS[0] * (grid[1] - grid[0]):
        say(f"target smoothed over {result.target_smoothing_um:.2g} um so that the first guess "
            f"tabulates (it moves by {result.target_smoothing_change:.2g} of max |F| outside contact)")
    scan = _scan_separations(target, base.end_separation_um)
    force, step, previous = first, 1.0, math.inf
    given.write_csv(out_dir / "target.csv")
    fitted = range(realisations)
    laws_tried = {}
    for k in range(max_iterations + 1):
        law = tabulated(grid, force, source=f"calibrated to {target.source} (iteration {k})")
        laws_tried[k] = law
        started = time.perf_counter()
        try:
            h, forces, run_dir = _run_cases(iterates, _trial(base, pairs, law, scan),
                                            f"iterations/iter_{k:02d}", fitted)
        except LawError as exc:
            if not result.iterations:
                result.message = f"the first run refused its law: {exc}"
                iterates.save(result, result.rows())
                raise CalibrationError(result.message) from None
            result.message = (f"the corrected law of iteration {k} cannot be tabulated ({exc}): "
                              "the target needs sharper features than a sphere law can carry")
            break
        record = measure_iterate(k, h, forces, target, run_dir, tolerance)
        record.update(cases="fitted", wall_s=time.perf_counter() - started)
        law_csv = out_dir / "iterations" / f"iter_{k:02d}" / "law.csv"
        _write_law_csv(law, law_csv)
        record["law_csv"] = str(law_csv)
        result.iterations.append(record)
        say(f"iteration {k}: error max {record['error_max']:.3g} rms {record['error_rms']:.3g} "
            f"of max |F|; zero force {record['zero_force_um']:.5f} um (target "
            f"{record['target_zero_force_um']:.5f}); attraction {record['attraction_nN']:.4g} nN "
            f"(target {record['target_attraction_nN']:.4g}); spread {record['spread']:.3g}; "
            f"standard error of the mean {record['sem']:.3g} ({record['n_cases']} cases)")
        iterates.save(result, result.rows())
        if record["error_max"] <= tolerance:
            result.converged, result.message = True, f"within {tolerance:g} after {k} refinements"
            break
        best_before = min((it["error_max"] for it in result.iterations[:-1]), default=math.inf)
        if record["error_max"] > previous:
            if step < 0.3:
                result.message = "diverging: the error grew although the step was halved"
                break
            step *= 0.5
        elif record["error_max"] > IMPROVEMENT * best_before and k > 0:
            result.message = "the error stopped improving"
            break
        previous = record["error_max"]
        residual = _smooth_residual(h, target.force(h) - forces.mean(axis=0), h_grid,
                                    target.zero_force_um())
        force = _corrected(force, step, groups, residual, h_grid, thickness, grid, base.table_points)
    best = result.best
    held = _held_out(base, pairs, laws_tried[best["iteration"]], scan, target, iterates,
                     best["iteration"], realisations, tolerance)
    result.held_out = held
    seeds = (f", {realisations} realisations the fit never saw" if realisations > 1 else "")
    say(f"held out ({held['n_cases']} cases: rotations {_listed(held['rotations_deg'])} deg, "
        f"offsets {_listed(held['offsets_um'])} um{seeds}): error max {held['error_max']:.3g} rms "
        f"{held['error_rms']:.3g} of max |F|, against {best['error_max']:.3g} rms "
        f"{best['error_rms']:.3g} on the {best['n_cases']} fitted cases (iteration "
        f"{best['iteration']}); spread {held['spread']:.3g}; standard error of the held-out "
        f"mean {held['sem']:.3g}; {held['wall_s']:.1f} s")
    sampling = sampling_note(best, tolerance, len(base.case_tags()))
    if sampling:
        say(sampling)
    result.law_csv = str(out_dir / "law.csv")
    write_text(result.law_csv, Path(best["law_csv"]).read_text())
    write_table(tabulate(_read_law(result.law_csv), 0.5 * thickness, base.table_points), out_dir / "law.table",
                header=f"calibrated sphere law ({', '.join(pairs)}) for {target.source}")
    iterates.save(result, result.rows())
    if result.converged and held["error_max"] > tolerance:
        result.converged = False
        result.message = (
            f"the held-out error {held['error_max']:.3g} of max |F| is above the tolerance "
            f"{tolerance:g} (fitted {best['error_max']:.3g} on {best['n_cases']} cases, held out "
            f"on {held['n_cases']} between them): the fitted cases do not stand for the cases "
            f"between them (spread across held-out cases {held['spread']:.3g}); fit more cases "
            f"(--rotations, --offsets, --realisations) or make the cases repeat: {_remedy(base)}"
            + (f"; {sampling}" if sampling else ""))
        iterates.save(result, result.rows())
        raise CalibrationError(f"{result.message}; iterates and the best law in {out_dir}")
    if not result.converged:
        limit = ("what a sphere law can resolve" if "tabulated" in result.message
                 else "the jittered rim" if _rough_rim(base)
                 else "the spread across rotations and offsets" if best["spread"] > 0.5 * best["error_max"]
                 else "the continuum inverse")
        result.message = (f"{result.message or 'iterations used up'}: best error {best['error_max']:.3g} "
                          f"(iteration {best['iteration']}) > {tolerance:g}, limited by {limit} "
                          f"(spread {best['spread']:.3g}; held out {held['error_max']:.3g})")
        if limit.startswith(("the spread", "what", "the jittered")):
            result.message += ("; the target is out of reach with this sphere density and "
                               f"arrangement: {_remedy(base)}")
        if sampling:
            result.message += f"; {sampling}"
        iterates.save(result, result.rows())
        raise CalibrationError(f"{result.message}; iterates and the best law in {out_dir}")
    if sampling:
        result.message += f"; {sampling}"
        iterates.save(result, result.rows())
    return result


def sampling_note(record: dict, tolerance: float, cases_per_realisation: int) -> str:
    """What the fitted cases' spread says about their mean, when it is not known to the
    tolerance (:data:`STANDARD_ERRORS` standard errors of the mean do not fit inside it):
    how many cases and realisations would make it so; empty otherwise or for a single case.

    >>> sampling_note({"n_cases": 12, "sem": 0.01, "cases_needed": 192}, 0.005, 12)
    'the mean of the 12 fitted cases is known to 0.02 of max |F| (2 standard errors of the mean) against the tolerance 0.005: a mean known to the tolerance needs about 192 cases (16 realisations of these 12 rotations x offsets, --realisations 16)'
    """
    sem = record["sem"]
    if not math.isfinite(sem) or STANDARD_ERRORS * sem <= tolerance:
        return ""
    needed = record["cases_needed"]
    per = math.ceil(needed / cases_per_realisation)
    return (f"the mean of the {record['n_cases']} fitted cases is known to "
            f"{STANDARD_ERRORS * sem:.2g} of max |F| ({STANDARD_ERRORS:g} standard errors of the "
            f"mean) against the tolerance {tolerance:g}: a mean known to the tolerance needs "
            f"about {needed} cases ({per} realisations of these {cases_per_realisation} rotations "
            f"x offsets, --realisations {per})")


def held_out_cases(base) -> tuple[tuple, tuple]:
    """(rotations deg, offsets um) of the held-out cases: between the fitted ones.

    Rotations: the midpoints of consecutive fitted rotations and half a gap beyond the last
    (a single rotation: :data:`HELD_OUT_ROTATION_STEP_DEG` beyond it; edge-edge keeps a single
    cross angle, which sets the scene). Offsets of edge interactions the same way (a single
    offset: half a lattice spacing beyond it); face-face keeps its offsets. As many cases as
    fitted where both lists have more than one value.

    >>> from clayflow.protocols.pair.approach import ApproachProtocol
    >>> held_out_cases(ApproachProtocol(interaction="edge-face", rotations_deg=(0.0, 30.0, 60.0),
    ...                                 offsets_um=(0.0,)))
    ((15.0, 45.0, 75.0), (0.0125,))
    """
    single_rotation = None if base.interaction == "edge-edge" else HELD_OUT_ROTATION_STEP_DEG
    rotations = _between(base.rotations_deg, single_rotation)
    offsets = (tuple(base.offsets_um) if base.interaction == "face-face"
               else _between(base.offsets_um, 0.5 * base.small.spacing_um))
    return rotations, offsets


def _between(values, single_step) -> tuple:
    """Midpoints of the sorted values and half the last gap beyond the last; one value:
    ``single_step`` beyond it (itself if None)."""
    v = sorted(set(float(x) for x in values))
    if len(v) == 1:
        return (v[0] + (single_step or 0.0),)
    return tuple(round(0.5 * (a + b), 12) for a, b in zip(v, v[1:])) + (
        round(v[-1] + 0.5 * (v[-1] - v[-2]), 12),)


def _listed(values) -> str:
    return ",".join(f"{x:g}" for x in values)


def _trial(base, pairs, law, scan, **cases):
    """The static scan of ``base``'s cases (or ``cases``) with ``law`` on the calibrated pairs."""
    laws = {p: law for p in pairs}
    return replace(base, method="static", separations_um=tuple(scan), crop=True,
                   law=laws.get("face-face", base.law),
                   edge_face_law=laws.get("edge-face", base.edge_face_law),
                   edge_edge_law=laws.get("edge-edge", base.edge_edge_law),
                   start_separation_um=None, **cases)


def _held_out(base, pairs, law, scan, target, iterates, iteration: int, realisations: int,
              tolerance: float) -> dict:
    """The law of ``iteration`` on the held-out cases (:func:`held_out_cases`): one static-scan
    run on the fitted platelets, or with several realisations one on each of as many others."""
    rotations, offsets = held_out_cases(base)
    protocol = _trial(base, pairs, law, scan, rotations_deg=rotations, offsets_um=offsets)
    indices = range(realisations, 2 * realisations) if realisations > 1 else range(1)
    started = time.perf_counter()
    h, forces, run_dir = _run_cases(iterates, protocol, "held-out", indices)
    record = measure_iterate(iteration, h, forces, target, run_dir, tolerance)
    record.update(cases="held-out", wall_s=time.perf_counter() - started,
                  rotations_deg=list(rotations), offsets_um=list(offsets),
                  realisations=list(indices))
    return record


def _run_cases(iterates, protocol, name: str, indices):
    """(h um, forces nN [case, h], folder) of ``protocol`` on the realisations ``indices``
    (:func:`.seeds.realisation`): one static-scan run each, into ``name`` for realisation 0
    alone, ``name/r<k>`` otherwise."""
    alone = list(indices) == [0]
    forces = []
    for k in indices:
        run = iterates.run(realisation(protocol, k), name if alone else f"{name}/r{k}")
        h, run_forces = case_forces(run.analysis.curves)
        forces.append(run_forces)
    return h, np.vstack(forces), run.folder.path if alone else Path(iterates.out_dir) / name


def _rough_rim(base) -> bool:
    """An edge interaction whose rims are jittered across their row (not Poisson disks)."""
    return (base.interaction != "face-face" and base.small.arrangement == "jitter"
            and base.small.jitter > 0)


def _remedy(base) -> str:
    """What to change when the spread across cases limits a calibration of ``base``."""
    small = base.small
    if base.interaction == "face-face":
        return ("use a finer spacing or an arrangement without lattice order (poisson-disk, "
                "jitter 0.8)")
    if _rough_rim(base):
        return (f"use --arrangement poisson-disk (straight rims): jitter {small.jitter:g} moves "
                f"rim spheres up to {0.5 * small.jitter * small.spacing_um:.2g} um off their row, "
                "so the few that stick out touch first, differently in every case")
    if base.interaction == "edge-face" and not small.fixed_rim_corners:
        return ("keep the rim's corners on their sites (--fixed-rim-corners: jittered corners "
                "leave the facing row and carry most of the edge-face spread, sd 17 % of max |F| "
                "across cases against 7.7 % on the default scene) and fit more realisations "
                "(--realisations)")
    if base.interaction == "edge-edge" and small.rim_spheres_per_spacing < 8:
        return ("use denser rims (--rim-spheres-per-spacing 8 --fixed-rim-corners: coplanar "
                "edge-edge sd 0.35 % of max |F| across cases against 39 % on the default scene)")
    return "fit more realisations (--realisations) or use a finer spacing"


def _first_guess(given: PlateletTarget, groups, known, grid, thickness_um: float,
                 table_points: int):
    """(smoothed target, first-guess cell forces nN, smoothing um): the continuum inverse of the target
    smoothed over the fewest law cells (:data:`TARGET_SMOOTHING_CELLS`) whose law passes the
    table check; :class:`CalibrationError` with where the law turns too sharply if none does."""
    from clayflow.laws.tables import check_table

    h_grid = grid[:-1] - thickness_um
    cell_um = float(grid[-1] - grid[0]) / LAW_POINTS  # about one cell (as every target has been)
    for cells in TARGET_SMOOTHING_CELLS:
        target = given.smoothed(cells * cell_um)
        force = invert(groups, "calibrated", target.force(h_grid), h_grid, thickness_um, grid, known)
        law = tabulated(grid, force, source="first guess")
        try:
            check_table(law, tabulate(law, grid[0], table_points))
            return target, force, cells * cell_um
        except LawError as exc:
            failure = exc
    kink = int(np.argmax(np.abs(np.diff(force, 2)))) + 1
    r_kink = float(0.5 * (grid[kink] + grid[kink + 1]))
    raise CalibrationError(
        f"the continuum first guess cannot be tabulated even with the target smoothed over "
        f"{cells * cell_um:.2g} um ({str(failure).split(';')[0]}): its sphere law turns sharpest at r = "
        f"{r_kink:.5f} um (h = r - thickness = {r_kink - thickness_um:.5f} um for two spheres "
        f"facing each other); the target changes there faster than a sphere law on "
        f"{LAW_POINTS} points from {grid[0]:g} to {grid[-1]:.4g} um carries: widen that feature")


def _relative_change(target: PlateletTarget, given: PlateletTarget) -> float:
    """max |target - given| / max |given| outside the given target's contact branch."""
    h = np.linspace(given.h_um[0], given.range_um, 4000)
    zero = given.zero_force_um()
    beyond = h >= (zero + ZERO_BAND * float(np.ptp(h)) if math.isfinite(zero) else h[0])
    wanted = given.force(h)[beyond]
    return float(np.abs(target.force(h)[beyond] - wanted).max() / max(np.abs(wanted).max(), 1e-300))


def _corrected(force, step, groups, residual, h_grid, thickness, grid, table_points):
    """The law plus the inverse of the residual, smoothed more and more until it tabulates
    within the table check (a rough correction would stop the next run); unchanged law plus
    the least smooth correction if none does (the next run then reports why)."""
    from clayflow.laws.tables import check_table

    for smoothing in CORRECTION_SMOOTHING:
        candidate = force + step * invert(groups, "calibrated", residual, h_grid, thickness, grid,
                                          smoothing=smoothing)
        law = tabulated(grid, candidate, source="candidate")
        try:
            check_table(law, tabulate(law, 0.5 * thickness, table_points))
            return candidate
        except LawError:
            continue
    return candidate


def _scan_separations(target: PlateletTarget, end_um: float) -> np.ndarray:
    """Scan points spread along the target curve, from just inside its range to ``end_um``."""
    from clayflow.laws.curves import scan_separations

    h = np.linspace(end_um, target.range_um, 2000)
    return scan_separations(h, target.force(h), target.range_um, end_um, SCAN_POINTS)


def _smooth_residual(h: np.ndarray, residual: np.ndarray, h_grid: np.ndarray,
                     zero_um: float) -> np.ndarray:
    """The residual at the scan points, interpolated onto the law grid, tapered to zero over
    the last 5 % before the end of the scanned range (the law must vanish smoothly at its
    cutoff) and inside the target's zero-force separation (the contact branch, where the error
    is not measured: a steep residual there would reshape the whole law), then smoothed over
    the typical scan spacing (a piecewise-linear residual would put jumps into the law)."""
    order = np.argsort(h)
    on_grid = np.interp(h_grid, h[order], residual[order], left=0.0, right=0.0)
    top, span = float(h.max()), float(np.ptp(h))
    taper = np.clip((top - h_grid) / (0.05 * span), 0.0, 1.0)
    if math.isfinite(zero_um):
        taper *= np.clip((h_grid - zero_um) / (0.05 * span) + 1.0, 0.0, 1.0)
    on_grid *= taper * taper * (3 - 2 * taper)
    sigma = max(float(np.median(np.diff(h[order]))), 0.01 * float(np.ptp(h)))
    step = float(h_grid[1] - h_grid[0])
    half = max(int(round(3 * sigma / step)), 1)
    x = np.arange(-half, half + 1) * step
    kernel = np.exp(-0.5 * (x / sigma) ** 2)
    return np.convolve(on_grid, kernel / kernel.sum(), mode="same")


def case_forces(curves: dict):
    """(h um, forces nN [case, h]) of static scans at the same separations."""
    rows = list(curves.values())
    h = np.array([r["separation_um"] for r in rows[0]])
    return h, np.array([[r["normal_force_nN"] for r in case] for case in rows])


def measure_iterate(k: int, h, forces, target: PlateletTarget, run_dir, tolerance: float) -> dict:
    """An iterate's record: the mean over cases against the target (module docstring), the
    spread and standard error of the mean, and the cases a mean within ``tolerance`` needs."""
    from clayflow.laws.curves import curve_metrics

    mean, n = forces.mean(axis=0), forces.shape[0]
    spread = forces.max(axis=0) - forces.min(axis=0)
    sd = forces.std(axis=0, ddof=1) if n > 1 else np.full(h.shape, math.nan)

    zero_target = target.zero_force_um()
    beyond = h >= ((zero_target + ZERO_BAND * float(np.ptp(h))) if math.isfinite(zero_target)
                   else h.min())
    wanted = target.force(h)
    scale = max(float(np.abs(wanted[beyond]).max()), 1e-300)
    err = np.abs(mean - wanted)[beyond] / scale
    got, want = curve_metrics(h, mean), curve_metrics(h, wanted)  # both at the scan points
    sd_max = float(sd[beyond].max() / scale)
    return {"iteration": k, "n_cases": n, "error_max": float(err.max()),
            "error_rms": float(np.sqrt((err ** 2).mean())),
            "spread": float(spread[beyond].max() / scale), "sem": sd_max / math.sqrt(n),
            "cases_needed": (math.ceil((STANDARD_ERRORS * sd_max / tolerance) ** 2)
                             if math.isfinite(sd_max) else None),
            "zero_force_um": got["zero_force_separation_um"],
            "target_zero_force_um": want["zero_force_separation_um"],
            "attraction_nN": got["peak_attraction_nN"], "target_attraction_nN": want["peak_attraction_nN"],
            "barrier_nN": got["peak_repulsion_nN"], "target_barrier_nN": want["peak_repulsion_nN"],
            "run_dir": str(run_dir)}


def _write_law_csv(law, path: Path) -> None:
    write_csv(path, ["r_um", "force_nN"], [{"r_um": r, "force_nN": f}
                                          for r, f in zip(law.r_um, law.force_nN)])


def _read_law(path):
    from clayflow.laws import TabulatedLaw

    return TabulatedLaw.from_csv(path)
