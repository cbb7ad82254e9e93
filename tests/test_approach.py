"""The approach protocol end to end: run folder, curves, analysis, lmp -in, resume, failures."""

import csv
import json
import shutil

import numpy as np
import pytest

from clayflow import engine
from clayflow.analysis import read_forces_dat
from clayflow.laws.curves import curve_metrics, spread_metrics
from clayflow.protocols.runner import analyse as analyse_approach
from clayflow.errors import LawError, ParameterError, RunFolderError, SimulationError
from clayflow.geometry import PlateletSpec
from clayflow.protocols.pair.approach import ApproachProtocol
from clayflow.protocols.runner import run as run_protocol

pytestmark = pytest.mark.lammps


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """One small jittered approach at two rotations (module-scoped: several tests read it)."""
    protocol = ApproachProtocol(
        big=PlateletSpec(diameter_um=0.4, seed=11), small=PlateletSpec(diameter_um=0.2, seed=12),
        rotations_deg=(0.0, 45.0), n_steps=3000, sample_every=50, dump_every=150, method="dynamic")
    run_dir = tmp_path_factory.mktemp("runs") / "approach"
    lines = []
    result = run_protocol(protocol, run_dir, progress=lines.append)
    return protocol, run_dir, result, lines


def test_run_folder_holds_everything_a_user_needs(finished_run):
    protocol, run_dir, result, lines = finished_run
    for name in ("statepoint.json", "status.json", "curves.csv", "summary.json", "report.md",
                 "deck/in.approach.lmp", "deck/rot_000.0.lmp", "deck/rot_045.0.lmp",
                 "deck/data/rot_045.0.data", "raw/rot_045.0/forces.dat",
                 "raw/rot_045.0/dump.lammpstrj.gz", "raw/rot_045.0/log.lammps",
                 "figures/approach.png"):
        assert (run_dir / name).is_file(), name
    assert json.loads((run_dir / "status.json").read_text())["state"] == "complete"
    statepoint = json.loads((run_dir / "statepoint.json").read_text())
    assert statepoint["inputs"]["small"]["seed"] == 12
    assert "lammps" in statepoint["versions"]
    assert any("step 3000/3000" in line for line in lines)  # progress was reported
    with (run_dir / "curves.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert {"rotation_deg", "separation_um", "normal_force_nN", "drift_y_um", "drift_z_um",
            "twist_deg"} <= set(rows[0])
    assert {float(r["rotation_deg"]) for r in rows} == {0.0, 45.0}


def test_curve_has_the_paper_shape_and_agrees_with_lammps_reduction(finished_run):
    protocol, run_dir, result, _ = finished_run
    analysis = result.analysis
    for tag, metrics in analysis.per_case.items():
        assert metrics["peak_repulsion_nN"] > 0 and metrics["peak_attraction_nN"] < 0
        assert 0.0 < metrics["zero_force_separation_um"] < 0.005
        assert metrics["peak_repulsion_separation_um"] > metrics["peak_attraction_separation_um"]
        assert not metrics["interpenetration"]
        # the MDAnalysis dump vs LAMMPS's own record (float32 in the dump)
        check = analysis.cross_check[tag]
        assert check["frames"] > 10
        assert check["force"] < 1e-5 and check["separation_um"] < 1e-6 and check["twist_deg"] < 1e-3
    # strain control: the drive is exact, the separation falls linearly
    lammps_side = read_forces_dat(run_dir / "raw/rot_000.0/forces.dat")
    plan = protocol.plan
    travelled = plan.drive_velocity_um_per_us * lammps_side["step"] * plan.timestep_us
    expected = protocol.start_separation - travelled
    np.testing.assert_allclose(lammps_side["separation_um"], expected, atol=1e-12)


def test_analyze_recomputes_the_same_curves_without_lammps(finished_run, tmp_path):
    _, run_dir, result, _ = finished_run
    copy = tmp_path / "copy"
    shutil.copytree(run_dir, copy)
    for name in ("curves.csv", "summary.json", "report.md"):
        (copy / name).unlink()
    again = analyse_approach(copy)
    assert again.per_case == result.analysis.per_case
    assert (copy / "curves.csv").read_text() == (run_dir / "curves.csv").read_text()


