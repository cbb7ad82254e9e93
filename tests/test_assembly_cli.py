"""``clayflow assembly``: build, run, analyze through the command line; bad input exits 2."""

import json
import subprocess
import sys

import pytest

from clayflow.cli.main import main


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "clayflow.cli", *args], capture_output=True,
                          text=True, cwd=cwd)


TINY = ["--platelets", "12", "--diameter", "0.2,0.25", "--solids-fraction", "0.04", "--seed", "9"]


@pytest.mark.lammps
def test_build_run_and_analyze_a_tiny_assembly(tmp_path, capsys):
    runs = str(tmp_path / "runs")
    assert main(["assembly", "build", *TINY, "--name", "b", "--runs-dir", runs]) == 0
    assert main(["assembly", "run", "nve", "--from", "b", "--steps", "100", "--temperature", "3000",
                 "--name", "free", "--runs-dir", runs]) == 0
    assert main(["assembly", "run", "compress-iso", "--from", "b", "--steps", "200",
                 "--strain-rate", "-1", "--deck-only", "--name", "deck", "--runs-dir", runs]) == 0
    assert main(["assembly", "run", "compress-iso", "--from", "b", "--steps", "200",
                 "--strain-rate", "-1", "--density-scale", "10", "--deck-only", "--name", "ten",
                 "--runs-dir", runs]) == 0
    assert main(["analyze", f"{runs}/free"]) == 0
    out = capsys.readouterr().out
    assert "contacts" in out and "S_z" in out and "ns per sphere-step" in out
    inputs = json.loads((tmp_path / "runs" / "free" / "statepoint.json").read_text())["inputs"]
    assert inputs["protocol"] == "assembly-nve" and inputs["source"]["kind"] == "assembly-build"
    deck = tmp_path / "runs" / "deck" / "deck"
    assert (deck / "in.assembly-compress-iso.lmp").exists() and (deck / "data" / "start.data").exists()
    assert not (tmp_path / "runs" / "deck" / "raw" / "record.dat").exists()
    ten = json.loads((tmp_path / "runs" / "ten" / "statepoint.json").read_text())["inputs"]
    one = json.loads((tmp_path / "runs" / "deck" / "statepoint.json").read_text())["inputs"]
    # S = 1 is left out of the statepoint: run folders from before the knob keep their ids
    assert ten["density_scale"] == 10.0 and "density_scale" not in one
    assert "density_scale" in ten["plan"]["reasons"] and "density_scale" not in one["plan"]["reasons"]
    assert ten["plan"]["timestep_us"] == pytest.approx(10 ** 0.5 * one["plan"]["timestep_us"])
    assert "atom mass*10\n" in (tmp_path / "runs" / "ten" / "deck" /
                                 "in.assembly-compress-iso.lmp").read_text()


@pytest.mark.parametrize("args,name", [
    (["assembly", "build", "--platelets", "0"], "n_platelets"),
    (["assembly", "build", "--solids-fraction", "0.7"], "solids_fraction"),
    (["assembly", "build", "--diameter", "0.3,0.2"], "diameter"),
    (["assembly", "run", "settle", "--from", "no-such-run"], "--from"),
])
def test_bad_assembly_input_is_one_line_exit_2(tmp_path, args, name):
    result = run_cli(*args, "--runs-dir", str(tmp_path / "runs"))
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and name in lines[0] and "Traceback" not in result.stderr
    assert not (tmp_path / "runs").exists()
