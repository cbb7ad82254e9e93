"""The periodic oedometer and the shear after it, in real LAMMPS (12 platelets of D = 0.15 um,
compressed isotropically at -1 /us to a void ratio of about 1.9): the z edge servoed on the
virial P_zz with x and y fixed, K0 from the virial, the planned rate reached per unit time,
rigid bodies in the stage end states, a shear from a chosen stage at its normal stress with a
planned rate, and phi'_peak, phi'_cs from tau / sigma_n; refusals before LAMMPS starts."""

import json
import math

import numpy as np
import pytest

from clayflow.analysis.assembly import friction_angles, read_record
from clayflow.analysis.oedometer import unloading_exponent
from clayflow.cli.main import main
from clayflow.errors import ParameterError, RunFolderError
from clayflow.protocols.assembly.build import BuildAssembly
from clayflow.protocols.assembly.compress import IsotropicCompression
from clayflow.protocols.assembly.oedometer import OedometerStages
from clayflow.protocols.assembly.shear import SampleShear
from clayflow.protocols.runner import run as run_protocol
from clayflow.scenes.assembly import AssemblySpec
from clayflow.scenes.datafile import read_data_state
from helpers import rigidity_error

QUIET = dict(progress=lambda text: None)
SMALL = dict(n_platelets=12, distribution="fixed", diameters_um=(0.15,), seed=5)
#: servo settings for these small samples (as the walled oedometer tests use)
SERVO = dict(inertial_max=0.03, stress_tolerance=0.05, kinetic_ratio_max=1e-3)
STRESSES = (0.5, 1.0, 0.5)


@pytest.fixture(scope="module")
def periodic(tmp_path_factory):
    """Build (a gas), compress-iso at -1 /us for 2400 steps (about 3 kPa), then the periodic
    oedometer 0.5 -> 1 -> 0.5 kPa, at most 4000 steps a stage."""
    root = tmp_path_factory.mktemp("periodic-oedometer")
    run_protocol(BuildAssembly(source=AssemblySpec(solids_fraction=0.04, **SMALL)),
                 root / "cube", **QUIET)
    run_protocol(IsotropicCompression(source=str(root / "cube"), n_steps=2400,
                                      strain_rate_per_us=-1.0, dump_every=0), root / "dense", **QUIET)
    protocol = OedometerStages(source=str(root / "dense"), stresses_kPa=STRESSES,
                               stage_max_steps=4000, dump_every=0, **SERVO)
    return root, protocol, run_protocol(protocol, root / "oedo", **QUIET)


@pytest.mark.lammps
def test_each_stage_reaches_its_p_zz_with_the_lateral_edges_fixed(periodic):
    root, protocol, result = periodic
    stages = result.analysis.stages
    assert [s["target_kPa"] for s in stages] == list(STRESSES)
    rec = read_record(root / "oedo" / "raw" / "record.dat")
    start = read_data_state(root / "dense" / "raw" / "final.data")
    for s in stages:
        assert s["equilibrium"], s
        assert abs(s["sigma_v_kPa"] - s["target_kPa"]) < SERVO["stress_tolerance"] * s["target_kPa"]
        assert s["lid_stress_kPa"] is None and s["K0_walls"] is None  # no walls
        row = np.flatnonzero(rec["step"] == s["last_step"])[-1]
        assert s["K0_virial"] == pytest.approx(
            0.5 * (rec["pxx_kPa"][row] + rec["pyy_kPa"][row]) / rec["pzz_kPa"][row], rel=1e-9)
        end = read_data_state(root / "oedo" / "raw" / f"stage{s['stage']}.data")
        for axis in (0, 1):  # zero lateral strain: x and y exactly as they started
            assert end["box_hi"][axis] - end["box_lo"][axis] == pytest.approx(
                start["box_hi"][axis] - start["box_lo"][axis], rel=1e-12)
        # every body whole in the stage's end state (the step with the box fixed)
        assert rigidity_error(start["xyz"], end["xyz"], end["mol"]) < 1e-8
    assert np.ptp(rec["lx_um"]) == 0.0 and np.ptp(rec["ly_um"]) == 0.0
    assert np.ptp(rec["lz_um"]) > 1e-3  # the z edge moved: not vacuous
    assert not list((root / "oedo" / "raw").glob("stage*.lid"))  # the box is in the data
    # the loading stage is denser than the unloading one after it is looser: e falls, rises
    assert stages[1]["void_ratio"] < stages[0]["void_ratio"]
    assert stages[2]["void_ratio"] > stages[1]["void_ratio"]


