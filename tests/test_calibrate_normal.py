"""Normal-law calibration: targets, continuum inverses, refinement, type pairs, edge scenes."""

import csv
import json
import math

import numpy as np
import pytest

from clayflow.campaigns.calibrate.normal import calibrate_normal, continuum_groups
from clayflow.deck import pair_values
from clayflow.errors import CalibrationError, LawError
from clayflow.geometry import PlateletSpec
from clayflow.laws import BarrierWellLaw, LinearSpringLaw, TangentialLaw
from clayflow.laws.inverse import Group, cell_centres, invert, platelet_force
from clayflow.laws.targets import (PlateletTarget, dlvo_pressure, grahame_potential_mV,
                                   shape_target)
from helpers import load_deck

K, R0, T = 20.0, 0.05, 0.04
SPRING = LinearSpringLaw(contact_distance_um=R0, stiffness_nN_per_um=K)


def _closed_form(kernel: str, d: np.ndarray, density: float) -> np.ndarray:
    """Platelet-level force of the linear spring F = k (r0 - r), in closed form."""
    if kernel == "row":  # 2 lambda D k [r0 acosh(r0/D) - sqrt(r0^2 - D^2)]
        return 2 * density * d * K * (R0 * np.arccosh(R0 / d) - np.sqrt(R0 ** 2 - d ** 2))
    return 2 * math.pi * density * d * K * (R0 - d) ** 2 / 2  # 2 pi n D E(D)


@pytest.mark.parametrize("kernel,density", [("sheet", 1848.0), ("row", 40.0), ("cross", 1600.0)])
def test_continuum_forward_and_inverse_against_a_closed_form(kernel, density):
    grid = np.linspace(0.02, R0, 801)
    h = grid[:-1] - T
    exact = _closed_form(kernel, h + T, density)
    group = [Group(3.0, 0.0, "ff", kernel, density)]
    forward = platelet_force(group, {"ff": SPRING}, h, T, grid)
    np.testing.assert_allclose(forward, 3.0 * exact, atol=2e-4 * np.abs(3.0 * exact).max())
    recovered = invert(group, "ff", 3.0 * exact, h, T, grid)
    np.testing.assert_allclose(recovered, SPRING.force(cell_centres(grid)), atol=1e-3 * K * R0)


def test_the_inverse_subtracts_the_known_pairs():
    grid = np.linspace(0.02, 0.064, 601)
    h = grid[:-1] - T
    groups = [Group(200.0, 0.0, "face-face", "sheet", 1848.0),
              Group(30.0, 0.0, "edge-face", "sheet", 1848.0),
              Group(20.0, 0.0217, "face-face", "sheet", 1848.0)]
    laws = {"face-face": BarrierWellLaw(), "edge-face": BarrierWellLaw(well_depth_nN=0.02)}
    total = platelet_force(groups, laws, h, T, grid)
    ef = invert(groups, "edge-face", total, h, T, grid, known={"face-face": laws["face-face"]})
    ref = laws["edge-face"].force(cell_centres(grid))
    inside = cell_centres(grid) < 0.063
    np.testing.assert_allclose(ef[inside], ref[inside], atol=2e-3 * np.abs(ref).max())


def test_targets_vanish_at_their_range_and_dlvo_follows_its_formulas():
    shape = shape_target()
    assert shape.force(shape.range_um) == 0 and shape.zero_force_um() == pytest.approx(0.002, abs=2e-5)
    assert min(shape.force_nN) == pytest.approx(-34.0, rel=0.01)
    # DLVO: a pure van der Waals term between thick plates approaches -A / (6 pi h^3)
    h = 0.002
    p = dlvo_pressure([h], 1e-20, 1.0, (0.0, 0.0), thickness_um=100.0)[0]
    assert p == pytest.approx(-1e-20 / (6 * math.pi * (h * 1e-6) ** 3) / 1e3, rel=1e-6)
    # opposite surface potentials turn the double layer attractive
    same = dlvo_pressure([0.01], 0.0, 0.005, (-40.0, -40.0), 0.04)[0]
    opposite = dlvo_pressure([0.01], 0.0, 0.005, (40.0, -40.0), 0.04)[0]
    assert same > 0 and opposite == pytest.approx(-same)
    # the Grahame equation: a potential's charge gives back the potential
    sigma = 0.01
    psi = grahame_potential_mV(sigma, 0.005)
    assert 0 < psi < 200
    assert grahame_potential_mV(-sigma, 0.005) == pytest.approx(-psi)
    with pytest.raises(LawError, match="must be 0"):
        PlateletTarget("face-face", (0.0, 0.01, 0.02, 0.03), (1.0, -1.0, 0.5, 0.2))


