"""The shear protocol, the envelope fit and the friction calibration."""

import json
from pathlib import Path

import numpy as np
import pytest

from clayflow.analysis import read_forces_dat
from clayflow.analysis import fit_envelope, shear_metrics
from clayflow.campaigns.calibrate import calibrate_friction
from clayflow.errors import RunFolderError, CalibrationError, ParameterError
from clayflow.geometry import PlateletSpec
from clayflow.laws import TangentialLaw
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.store import load_tag
from clayflow.protocols.runner import run as run_protocol


def cheap(**changes):
    """A cheap sheared pair: 0.6 and 0.2 um platelets, three loads."""
    base = dict(big=PlateletSpec(diameter_um=0.6, seed=1), small=PlateletSpec(diameter_um=0.2, seed=2),
                tangential=TangentialLaw("coulomb", 20.0, 0.2), loads_nN=(0.0, 1.0, 2.0),
                shear_travel_um=0.03, shear_steps=4000, settle_steps=2000, sample_every=50)
    return ShearProtocol(**{**base, **changes})


def test_envelope_fit_recovers_a_known_line_with_its_uncertainty():
    rng = np.random.default_rng(5)
    loads = np.linspace(-5, 40, 10)
    strengths = 3.0 + 0.2 * loads + rng.normal(0, 0.05, loads.size)
    fit = fit_envelope(loads, strengths)
    assert fit["mu_p"] == pytest.approx(0.2, abs=4 * fit["mu_p_std_error"])
    assert fit["intercept_nN"] == pytest.approx(3.0, abs=4 * fit["intercept_std_error_nN"])
    assert 0 < fit["mu_p_std_error"] < 0.01 and fit["r_squared"] > 0.99
    exact = fit_envelope([0, 1, 2], [1, 1.5, 2])
    assert exact["mu_p"] == pytest.approx(0.5) and exact["mu_p_std_error"] == pytest.approx(0, abs=1e-12)


def test_mobilisation_is_detected():
    s = np.linspace(0, 0.1, 101)
    assert shear_metrics(s, 5 * (1 - np.exp(-s / 0.005)))["mobilised"]
    assert not shear_metrics(s, 50 * s)["mobilised"]  # still rising at the end


@pytest.mark.lammps
def test_sheared_pair_balances_momentum_and_carries_the_load(tmp_path):
    protocol = cheap(loads_nN=(1.0,))
    run = run_protocol(protocol, tmp_path / "shear", progress=lambda line: None)
    data = read_forces_dat(tmp_path / "shear" / "raw" / load_tag(1.0) / "forces.dat")
    shearing = data["step"] > protocol.timing["settle_steps"]
    # the drive: displacement grows at the imposed velocity
    slope = np.polyfit(data["time_us"][shearing], data["shear_displacement_um"][shearing], 1)[0]
    assert slope == pytest.approx(protocol.shear_velocity, rel=1e-9)
    # quasi-static: the interaction carries the load while shearing
    assert np.abs(data["normal_force_nN"][shearing] - 1.0).max() < 0.05
    assert run.analysis.per_load[1.0]["strength_nN"] > 0
    # momentum balance of the pair forces, tangential forces included (the plugin's)
    from helpers import load_deck

    lmp = load_deck(tmp_path / "shear" / "deck" / f"{load_tag(1.0)}.lmp",
                    tmp_path / "shear" / "deck", tmp_path / "again")
    try:
        lmp.command("run 1500")
        lmp.command(f"velocity small set NULL {protocol.shear_velocity} NULL units box")
        lmp.command("run 1500")
        n = lmp.get_natoms()
        f = lmp.numpy.extract_atom("f")[:n]
        mol = lmp.numpy.extract_atom("molecule")[:n]
        load_part = np.array([-1.0, 0.0, 0.0])  # addforce on the small platelet
        balance = f[mol == 1].sum(axis=0) + f[mol == 2].sum(axis=0) - load_part
        assert np.abs(balance).max() < 1e-9 * np.abs(f[mol == 1]).sum()
        assert abs(lmp.extract_variable("ft")) > 1e-3  # tangential forces act
    finally:
        lmp.close()