@pytest.mark.lammps
def test_the_normal_laws_carry_the_virial_of_a_frictionless_periodic_stage(periodic):
    """Love-Weber with branch vectors between platelet centres (clayflow.analysis.
    contact_stress) against LAMMPS's virial with fix rigid/small: without friction or walls the
    normal laws carry all of P_zz and of (P_xx + P_yy) / 2. Measured here: to 2.4e-4 at every
    stage (the 40-platelet samples of benchmarks/results/stress_partition.md: 5e-4)."""
    from clayflow.analysis.contact_stress import oedometer_law_stresses

    root, _, result = periodic
    rows = oedometer_law_stresses(root / "oedo")
    assert [r["stage"] for r in rows] == [s["stage"] for s in result.analysis.stages]
    for row, stage in zip(rows, result.analysis.stages):
        assert row["sigma_v_kPa"] == pytest.approx(stage["virial_pzz_kPa"], rel=1e-12)
        assert row["normal_v"] == pytest.approx(1.0, abs=2e-3)
        assert row["normal_h"] == pytest.approx(1.0, abs=2e-3)
        assert row["K0_normal"] == pytest.approx(stage["K0_virial"], rel=2e-3)
        shares = sum(row[f"{law}_v"] for law in ("FF", "EF", "EE"))
        assert shares == pytest.approx(row["normal_v"], rel=1e-9)
    # the same state wrapped into the box (as dumps hold it) gives the same stress
    from clayflow.analysis.contact_stress import deck_tables, law_stress

    state = read_data_state(root / "oedo" / "raw" / "stage1.data")
    lo, hi = np.array(state["box_lo"]), np.array(state["box_hi"])
    tables = deck_tables(root / "oedo" / "deck" / "in.assembly-oedometer.lmp")
    args = ([*(hi - lo), 90, 90, 90], state["mol"], state["types"], (True,) * 3, tables, 1.0)
    unwrapped = law_stress(state["xyz"], *args)["laws_kPa"]
    wrapped = law_stress(lo + np.mod(state["xyz"] - lo, hi - lo), *args)["laws_kPa"]
    np.testing.assert_allclose(wrapped, unwrapped, rtol=1e-9, atol=1e-12)


@pytest.mark.lammps
def test_the_z_edge_moves_at_the_planned_rate_cap_per_unit_time(periodic):
    """fix deform/pressure changes the box once every DEFORM_EVERY steps by dt x its rate: the
    deck gives it DEFORM_EVERY x the cap, so the box reaches the cap, and no more."""
    root, protocol, result = periodic
    rec = read_record(root / "oedo" / "raw" / "record.dat")
    caps = protocol.stage_rate_caps()
    rate = np.diff(np.log(rec["lz_um"])) / np.diff(rec["time_us"])
    stage = rec["stage"][1:]
    same = rec["stage"][1:] == rec["stage"][:-1]
    for k, cap in enumerate(caps):
        fastest = float(np.max(np.abs(rate[same & (stage == k)])))
        assert fastest < 1.02 * cap
        if k == 0:  # from about 3 kPa down to 0.5: the servo at its cap for a while
            assert fastest == pytest.approx(cap, rel=0.05)
    fit = result.analysis.results["oedometer"]["unloading_exponent"]
    assert fit["stages"] == [1, 2] and fit["source"] == "virial"