def _scaled_shape(base):
    area = base.small.area_um2 / PlateletSpec(1.0).area_um2
    return shape_target(attraction_nN=34 * area, barrier_nN=15.5 * area,
                        contact_stiffness_nN_per_um=30000 * area)


@pytest.mark.lammps
def test_refinement_fits_but_the_held_out_error_decides(small_protocol, tmp_path):
    # two rotations of small jittered platelets: the refinement fits their mean to 1 %, the
    # rotations between them are further off, and the tolerance is judged on those
    base = small_protocol(jitter=0.8, rotations=(0.0, 40.0), big=PlateletSpec(0.6, seed=11))
    target = _scaled_shape(base)
    with pytest.raises(CalibrationError, match="held-out error .* above the tolerance 0.01"):
        calibrate_normal(base, target, tmp_path / "cal", tolerance=0.01, max_iterations=4)
    saved = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    first = saved["iterations"][0]
    best = min(saved["iterations"], key=lambda it: it["error_max"])
    held = saved["held_out"]
    assert best["error_max"] <= 0.01 and best["error_max"] < 0.5 * first["error_max"]
    assert best["zero_force_um"] == pytest.approx(best["target_zero_force_um"], abs=5e-5)
    assert held["rotations_deg"] == [20.0, 60.0] and held["n_cases"] == 2
    assert held["iteration"] == best["iteration"] and held["error_max"] > 2 * best["error_max"]
    assert not saved["converged"] and "held-out" in saved["message"]
    rows = list(csv.DictReader((tmp_path / "cal" / "iterations.csv").open()))
    assert [r["cases"] for r in rows] == ["fitted"] * len(saved["iterations"]) + ["held-out"]
    assert float(rows[-1]["error_max"]) == pytest.approx(held["error_max"], rel=1e-8)
    law_csv = tmp_path / "cal" / "law.csv"
    assert law_csv.read_text().startswith("r_um,force_nN") and (tmp_path / "cal" / "law.table").is_file()
    # the same calibration again resumes: every iterate is kept, none rerun (each was rerun)
    stamps = {p: p.stat().st_mtime_ns for p in (tmp_path / "cal").glob("**/raw/*/forces.dat")}
    with pytest.raises(CalibrationError, match="held-out"):
        calibrate_normal(base, target, tmp_path / "cal", tolerance=0.01, max_iterations=4)
    assert len(stamps) == 2 * len(saved["iterations"]) + 2
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items())


@pytest.mark.lammps
def test_a_held_out_error_within_the_tolerance_calibrates(small_protocol, tmp_path):
    base = small_protocol(rotations=(0.0, 20.0, 40.0), big=PlateletSpec(0.6, seed=11, arrangement="poisson-disk"),
                          small=PlateletSpec(0.3, seed=12, arrangement="poisson-disk"))
    result = calibrate_normal(base, _scaled_shape(base), tmp_path / "ok", tolerance=0.08)
    held, best = result.held_out, result.best
    assert result.converged and held["error_max"] <= 0.08
    assert held["rotations_deg"] == [10.0, 30.0, 50.0] and held["n_cases"] == 3
    # measured on other cases, not a copy: same target, other curves
    assert held["error_max"] != best["error_max"] and held["run_dir"].endswith("held-out")
    assert 0.2 < held["error_max"] / best["error_max"] < 5


def test_held_out_cases_lie_between_the_fitted_ones():
    from clayflow.campaigns.calibrate.normal import held_out_cases
    from clayflow.protocols.pair.approach import PAPER_ROTATIONS_DEG, ApproachProtocol

    rotations, offsets = held_out_cases(ApproachProtocol())
    assert rotations == tuple(7.5 + 15 * k for k in range(12)) and offsets == (0.0,)
    assert not set(rotations) & set(PAPER_ROTATIONS_DEG)
    ee = ApproachProtocol(interaction="edge-edge", rotations_deg=(0.0,),
                          offsets_um=(0.0, 0.004, 0.008, 0.012))
    assert held_out_cases(ee) == ((0.0,), (0.002, 0.006, 0.01, 0.014))  # still coplanar
    ef = ApproachProtocol(interaction="edge-face", rotations_deg=(0.0, 30.0, 60.0, 90.0),
                          offsets_um=(0.0, 0.006, 0.012))
    assert held_out_cases(ef) == ((15.0, 45.0, 75.0, 105.0), (0.003, 0.009, 0.015))


