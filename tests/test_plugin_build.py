"""Building the clayflow/table plugin: compiled once, cached, its source shipped in the package."""

import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from clayflow import engine
from clayflow.engine import plugin
from clayflow.errors import PluginBuildError

ROOT = Path(__file__).resolve().parent.parent


def test_build_compiles_once_then_uses_the_cache(plugin_cache):
    """The session's cache started empty: the first call compiled, the next ones reuse it."""
    first = plugin.build_plugin()
    assert first.parent == plugin_cache
    record = plugin.build_record(first)
    assert first.is_file() and first.name.startswith(f"clayflow_table-lammps{record['lammps']}-")
    assert math.isfinite(record["compile_seconds"]) and record["key"] in first.name
    stamp = first.stat().st_mtime_ns
    assert plugin.build_plugin() == first and first.stat().st_mtime_ns == stamp
    assert not list(plugin_cache.glob("*.tmp"))


def test_source_ships_inside_the_package():
    assert plugin.plugin_source().is_file()
    assert plugin.plugin_source().parent == Path(engine.__file__).parent
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "clayflow.engine" in config["packages"]
    assert "*.cpp" in config["package-data"]["clayflow.engine"]


def test_compile_error_is_one_line(tmp_path):
    bad = tmp_path / "bad.cpp"
    bad.write_text("this is not C++\n")
    with pytest.raises(PluginBuildError) as info:
        plugin.build_plugin(tmp_path / "cache", source=bad)
    assert "\n" not in str(info.value) and "failed" in str(info.value)


@pytest.mark.lammps
def test_the_build_loads_and_runs(tmp_path):
    """The freshly compiled library in LAMMPS: two spheres in contact slide; F_s = mu_s F_N."""
    so = plugin.build_plugin()
    from clayflow.laws import BarrierWellLaw, tabulate, write_table

    law = BarrierWellLaw()
    table = write_table(tabulate(law, 0.02, 2000), tmp_path / "law.table")
    lmp = engine.new_lammps(["-log", "none", "-screen", "none"])
    try:
        for line in ["units micro", "atom_style sphere", "atom_modify map array",
                     "region b block -0.2 0.2 -0.2 0.2 -0.2 0.2", "create_box 1 b",
                     "create_atoms 1 single 0 0 0 units box", "create_atoms 1 single 0.04 0 0 units box",
                     f"plugin unload pair {plugin.PAIR_STYLE}", f"plugin load {so}",
                     f"pair_style {plugin.PAIR_STYLE}",
                     f"pair_coeff * * {table} CLAYFLOW {law.cutoff_um} coulomb 50 0.3",
                     "comm_modify vel yes", "neighbor 0.005 bin", "group mover id 2",
                     "timestep 1e-4", "fix slide mover move linear 0 0.01 0 units box", "run 2000"]:
            lmp.command(line)
        order = np.argsort(lmp.numpy.extract_atom("id")[:2])  # LAMMPS re-sorts atoms
        x = lmp.numpy.extract_atom("x")[:2][order]
        f = lmp.numpy.extract_atom("f")[:2][order][1]
    finally:
        lmp.close()
    n = (x[1] - x[0]) / np.linalg.norm(x[1] - x[0])
    normal = float(f @ n)
    assert normal == pytest.approx(float(law.force(np.linalg.norm(x[1] - x[0]))), rel=1e-5)
    assert np.linalg.norm(f - normal * n) == pytest.approx(0.3 * normal, rel=1e-6)  # in slip


def test_concurrent_builds_are_safe(tmp_path):
    code = ("from clayflow.engine.plugin import build_plugin; "
            f"print(build_plugin({str(tmp_path)!r}, force=True))")
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=300)[0].strip() for p in procs]
    assert all(p.returncode == 0 for p in procs) and outs[0] == outs[1]
    assert Path(outs[0]).stat().st_size > 10_000 and not list(tmp_path.glob("*.tmp"))