@pytest.mark.lammps
def test_calibration_of_friction_and_strength_converges_on_a_cheap_case(tmp_path):
    """mu_s first (anchored secant at F_s0 = 0), then (mu_s, F_s0) for a target strength
    (Broyden)."""
    result = calibrate_friction(cheap(), 0.2, tmp_path / "cal", bracket=(0.0, 0.4),
                                tolerance=0.005, target_strength_nN=2.0)
    assert result.converged and abs(result.mu_p - 0.2) <= 0.005
    # the anchor: mu_s = 0 as a run with no tangential law at all (pair_style table)
    anchor = result.iterates[0]
    assert anchor["mu_s"] == 0.0 and anchor["offset_nN"] == 0.0
    deck = (Path(anchor["run_dir"]) / "deck" / f"{load_tag(0.0)}.lmp").read_text()
    assert "pair_style      table" in deck and "granular" not in deck and "clayflow/table" not in deck
    assert abs(result.strength_nN - 2.0) <= 0.04 and result.offset_nN > 0
    first = [it for it in result.iterates if it["offset_nN"] == 0.0]
    assert abs(first[-1]["mu_p"] - 0.2) <= 0.005 < 2.0 - first[-1]["intercept_nN"]  # 1-D done
    assert len(result.iterates) <= len(first) + 4  # few runs for the second unknown
    saved = json.loads((tmp_path / "cal" / "calibration.json").read_text())
    assert saved["offset_nN"] == pytest.approx(result.offset_nN)
    run = json.loads((Path(result.iterates[-1]["run_dir"]) / "statepoint.json").read_text())
    assert run["resolved"]["backend"]["backend"] == "plugin"
    # another target in the same folder is refused; with overwrite it reruns there
    with pytest.raises(RunFolderError, match="other inputs"):
        calibrate_friction(cheap(), 0.2, tmp_path / "cal", bracket=(0.0, 0.4), tolerance=0.005,
                           target_strength_nN=0.5)
    # a strength below the one at F_s0 = 0: unreachable
    with pytest.raises(CalibrationError, match="below what F_s0 >= 0 can give"):
        calibrate_friction(cheap(), 0.2, tmp_path / "cal", bracket=(0.0, 0.4), tolerance=0.005,
                           target_strength_nN=0.5, overwrite=True)
    with pytest.raises(CalibrationError, match="outside the bracket"):
        calibrate_friction(cheap(), 5.0, tmp_path / "cal2", bracket=(0.1, 0.2), max_iterations=1)
    with pytest.raises(ParameterError, match="tangential_backend"):
        calibrate_friction(cheap(tangential_backend="granular"), 0.2, tmp_path / "cal3",
                           target_strength_nN=2.0)


def test_travel_is_planned_from_the_corrugation_and_kept_for_an_unlimited_spring():
    default = ShearProtocol(tangential=TangentialLaw("coulomb", 20.0, 0.27))
    spacing = default.big.spacing_um
    assert default.travel_um == pytest.approx(2 * spacing)
    assert default.travel_plan["slip_distance_um"] * 4 < default.travel_um
    assert ShearProtocol().travel_um == pytest.approx(2 * spacing)  # no tangential law
    assert ShearProtocol(tangential=TangentialLaw("spring", 1.0)).travel_um == 0.1
    soft = ShearProtocol(tangential=TangentialLaw("coulomb", 2.0, 0.27))  # slow to mobilise
    assert soft.travel_um == pytest.approx(4 * soft.travel_plan["slip_distance_um"])
    assert soft.travel_um > 2 * spacing
    given = ShearProtocol(shear_travel_um=0.075)
    assert given.travel_um == 0.075 and given.travel_plan["reason"] == "given"
    steps = default.timing["shear_steps"] * default.timing["timestep_us"]
    assert steps * default.shear_velocity == pytest.approx(default.travel_um, rel=1e-9)


def test_coulomb_springs_without_offset_reach_the_repulsive_core_only():
    """Their limit mu_s max(F_N, 0) vanishes in the attractive well: on the plugin they count
    to the end of the core (as on granular), with an offset or unlimited to the cutoff."""
    law = ShearProtocol().law
    core = TangentialLaw("coulomb", 20.0, 0.27)
    plugin = ShearProtocol(tangential=core, tangential_backend="plugin").timing["timestep"]
    granular = ShearProtocol(tangential=core, tangential_backend="granular").timing["timestep"]
    assert plugin["tangential_reach_um"] == pytest.approx(law.contact_distance_um, abs=1e-4)
    assert float(law.force(plugin["tangential_reach_um"])) <= 0 < float(
        law.force(plugin["tangential_reach_um"] - 1e-4))
    assert plugin["critical_timestep_us"] == pytest.approx(granular["critical_timestep_us"], rel=1e-3)
    offset = TangentialLaw("coulomb", 20.0, 0.27, offset_nN=0.01)
    for tangential in (offset, TangentialLaw("spring", 20.0)):
        record = ShearProtocol(tangential=tangential, tangential_backend="plugin").timing["timestep"]
        assert record["tangential_reach_um"] == law.cutoff_um
        assert record["critical_timestep_us"] < 0.7 * plugin["critical_timestep_us"]


