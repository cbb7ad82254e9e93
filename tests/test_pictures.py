"""Pictures: true-size spheres, face and edge spheres in their colours, PNG and SVG, the
commands, and every run's report embedding its scene."""

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.image import imread

from clayflow.geometry import PlateletSpec, build_platelet
from clayflow.present.pictures import COLOURS, EDGE, FACE, assembly_picture, platelet_picture
from clayflow.protocols.runner import run as run_protocol


def _share(png, colour, tol=0.06):
    """Fraction of the picture's pixels within ``tol`` of ``colour`` (any alpha blend aside)."""
    image = imread(png)[..., :3]
    return float((np.abs(image - np.array(to_rgb(colour))).max(axis=-1) < tol).mean())


def test_a_platelet_picture_shows_face_and_edge_spheres(tmp_path):
    p = build_platelet(PlateletSpec(0.3, seed=3))
    png, svg = platelet_picture({"jitter": (p.uv, p.types, 0.04)}, tmp_path / "p.png", zoom_um=0)
    assert png.suffix == ".png" and svg.read_text().lstrip().startswith("<?xml")
    face, edge = _share(png, COLOURS[(0, FACE)], 0.25), _share(png, COLOURS[(0, EDGE)], 0.25)
    assert face > 0.05 and edge > 0.005 and face > edge  # the rim is the smaller part
    assert 0 < p.n_edge < p.n_spheres


def test_an_assembly_picture_is_drawn_in_3d(tmp_path):
    rng = np.random.default_rng(1)
    xyz = rng.uniform(0, 1, (300, 3))
    mol = np.repeat(np.arange(1, 4), 100)
    normals = np.array([[0, 0, 1.0], [1.0, 0, 0], [0, 0.6, 0.8]])
    png, svg = assembly_picture(xyz, mol, normals, tmp_path / "a.png")
    assert png.stat().st_size > 10_000 and svg.exists()


@pytest.mark.parametrize("interaction", ["face-face", "edge-face", "edge-edge", "shear"])
def test_the_picture_command_draws_each_scene(tmp_path, interaction):
    out = tmp_path / f"{interaction}.png"
    result = subprocess.run([sys.executable, "-m", "clayflow.cli", "picture", "scene",
                             "--interaction", interaction, "--big-diameter", "0.6",
                             "--small-diameter", "0.2", "--travel", "0.03", "--loads", "0,1",
                             "--out", str(out)],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert _share(out, COLOURS[(0, FACE)], 0.2) > 0.005  # the fixed platelet
    assert _share(out, COLOURS[(1, FACE)], 0.12) > 0.001  # the driven one, lighter
    assert out.with_suffix(".svg").exists()


def test_the_picture_command_refuses_a_folder_that_is_no_assembly(tmp_path):
    result = subprocess.run([sys.executable, "-m", "clayflow.cli", "picture", "assembly",
                             str(tmp_path)], capture_output=True, text=True)
    assert result.returncode == 2 and "assembly run folder" in result.stderr


@pytest.mark.lammps
def test_a_run_report_embeds_its_scene(small_protocol, tmp_path):
    run_protocol(small_protocol(method="static", scan_points=8, rotations=(0.0,)), tmp_path / "r",
                 progress=lambda line: None)
    assert (tmp_path / "r" / "figures" / "scene.png").exists()
    assert (tmp_path / "r" / "figures" / "scene.svg").exists()
    assert "](figures/scene.png)" in (tmp_path / "r" / "report.md").read_text()