@pytest.mark.lammps
def test_an_unreachable_target_stops_with_its_cause(small_protocol, tmp_path):
    # regular lattices at an aligned and a misaligned rotation: their curves differ by more
    # than any single law can fix
    base = small_protocol(jitter=0.0, rotations=(0.0, 30.0), big=PlateletSpec(0.6, seed=11))
    area = base.small.area_um2 / PlateletSpec(1.0).area_um2
    target = shape_target(attraction_nN=34 * area, barrier_nN=15.5 * area,
                          contact_stiffness_nN_per_um=30000 * area)
    with pytest.raises(CalibrationError, match="limited by the spread.*out of reach"):
        calibrate_normal(base, target, tmp_path / "no", tolerance=1e-3, max_iterations=2)
    assert (tmp_path / "no" / "calibration.json").is_file()
    # a target sharper than any sphere law can carry
    sharp = shape_target(attraction_nN=3.0, attraction_um=0.0025, barrier_nN=1.0,
                         barrier_um=0.0035, range_um=0.004, contact_stiffness_nN_per_um=3000.0)
    with pytest.raises(CalibrationError, match="faster than a sphere law") as caught:
        calibrate_normal(base, sharp, tmp_path / "sharp")
    assert "n_points" not in str(caught.value)  # no option sets it


@pytest.mark.lammps
def test_each_type_pair_law_acts_on_its_own_sphere_pair(tmp_path):
    laws = {"face-face": LinearSpringLaw(0.05, 10.0), "edge-face": LinearSpringLaw(0.05, 20.0),
            "edge-edge": LinearSpringLaw(0.05, 40.0)}
    values = pair_values(laws, {pair: TangentialLaw() for pair in laws}, "table", tmp_path / "tables",
                         0.02, 2000)
    deck = tmp_path / "pairs.lmp"
    lines = ["units micro", "atom_style sphere", "boundary f f f", "atom_modify map array",
             "region box block -1 1 -1 1 -1 1", "create_box 2 box"]
    # three far-apart pairs of spheres at r = 0.04 um: types (1,1), (1,2), (2,2)
    for k, (ti, tj) in enumerate([(1, 1), (1, 2), (2, 2)]):
        lines += [f"create_atoms {ti} single {0.5 * k - 0.5} 0 0 units box",
                  f"create_atoms {tj} single {0.5 * k - 0.46} 0 0 units box"]
    lines += ["pair_style table linear 2000"]
    lines += [line.replace("${deck}", str(tmp_path)) for line in values["pair_coeffs"].splitlines()]
    lines += ["neighbor 0.005 bin"]
    deck.write_text("\n".join(lines) + "\n")
    lmp = load_deck(deck, tmp_path, tmp_path / "out")
    try:
        lmp.command("run 0")
        f = lmp.numpy.extract_atom("f")[:6]
        order = np.argsort(lmp.numpy.extract_atom("id")[:6])
        fx = f[order, 0]
    finally:
        lmp.close()
    for k, pair in enumerate(laws):
        expected = float(laws[pair].force(0.04))
        assert fx[2 * k + 1] == pytest.approx(expected, rel=1e-4), pair  # repelled along +x
        assert fx[2 * k] == pytest.approx(-expected, rel=1e-4)


@pytest.mark.lammps
@pytest.mark.parametrize("interaction,rotation", [("edge-face", 30.0), ("edge-edge", 0.0),
                                                  ("edge-edge", 90.0)])
def test_edge_scenes_keep_their_constraints(small_protocol, tmp_path, interaction, rotation):
    """The driven platelet stays perpendicular (edge-face) or coplanar / crossed (edge-edge)."""
    protocol = small_protocol(interaction=interaction, rotations=(rotation,), jitter=0.4,
                              method="dynamic", n_steps=2000, offsets_um=(0.003,))
    tag = protocol.case_tags()[0]
    protocol.write_deck(tmp_path / "deck")
    lmp = load_deck(tmp_path / "deck" / f"{tag}.lmp", tmp_path / "deck", tmp_path / "raw")
    try:
        n = lmp.get_natoms()
        order = np.argsort(lmp.numpy.extract_atom("id")[:n])
        small = lmp.numpy.extract_atom("molecule")[:n][order] == 2
        x0 = lmp.numpy.extract_atom("x")[:n][order][small].copy()
        normal0 = np.linalg.svd(x0 - x0.mean(axis=0))[2][-1]
        for _ in range(4):
            lmp.command("run 500")
        order = np.argsort(lmp.numpy.extract_atom("id")[:n])
        x = lmp.numpy.extract_atom("x")[:n][order][small]
        fn = lmp.extract_variable("fn")
    finally:
        lmp.close()
    assert abs(fn) > 1e-3, "the platelets never interacted: the test would prove nothing"
    normal = np.linalg.svd(x - x.mean(axis=0))[2][-1]
    # no rotation at all: edge-face stays perpendicular to the fixed face (normal in yz)
    np.testing.assert_allclose(abs(normal @ normal0), 1.0, atol=1e-12)
    if interaction == "edge-face":
        assert abs(normal[0]) < 1e-12
    elif rotation == 0.0:  # coplanar: it also stays in the fixed platelet's plane
        np.testing.assert_allclose(x[:, 2], x0[:, 2], atol=1e-12)
    moved = np.abs((x - x0)[:, 1:]).max()
    assert moved > 1e-9 or interaction == "edge-edge", "no in-plane freedom was used"
    # the normal (x) motion is the drive, exactly
    shift = (x - x0)[:, 0]
    assert np.ptp(shift) < 1e-9 and shift.mean() < 0