@pytest.mark.parametrize("changes,name", [
    (dict(tangential=TangentialLaw("spring", 20.0), loads_nN=(-100.0, 0.0)), "loads_nN"),
    (dict(shear_travel_um=0.01), "shear_travel_um"),
    (dict(shear_travel_um=0.5), "shear_travel_um"),
    (dict(loads_nN=()), "loads_nN"),
    (dict(timestep_us=-1.0), "timestep_us"),
])
def test_bad_shear_input_is_refused_before_lammps(changes, name):
    with pytest.raises(ParameterError, match=name):
        cheap(**changes)


def test_tensile_limit_estimate_is_the_pull_off_of_the_sphere_sum():
    """The continuum estimate against a direct sum over every sphere pair of the two
    platelets (face-face law), at the separation of the largest attraction."""
    from clayflow.geometry import build_platelet
    from clayflow.scenes import face_face

    protocol = cheap()
    hold = protocol.attraction_estimate_nN()
    pulls = []
    for h in np.linspace(0.0, protocol.law.cutoff_um - protocol.thickness_um, 60):
        scene = face_face(protocol.big, protocol.small, h)
        d = np.linalg.norm(scene.small_xyz[:, None, :] - scene.big_xyz[None, :, :], axis=-1)
        dx = scene.small_xyz[:, None, 0] - scene.big_xyz[None, :, 0]
        inside = d < protocol.law.cutoff_um
        pulls.append(-(protocol.law.force(np.where(inside, d, 1.0)) * inside * dx / d).sum())
    assert build_platelet(protocol.small).n_spheres > 50  # not a vacuous sum
    assert max(pulls) > 0.5
    assert hold == pytest.approx(max(pulls), rel=0.05)


@pytest.mark.lammps
def test_without_figures_both_pair_protocols_write_the_same_outputs(small_protocol, tmp_path):
    """Shear wrote report.md with figures off, approach did not: both do, linking nothing."""
    from clayflow.protocols.runner import run as run_protocol

    runs = {"approach": small_protocol(method="static", scan_points=8, rotations=(0.0,)),
            "shear": cheap(shear_steps=600, settle_steps=300)}
    for name, protocol in runs.items():
        run_protocol(protocol, tmp_path / name, progress=lambda line: None, figures=False)
        folder = tmp_path / name
        assert {p.name for p in folder.iterdir()} >= {"curves.csv", "summary.json", "report.md"}
        assert not list((folder / "figures").iterdir())
        assert "![" not in (folder / "report.md").read_text()
        assert json.loads((folder / "summary.json").read_text())["figures"] == []


@pytest.mark.lammps
def test_friction_over_realisations_reports_the_spread_and_judges_held_out_platelets(tmp_path):
    from clayflow.campaigns.calibrate.realisations import SEED_STRIDE, calibrate_friction_realisations

    result = calibrate_friction_realisations(cheap(), 0.2, tmp_path / "ens", realisations=2,
                                             held_out=1, jobs=2, tolerance=0.01)
    fitted, held = result.calibrated, result.held_out
    assert [r["small_seed"] for r in fitted + held] == [2, 2 + SEED_STRIDE, 2 + 2 * SEED_STRIDE]
    mu = [r["mu_s"] for r in fitted]
    assert result.mu_s_mean == pytest.approx(np.mean(mu))
    assert result.mu_s_std == pytest.approx(np.std(mu, ddof=1)) and result.mu_s_std > 0
    assert all(abs(r["mu_p"] - 0.2) <= 0.01 for r in fitted)
    # the held-out platelet ran the mean mu_s, and the tolerance was judged on it
    assert held[0]["mu_s"] == pytest.approx(result.mu_s_mean)
    assert result.passed == (abs(held[0]["mu_p"] - 0.2) <= 0.01)
    assert result.held_out_error == pytest.approx(abs(held[0]["mu_p"] - 0.2))
    rows = (tmp_path / "ens" / "realisations.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("role,index,big_seed")
    # a tolerance no realisation reaches: everything written, then the cause
    with pytest.raises(CalibrationError, match="realisations did not calibrate"):
        calibrate_friction_realisations(cheap(), 0.2, tmp_path / "tight", realisations=2,
                                        held_out=1, tolerance=1e-7, max_iterations=1)
    assert (tmp_path / "tight" / "realisations.json").exists()
    with pytest.raises(ParameterError, match="realisations"):
        calibrate_friction_realisations(cheap(), 0.2, tmp_path / "one", realisations=1)
