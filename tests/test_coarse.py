"""Coarse platelets calibrated to fine ones: ``clayflow calibrate coarse`` end to end, refusals."""

import csv
import json

import numpy as np
import pytest

from clayflow.cli.main import main
from clayflow.laws import TabulatedLaw
from clayflow.laws.targets import PlateletTarget

#: a tiny fine scene (0.3 and 0.2 um Poisson-disk platelets, six face-face rotations) and a
#: 4-platelet cost assembly
TINY = ["--big-diameter", "0.3", "--small-diameter", "0.2", "--big-seed", "11", "--small-seed",
        "12", "--rotations", "0,30,60,90,120,150", "--cost-platelets", "4"]


@pytest.mark.lammps
def test_the_coarse_platelets_reproduce_the_fine_ones_on_held_out_cases(tmp_path, capsys):
    runs = tmp_path / "runs"
    # measured: face-face 0.032 held out (fitted 0.016), edge-face 0.092 (fitted 0.016)
    code = main(["calibrate", "coarse", "--factor", "1.25", *TINY, "--interactions",
                 "face-face,edge-face", "--tolerance", "face-face=0.05",
                 "--tolerance", "edge-face=0.3", "--runs-dir", str(runs), "--name", "x1.25"])
    out = runs / "x1.25"
    assert code == 0, capsys.readouterr().err
    saved = json.loads((out / "calibration.json").read_text())
    s = saved["spheres"]
    # factor 1.25 on the spacing: about 1/1.25^2 of the spheres (the rim ring counts whole)
    assert 0.5 < s["coarse"]["small"] / s["fine"]["small"] < 0.85
    assert s["coarse"]["spacing_um"] == pytest.approx(1.25 * s["fine"]["spacing_um"])
    for name, tolerance in (("face-face", 0.05), ("edge-face", 0.3)):
        e = saved["interactions"][name]
        # the target is the fine platelets' mean curve, readable as a target CSV
        target = PlateletTarget.from_csv(out / "targets" / f"{name}.csv", name)
        assert min(target.force_nN) < 0 < max(target.force_nN) and target.force_nN[-1] == 0
        # the coarse laws together on the held-out cases, within the stated tolerance, and
        # measured there (not a copy of the fitted error)
        assert e["within"] and 0 < e["held_out"] <= tolerance and e["held_out"] != e["fitted"]
        validation = out / "validation" / name / "curves.csv"
        assert validation.is_file()
    rows = list(csv.DictReader((out / "errors.csv").open()))
    assert [r["interaction"] for r in rows] == ["face-face", "edge-face"]
    # the coarse face-face law carries the platelet force on fewer pairs: stronger per pair
    fine_max = 0.5632  # the default barrier-well law's largest repulsion (nN)
    coarse = TabulatedLaw.from_csv(out / "face-face-law.csv")
    assert np.max(coarse.force_nN) > 1.5 * fine_max
    # the laws load and tabulate where every command reads laws (LAMMPS pair_write round trip)
    capsys.readouterr()
    assert main(["law", "--law", str(out / "edge-face-law.csv"), "--out", str(tmp_path / "ef.table")]) == 0
    assert "LAMMPS pair_write vs analytic law" in capsys.readouterr().out
    # fewer spheres per platelet in the cost assembly, the cost measured for both
    cost = saved["cost"]
    assert cost["ratio"]["spheres_per_platelet"] > 1.25
    assert cost["fine"]["us_per_platelet_step"] > 0 and cost["coarse"]["us_per_platelet_step"] > 0
    assert (out / "report.md").read_text().count("| face-face |") == 1
    assert (out / "figures" / "coarse.png").is_file()


@pytest.mark.parametrize("options, why", [
    (["--factor", "1"], "a number > 1"),
    (["--factor", "1.7"], "below 1.6"),  # 0.0425 um spacing: beyond the 0.04 um sphere diameter
    (["--factor", "1.5", "--interactions", "edge-face"], "face-face first"),
    (["--factor", "1.5", "--tolerance", "face-face=2"], "0 < FRACTION < 1"),
    (["--factor", "1.5", "--cost-platelets", "-1"], "n_platelets"),
])
def test_bad_input_is_refused_before_lammps(tmp_path, capsys, options, why):
    runs = tmp_path / "runs"
    code = main(["calibrate", "coarse", *options, *TINY[:-2], "--runs-dir", str(runs)])
    assert code == 2
    assert why in capsys.readouterr().err
    assert not runs.exists()  # nothing was run, no folder opened
