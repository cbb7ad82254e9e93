"""Decks: template rendering, golden rendered decks, files shipped with the package."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from clayflow.deck import TemplateError, render

GOLDEN = Path(__file__).parent / "golden"


def test_render_fails_loudly_on_a_missing_value():
    with pytest.raises(TemplateError, match="needs a value for 'separation_offset_um'"):
        render("blocks/measure.lmp", {"small_y0_um": 0.0})


def test_render_substitutes_values_and_includes_blocks(tmp_path):
    (tmp_path / "blocks").mkdir()
    (tmp_path / "blocks" / "b_x.lmp").write_text("fix {{ name }} all nve\n")
    (tmp_path / "main.lmp").write_text("units micro\n{{> blocks/b_[kind].lmp }}\nrun ${n}\n")
    text = render("main.lmp", {"kind": "x", "name": "move"}, folder=tmp_path)
    assert text == "units micro\nfix move all nve\nrun ${n}\n"  # LAMMPS variables untouched


@pytest.mark.parametrize("method", ["dynamic", "static"])
def test_rendered_approach_deck_matches_the_golden_file(small_protocol, tmp_path, method):
    """Golden files made by writing this protocol's deck once and reading it line by line."""
    small_protocol(rotations=(0.0, 30.0), method=method, scan_points=6).write_deck(tmp_path)
    for name in ("rot_030.0.lmp", "in.approach.lmp"):
        rendered = (tmp_path / name).read_text()
        assert "{{" not in rendered and "[control]" not in rendered
        golden = GOLDEN / method / name
        assert rendered == golden.read_text(), f"{name} differs from {golden}"


def test_templates_and_potentials_ship_with_the_installed_package(tmp_path):
    """From another directory, the installed package finds its own templates and tables."""
    code = ("import clayflow.resources as r; print(r.templates_dir()); print(r.potentials_dir())")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, check=True).stdout.split()
    assert (Path(out[0]) / "approach_rotation.lmp").is_file()
    assert (Path(out[0]) / "blocks" / "two_platelets.lmp").is_file()
    assert (Path(out[1]) / "barrier-well-default.table").is_file()
    assert shutil.which("clayflow") or (Path(sys.executable).parent / "clayflow").exists()
