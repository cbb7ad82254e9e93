"""The command line: exit codes, one-line errors, no traceback, no half-made run folders."""

import subprocess
import sys

import pytest

from clayflow.cli.main import main


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "clayflow.cli", *args], capture_output=True,
                          text=True, cwd=cwd)


@pytest.mark.parametrize("args,names", [
    (["platelet", "--diameter", "-1"], "diameter_um"),
    (["platelet", "--diameter", "0"], "diameter_um"),
    (["platelet", "--jitter", "1.5"], "jitter"),
    (["platelet", "--spacing", "0"], "spacing_um"),
    (["law", "--law", "no-such-law", "--no-lammps"], "law"),
    (["law", "--param", "well_depth_nN=-1", "--no-lammps"], "well_depth_nN"),
    (["approach", "--rotations", "0", "--small-diameter", "-0.5"], "diameter_um"),
    (["approach", "--rotations", "0", "--jitter", "-0.1"], "jitter"),
    (["approach", "--rotations", "0", "--timestep", "0.01"], "timestep_us"),
    (["approach", "--rotations", "0", "--end-separation", "0.05"], "end_separation_um"),
])
def test_bad_input_is_one_line_exit_2_and_names_the_parameter(tmp_path, args, names):
    result = run_cli(*args, "--runs-dir", str(tmp_path / "runs")) if args[0] == "approach" \
        else run_cli(*args, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and names in lines[0] and "accepted" in lines[0]
    assert not (tmp_path / "runs").exists()


def test_table_that_does_not_cover_the_approach_is_refused(tmp_path):
    csv = tmp_path / "law.csv"
    csv.write_text("r_um,force_nN\n0.045,0.1\n0.05,-0.01\n0.055,0.002\n0.06,0\n")
    result = run_cli("approach", "--rotations", "0", "--law", str(csv),
                     "--runs-dir", str(tmp_path / "runs"))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    # the CSV starts at 0.045 um, the table at half the sphere diameter (0.02 um)
    assert "NaN or infinity (first at r = 0.02 um)" in result.stderr
    assert "raise the table's r_min_um" in result.stderr
    assert not (tmp_path / "runs").exists()


def test_unwritable_output_folder_is_exit_2(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    result = run_cli("approach", "--rotations", "0", "--big-diameter", "0.4",
                     "--small-diameter", "0.2", "--runs-dir", str(blocker))
    assert result.returncode == 2
    assert "not writable" in result.stderr and "Traceback" not in result.stderr


def test_platelet_command_writes_a_data_file(tmp_path):
    out = tmp_path / "p.data"
    assert main(["platelet", "--diameter", "1", "--out", str(out)]) == 0
    text = out.read_text()
    assert "1387 atoms" in text and "Atoms # hybrid sphere molecular" in text


@pytest.mark.lammps
def test_law_command_checks_against_lammps(tmp_path, capsys):
    out = tmp_path / "law.table"
    assert main(["law", "--out", str(out), "--figure", str(tmp_path / "law.png")]) == 0
    printed = capsys.readouterr().out
    assert "pair_write" in printed and out.is_file() and (tmp_path / "law.png").is_file()


@pytest.mark.lammps
def test_deck_then_analyze_without_running_in_process(tmp_path):
    """clayflow deck approach + plain lmp + clayflow analyze: the cluster path."""
    from clayflow import engine

    folder = tmp_path / "deckrun"
    assert main(["deck", "approach", "--rotations", "0,60", "--big-diameter", "0.4",
                 "--small-diameter", "0.2", "--steps", "2000", "--out", str(folder)]) == 0
    engine.run_lmp(folder / "deck" / "in.approach.lmp", cwd=folder / "deck")
    assert main(["analyze", str(folder)]) == 0
    assert (folder / "curves.csv").is_file() and (folder / "figures" / "approach.png").is_file()


@pytest.mark.parametrize("args,names", [
    (["shear", "--tangential", "spring", "--kt", "-1"], "stiffness"),
    (["shear", "--tangential", "coulomb", "--mu-s", "-0.1"], "mu_s"),
    (["shear", "--loads=-100,0,10"], "loads_nN"),
    (["shear", "--travel", "0.01"], "shear_travel_um"),
    (["calibrate", "friction", "--target-mu", "-0.2"], "target_mu_p"),
    (["calibrate", "friction", "--target-mu", "0.2", "--target-strength", "5",
      "--tangential-backend", "granular"], "tangential_backend"),
    (["shear", "--tangential", "spring", "--fs0", "0.01"], "offset_nN"),
    (["shear", "--tangential", "coulomb", "--fs0", "-0.01"], "offset_nN"),
    (["shear", "--tangential", "spring", "--tension", "lowers"], "tension"),
    (["calibrate", "friction", "--target-mu", "0.2", "--realisations", "0"], "realisations"),
    (["calibrate", "friction", "--target-mu", "0.2", "--realisations", "3", "--held-out", "-1"],
     "held_out"),
])
def test_bad_shear_input_is_exit_2_before_lammps(tmp_path, args, names):
    result = run_cli(*args, "--runs-dir", str(tmp_path / "runs"))
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert names in result.stderr and "accepted" in result.stderr
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("name", ["../escape", "a/b", ".."])
def test_run_names_with_paths_are_exit_2(tmp_path, name):
    result = run_cli("approach", "--rotations", "0", "--name", name, "--runs-dir", str(tmp_path / "runs"))
    assert result.returncode == 2 and "--name" in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "runs").exists() and not (tmp_path / "escape").exists()


def test_calibration_that_does_not_converge_is_exit_4(monkeypatch, capsys):
    import clayflow.campaigns.calibrate as calibrate
    from clayflow.errors import CalibrationError

    def fails(*args, **kwargs):
        raise CalibrationError("no mu_s within 8 iterations gave mu_p within 0.005 of 0.2")

    monkeypatch.setattr(calibrate, "calibrate_friction", fails)
    assert main(["calibrate", "friction", "--target-mu", "0.2"]) == 4
    assert "did not reach its target" in capsys.readouterr().err


def test_reproduce_needs_at_least_one_part(tmp_path):
    result = run_cli("reproduce", "--no-shear", "--no-approach", "--out", str(tmp_path / "r"))
    assert result.returncode == 2 and "--no-shear with --no-approach" in result.stderr
    assert not (tmp_path / "r").exists()


def test_the_law_library_lists_and_loads():
    result = run_cli("law", "--list")
    assert result.returncode == 0, result.stderr
    names = [line.split()[0] for line in result.stdout.splitlines() if line.strip()]
    assert {"barrier-well-default", "fig5b-face-face", "dlvo-face-face", "dlvo-edge-face",
            "shape-edge-edge"} <= set(names)
    from clayflow.laws import library

    law = library.load("fig5b-face-face")  # a shipped CSV: present in the installed package
    assert law.cutoff_um > 0.044 and law.force(0.05) < 0  # attractive in the well


@pytest.mark.parametrize("args,names", [
    (["calibrate", "normal", "--target", "no-such-target", "--rotations", "0"], "target"),
    (["calibrate", "normal", "--target", "shape", "--target-param", "attraction_nN=-3",
      "--rotations", "0"], "attraction_nN"),
    (["calibrate", "normal", "--target", "shape", "--tolerance", "0", "--rotations", "0"], "tolerance"),
])
def test_bad_normal_calibration_input_is_exit_2_before_lammps(tmp_path, args, names):
    result = run_cli(*args, "--runs-dir", str(tmp_path / "runs"))
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and names in result.stderr
    assert not (tmp_path / "runs").exists()


def test_every_calibration_and_campaign_command_takes_overwrite():
    """calibrate friction had no --overwrite; every command that writes a folder has it now."""
    from clayflow.cli.main import build_parser

    parser = build_parser()
    for argv in (["calibrate", "friction", "--target-mu", "0.2"], ["calibrate", "normal"],
                 ["tradeoff"], ["stability"], ["reproduce"], ["approach"], ["shear"],
                 ["tangential-check"], ["deck", "shear"]):
        assert parser.parse_args(argv + ["--overwrite"]).overwrite is True, argv


def test_a_normal_calibration_defaults_to_poisson_disks_and_the_approach_to_jitter():
    from clayflow.cli import options
    from clayflow.cli.main import build_parser

    parser = build_parser()
    calibration = options.approach(parser.parse_args(["calibrate", "normal"]))
    approach = options.approach(parser.parse_args(["approach"]))
    assert calibration.big.arrangement == calibration.small.arrangement == "poisson-disk"
    assert approach.small.arrangement == "jitter" and approach.small.jitter == 0.4
    jittered = options.approach(parser.parse_args(["calibrate", "normal", "--arrangement", "jitter"]))
    assert jittered.small.arrangement == "jitter"


def test_edge_law_parameters_change_only_the_edge_laws():
    import argparse

    from clayflow.cli import options
    from clayflow.errors import ParameterError

    p = argparse.ArgumentParser()
    options.add_law_args(p)
    args = p.parse_args(["--param", "well_depth_nN=0.012",
                         "--edge-edge-param", "contact_stiffness_nN_per_um=94"])
    laws = options.pair_laws(args)
    assert set(laws) == {"edge_edge_law"}  # edge-face keeps the face-face law
    edge = laws["edge_edge_law"]
    # the face-face family with --param and the edge parameter: 4x the core's capacity
    assert edge.well_depth_nN == 0.012 and edge.contact_stiffness == 94
    assert options.law(args).contact_stiffness_nN_per_um is None  # face-face: from its zero
    args = p.parse_args(["--edge-face-law", "dlvo-edge-face",
                         "--edge-face-param", "contact_stiffness_nN_per_um=94"])
    with pytest.raises(ParameterError, match="law family"):
        options.pair_laws(args)  # a library law has its own parameters