def test_plain_lmp_on_the_deck_reproduces_the_in_process_curve(finished_run, tmp_path):
    _, run_dir, _, _ = finished_run
    out = tmp_path / "lmp_out"
    engine.run_lmp(run_dir / "deck" / "rot_045.0.lmp", cwd=run_dir / "deck",
                   variables={"out": out}, log_file=tmp_path / "new" / "log.lammps")  # its folder is made
    ours = read_forces_dat(run_dir / "raw/rot_045.0/forces.dat")
    theirs = read_forces_dat(out / "rot_045.0/forces.dat")
    np.testing.assert_allclose(theirs["separation_um"], ours["separation_um"], atol=1e-12)
    scale = np.abs(ours["normal_force_nN"]).max()
    np.testing.assert_allclose(theirs["normal_force_nN"], ours["normal_force_nN"], atol=1e-9 * scale)


def test_mpirun_two_ranks_runs_the_same_deck(finished_run, tmp_path):
    _, run_dir, _, _ = finished_run
    out = tmp_path / "mpi_out"
    engine.run_lmp(run_dir / "deck" / "rot_000.0.lmp", cwd=run_dir / "deck", nprocs=2,
                   variables={"out": out}, log_file=tmp_path / "log.lammps")
    ours = read_forces_dat(run_dir / "raw/rot_000.0/forces.dat")
    theirs = read_forces_dat(out / "rot_000.0/forces.dat")
    scale = np.abs(ours["normal_force_nN"]).max()
    # two ranks sum forces in another order: agreement to round-off growth over the run
    np.testing.assert_allclose(theirs["normal_force_nN"], ours["normal_force_nN"], atol=1e-6 * scale)


def test_same_inputs_resume_other_inputs_are_refused(finished_run):
    protocol, run_dir, _, _ = finished_run
    lines = []
    run_protocol(protocol, run_dir, progress=lines.append)
    assert sum("already complete" in line for line in lines) == 2
    with pytest.raises(RunFolderError, match="other inputs"):
        run_protocol(protocol.with_(n_steps=3001), run_dir)


def test_metrics_on_a_synthetic_curve():
    h = np.linspace(0.02, 0.0, 201)
    f = np.where(h > 0.01, 5 * np.sin(np.pi * (h - 0.01) / 0.01), -10 * np.sin(np.pi * h / 0.01))
    f = np.where(h < 0.002, 40 * (0.002 - h) - 10 * np.sin(np.pi * 0.002 / 0.01) * h / 0.002, f)
    m = curve_metrics(h, f)
    assert m["peak_repulsion_nN"] == pytest.approx(5.0, rel=1e-3)
    assert m["peak_repulsion_separation_um"] == pytest.approx(0.015, abs=1e-4)
    assert m["peak_attraction_nN"] < -5.0
    assert 0.0 < m["zero_force_separation_um"] < 0.002
    across = spread_metrics([m, {**m, "peak_attraction_nN": m["peak_attraction_nN"] * 1.1}])
    assert across["peak_attraction_nN"]["spread"] == pytest.approx(abs(0.1 * m["peak_attraction_nN"]))


def test_failure_mid_run_keeps_what_was_measured(small_protocol, tmp_path):
    # load control with a table starting just below contact: a large load pushes sphere
    # centres inside the table, and LAMMPS stops
    protocol = small_protocol(rotations=(0.0, 30.0), control="load", load_start_nN=0.0,
                              load_end_nN=400.0, table_r_min_um=0.039, n_steps=4000,
                              sample_every=1)
    with pytest.raises(SimulationError) as info:
        run_protocol(protocol, tmp_path / "fails")
    message = str(info.value)
    assert "table" in message and "fails" in message and "fix:" in message
    status = json.loads((tmp_path / "fails" / "status.json").read_text())
    assert status["state"] == "failed" and status["completed"] == []
    kept = read_forces_dat(tmp_path / "fails/raw/rot_000.0/forces.dat")
    assert len(kept["step"]) > 5  # samples before the failure survive


def test_bad_protocol_input_is_refused_before_any_folder_exists(small_protocol, tmp_path):
    with pytest.raises(ParameterError, match="start_separation_um"):
        small_protocol(start_separation_um=0.01)
    with pytest.raises(ParameterError, match="timestep_us"):
        run_protocol(small_protocol(timestep_us=0.01), tmp_path / "never")
    with pytest.raises(LawError, match="r_min_um"):
        run_protocol(small_protocol(table_r_min_um=0.041), tmp_path / "never")
    assert not (tmp_path / "never").exists()