@pytest.mark.lammps
def test_a_shear_from_a_chosen_stage_holds_its_normal_stress_and_gives_phi(periodic, capsys):
    root, protocol, result = periodic
    shear = SampleShear(source=str(root / "oedo"), start_stage=1, control="normal-stress",
                        normal_stress_kPa=1.0, shear_rate_per_us=None, inertial_max=0.03,
                        max_rate_per_us=0.2, n_steps=1200, dump_every=0)
    assert shear.start.reference["state_file"] == "stage1.data"
    assert shear.inertial_number(shear.rate_per_us, 1.0) == pytest.approx(0.03)
    out = run_protocol(shear, root / "shear", **QUIET)
    s = out.analysis.results["shear"]
    assert s["normal_stress_mean_kPa"] == pytest.approx(1.0, rel=0.1)
    assert s["shear_rate_per_us"] == pytest.approx(shear.rate_per_us, rel=0.02)
    assert s["inertial_number"] == pytest.approx(0.03, rel=0.15)
    # phi from the record's own tau / P_zz
    rec = read_record(root / "shear" / "raw" / "record.dat")
    keep = rec["setup_row"] == 0
    ratio = rec["shear_stress_kPa"][keep] / rec["pzz_kPa"][keep]
    assert s["phi_peak_deg"] == pytest.approx(math.degrees(math.atan(ratio.max())), rel=1e-9)
    assert 0.0 < s["phi_cs_deg"] <= s["phi_peak_deg"] < 90.0
    summary = json.loads((root / "shear" / "summary.json").read_text())
    assert summary["shear"]["phi_cs_deg"] == pytest.approx(s["phi_cs_deg"])
    assert "phi'_peak" in (root / "shear" / "report.md").read_text()


@pytest.mark.lammps
def test_the_cli_starts_a_shear_from_a_stage_with_a_planned_rate(periodic, tmp_path):
    root, _, _ = periodic
    runs = str(tmp_path)
    assert main(["assembly", "run", "shear", "--from", str(root / "oedo"), "--start-stage", "2",
                 "--control", "normal-stress", "--normal-stress", "0.5", "--inertial-max",
                 "0.02", "--steps", "200", "--deck-only", "--name", "s", "--runs-dir", runs]) == 0
    inputs = json.loads((tmp_path / "s" / "statepoint.json").read_text())["inputs"]
    assert inputs["start_stage"] == 2 and inputs["shear_rate_per_us"] is None
    assert inputs["source"]["state_file"] == "stage2.data"
    assert "planned for an inertial number of 0.02" in inputs["plan"]["reasons"]["shear_rate"]


@pytest.mark.lammps
@pytest.mark.parametrize("changes, name", [
    (dict(start_stage=-1), "start_stage"),
    (dict(shear_rate_per_us=None, control="volume"), "shear_rate_per_us"),
    (dict(shear_rate_per_us=None, inertial_max=0.0), "inertial_max"),
    (dict(shear_rate_per_us=-0.1), "shear_rate_per_us"),
])
def test_bad_shear_input_is_refused_before_lammps_starts(periodic, changes, name):
    root, _, _ = periodic
    base = dict(source=str(root / "oedo"), control="normal-stress", n_steps=200)
    with pytest.raises(ParameterError) as err:
        SampleShear(**{**base, **changes}).check()
    assert err.value.name == name


@pytest.mark.lammps
def test_a_start_stage_of_a_run_without_stages_is_refused(periodic):
    root, _, _ = periodic
    with pytest.raises(RunFolderError):
        SampleShear(source=str(root / "dense"), start_stage=0, control="normal-stress").check()
    with pytest.raises(ParameterError) as err:  # beyond what the contacts can carry
        OedometerStages(source=str(root / "dense"), stresses_kPa=(1.0, 1e6)).check()
    assert err.value.name == "stresses_kPa"