def test_continuum_groups_of_edge_scenes_count_every_interacting_row(small_protocol):
    from clayflow.geometry import build_platelet

    for interaction in ("edge-face", "edge-edge"):
        protocol = small_protocol(interaction=interaction, rotations=(0.0,))
        groups = continuum_groups(protocol)
        half_row = 0.5 * protocol.small.spacing_um * math.sqrt(3) / 2
        rim = [g for g in groups if abs(g.height_um) < half_row]
        assert rim and all(g.count > 0 for g in groups)
        assert {g.pair for g in rim} == ({"edge-face"} if interaction == "edge-face" else {"edge-edge"})
    # edge-face: every driven sphere within reach of the face (heights binned by 2 nm) is in
    # exactly one group
    small = build_platelet(protocol.small)
    binned = np.round((small.uv[:, 1] - small.site_uv[:, 1].min()) / 2e-3) * 2e-3
    groups = continuum_groups(small_protocol(interaction="edge-face", rotations=(0.0,)))
    assert sum(g.count for g in groups) == (binned < protocol.max_cutoff_um).sum()


def _ef_first_guess(protocol, target, rim_as_row):
    from dataclasses import replace

    from clayflow.campaigns.calibrate import normal

    t = protocol.thickness_um
    groups = [replace(g, pair="calibrated") if g.pair == "edge-face" else g
              for g in continuum_groups(protocol, rim_as_row)]
    grid = np.linspace(0.5 * t, t + target.range_um, normal.LAW_POINTS)
    known = {"face-face": protocol.law}
    return normal._first_guess(target, groups, known, grid, t, protocol.table_points)


def test_a_jittered_rim_is_inverted_as_its_row(small_protocol):
    """Jittered rim spheres sit off their row: the inverse of their heights amplifies a 2 nm
    oscillation into a law no table carries; taken as its row, the rim inverts."""
    from clayflow.laws.targets import dlvo_target

    protocol = small_protocol(interaction="edge-face", rotations=(0.0,), jitter=0.4)
    target = dlvo_target("edge-face", 0.5 * protocol.small.diameter_um * protocol.thickness_um)
    spread = {g.height_um for g in continuum_groups(protocol) if g.pair == "edge-face"
              and abs(g.height_um) < 0.006}
    assert len(spread) >= 3  # the facing rim's spheres at several heights
    with pytest.raises(CalibrationError, match="cannot be tabulated") as caught:
        _ef_first_guess(protocol, target, rim_as_row=False)
    assert "n_points" not in str(caught.value)
    rows = [g for g in continuum_groups(protocol, rim_as_row=True)
            if g.pair == "edge-face" and g.height_um < 0.01]
    assert [g.height_um for g in rows] == [0.0]  # one row
    smoothed, force, smoothing_um = _ef_first_guess(protocol, target, rim_as_row=True)
    assert np.isfinite(force).all() and np.abs(force).max() > 0
    assert 0 < smoothing_um < 1e-4  # a few law cells: the DLVO kink at its contact


@pytest.mark.lammps
def test_a_jittered_edge_face_calibration_runs_and_names_the_rough_rim(small_protocol, tmp_path):
    from clayflow.laws.targets import dlvo_target

    base = small_protocol(interaction="edge-face", rotations=(0.0, 45.0), jitter=0.4,
                          big=PlateletSpec(0.4, seed=11, jitter=0.4))
    target = dlvo_target("edge-face", 0.5 * base.small.diameter_um * base.thickness_um)
    with pytest.raises(CalibrationError) as caught:
        calibrate_normal(base, target, tmp_path / "ef", max_iterations=1)
    text = str(caught.value)
    assert "n_points" not in text and "first guess" not in text
    assert "poisson-disk" in text and "off their row" in text
    saved = (tmp_path / "ef" / "iterations.csv").read_text().splitlines()
    assert len(saved) == 4  # the first guess ran, one refinement, the held-out cases
    assert "held out" in text  # beside the fitted error


def _edge_face_poisson(small_protocol, rotations=(0.0, 45.0)):
    from clayflow.laws.targets import dlvo_target

    disks = dict(arrangement="poisson-disk", fixed_rim_corners=True)
    base = small_protocol(interaction="edge-face", rotations=rotations,
                          big=PlateletSpec(0.4, seed=11, **disks),
                          small=PlateletSpec(0.2, seed=12, **disks))
    return base, dlvo_target("edge-face", 0.5 * base.small.diameter_um * base.thickness_um)


def _case_forces(run_dir):
    """(h, forces [case, h]) read back from a static-scan run's curves.csv."""
    rows = list(csv.DictReader((run_dir / "curves.csv").open()))
    by_case = {}
    for row in rows:
        by_case.setdefault((row["rotation_deg"], row["offset_um"]), []).append(
            (float(row["separation_um"]), float(row["normal_force_nN"])))
    cases = [sorted(v) for v in by_case.values()]
    return np.array([h for h, _ in cases[0]]), np.array([[f for _, f in c] for c in cases])


@pytest.mark.lammps
def test_realisations_fit_several_platelet_pairs_and_hold_out_unseen_ones(small_protocol, tmp_path):
    base, target = _edge_face_poisson(small_protocol)
    with pytest.raises(CalibrationError) as caught:
        calibrate_normal(base, target, tmp_path / "cal", tolerance=0.002, max_iterations=0,
                         realisations=2)
    saved = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    fitted, held = saved["iterations"][0], saved["held_out"]
    assert saved["realisations"] == 2 and fitted["n_cases"] == held["n_cases"] == 4
    assert held["realisations"] == [2, 3] and held["rotations_deg"] == [22.5, 67.5]
    seeds = {}
    for folder in ("iterations/iter_00/r0", "iterations/iter_00/r1", "held-out/r2", "held-out/r3"):
        statepoint = json.loads((tmp_path / "cal" / folder / "statepoint.json").read_text())
        seeds[folder] = (statepoint["inputs"]["big"]["seed"], statepoint["inputs"]["small"]["seed"])
    assert seeds == {"iterations/iter_00/r0": (11, 12), "iterations/iter_00/r1": (1011, 1012),
                     "held-out/r2": (2011, 2012), "held-out/r3": (3011, 3012)}
    # the standard error of the mean, recomputed from the curves the runs wrote
    h, forces = map(np.concatenate, zip(*[_case_forces(tmp_path / "cal" / "iterations" / "iter_00" / r)
                                          for r in ("r0", "r1")]))
    h = h[:forces.shape[1]]
    beyond = h >= target.smoothed(saved["target_smoothing_um"]).zero_force_um() + 0.02 * np.ptp(h)
    scale = np.abs(target.smoothed(saved["target_smoothing_um"]).force(h[beyond])).max()
    sd = forces.std(axis=0, ddof=1)[beyond].max() / scale
    assert fitted["sem"] == pytest.approx(sd / 2, rel=1e-6)
    assert fitted["cases_needed"] == math.ceil((2 * sd / 0.002) ** 2) > 4
    # the message says the four cases' mean is not known to the tolerance, and what would be
    text = str(caught.value)
    assert f"needs about {fitted['cases_needed']} cases" in text
    assert f"--realisations {math.ceil(fitted['cases_needed'] / 2)}" in text


@pytest.mark.lammps
def test_one_realisation_keeps_the_fitted_platelets_for_its_held_out_cases(small_protocol, tmp_path):
    base, target = _edge_face_poisson(small_protocol, rotations=(0.0, 45.0, 90.0))
    result = calibrate_normal(base, target, tmp_path / "one", tolerance=0.5, max_iterations=0)
    held, best = result.held_out, result.best
    assert result.realisations == 1 and held["realisations"] == [0]
    assert (tmp_path / "one" / "iterations" / "iter_00" / "curves.csv").is_file()
    statepoint = json.loads((tmp_path / "one" / "held-out" / "statepoint.json").read_text())
    assert statepoint["inputs"]["small"]["seed"] == 12
    # three cases of a 0.2 um platelet (5 rim spheres) differ a lot: within the tolerance held
    # out, but their mean is not known to it, and the result says how many cases would make it so
    assert best["n_cases"] == 3 and 2 * best["sem"] > 0.5 >= held["error_max"]
    assert f"--realisations {math.ceil(best['cases_needed'] / 3)}" in result.message