def test_friction_angles_of_a_constructed_curve():
    """tau / sigma_n rising to 0.6, then settling at 0.4 +- 0.02 over the last quarter, with
    sigma_n varying (the ratio, not tau, is what counts); a row with sigma_n <= 0 left out."""
    gamma = np.linspace(0.0, 0.4, 41)
    ratio = np.where(gamma < 0.1, 6.0 * gamma, 0.4 + 0.2 * np.exp(-(gamma - 0.1) / 0.02))
    last = gamma >= 0.4 - 0.25 * 0.4  # the last quarter of the strain (as the analysis cuts it)
    ratio[last] = 0.4 + 0.02 * np.where(np.arange(last.sum()) % 2, 1, -1)
    sigma = 10.0 + 2.0 * np.sin(40 * gamma)
    tau = ratio * sigma
    sigma[5] = 0.0
    r = friction_angles(gamma, tau, sigma)
    assert r["peak_stress_ratio"] == pytest.approx(0.6)
    assert r["phi_peak_deg"] == pytest.approx(math.degrees(math.atan(0.6)))
    tail = ratio[last]
    assert r["critical_state_rows"] == tail.size
    assert r["critical_state_stress_ratio"] == pytest.approx(tail.mean())
    assert r["critical_state_ratio_sd"] == pytest.approx(tail.std())
    assert r["phi_cs_deg"] == pytest.approx(math.degrees(math.atan(tail.mean())))
    lo, hi = r["phi_cs_spread_deg"]
    assert lo < r["phi_cs_deg"] < hi
    assert friction_angles(gamma, tau, np.zeros_like(gamma)) == {}


def test_the_unloading_exponent_of_constructed_stages():
    """K0 = 0.6 OCR^0.5 on unloading from 16 kPa: m = 0.5, K0_NC = 0.6, from the virial."""
    targets = [4.0, 8.0, 16.0, 8.0, 4.0, 2.0, 4.0]
    branch = ["loading"] * 3 + ["unloading"] * 3 + ["reloading"]
    stages = [{"stage": k, "branch": b, "OCR": 16.0 / t if k >= 2 else 1.0,
               "K0_walls": None, "K0_virial": 0.6 * (16.0 / t if k >= 2 else 1.0) ** 0.5,
               "equilibrium": True} for k, (t, b) in enumerate(zip(targets, branch))]
    fit = unloading_exponent(stages)
    assert fit["exponent"] == pytest.approx(0.5)
    assert fit["K0_NC_fit"] == pytest.approx(0.6)
    assert fit["stages"] == [2, 3, 4, 5] and fit["source"] == "virial"
    assert unloading_exponent(stages[:3]) is None


@pytest.mark.lammps
def test_the_rate_check_runs_on_a_periodic_oedometer(periodic, tmp_path):
    # each stage again at half the z edge's cap and gain, from the state the stage before ended
    # in there (stage<k>.data: the box is in it, no lid file)
    from clayflow.analysis.oedometer import read_stages
    from clayflow.campaigns.rate_check import rate_check

    root, protocol, result = periodic
    summary = rate_check(protocol, tmp_path / "rc", tolerance=0.02, progress=lambda text: None)
    full = read_stages(tmp_path / "rc" / "rate-1" / "raw" / "stages.dat")
    half = [read_stages(tmp_path / "rc" / "rate-0.5" / f"stage-{k}" / "raw" / "stages.dat")[0]
            for k in range(len(STRESSES))]
    assert [s["max_rate_per_us"] for s in half] == pytest.approx(
        [0.5 * s["max_rate_per_us"] for s in full], rel=1e-6)
    # the planned run is the module's run again (same inputs, same deck): the same void ratios
    assert [r["void_ratio"] for r in summary["rows"]] == pytest.approx(
        [s["void_ratio"] for s in result.analysis.stages], rel=1e-9)
    start = read_data_state(tmp_path / "rc" / "rate-1" / "raw" / "stage0.data")
    again = read_data_state(tmp_path / "rc" / "rate-0.5" / "stage-1" / "raw" / "final.data")
    for axis in (0, 1):  # the half-rate stage kept the lateral box of the state it started from
        assert again["box_hi"][axis] - again["box_lo"][axis] == pytest.approx(
            start["box_hi"][axis] - start["box_lo"][axis], rel=1e-12)
    near = [read_stages(tmp_path / "rc" / "rate-0.98" / f"stage-{k}" / "raw" / "stages.dat")[0]
            for k in range(len(STRESSES))]
    assert [s["max_rate_per_us"] for s in near] == pytest.approx(
        [0.98 * s["max_rate_per_us"] for s in full], rel=1e-6)
    for row in summary["rows"]:
        assert row["passed"] == (row["rate_effect"] <= 0.02 and row["equilibrium"]
                                 and row["equilibrium_half_rate"] and row["equilibrium_near_rate"])
