"""The clayflow/table plugin: build and cache, fallback, standalone decks, history, MPI ranks.

Real LAMMPS throughout; the plugin is compiled once per session (conftest.plugin_cache). The
shear runs are the cheap test scene (0.6 and 0.2 um platelets), a few thousand steps.
"""

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from clayflow import engine
from clayflow.analysis import read_forces_dat
from clayflow.engine import plugin
from clayflow.errors import LawError, PluginBuildError
from clayflow.geometry import PlateletSpec
from clayflow.laws import TangentialLaw
from clayflow.protocols import backend
from clayflow.protocols.pair.shear import ShearProtocol
from clayflow.protocols.pair.two_spheres import TwoSphereCheck
from clayflow.store import load_tag
from clayflow.protocols.runner import run as run_protocol

COULOMB = TangentialLaw("coulomb", 20.0, 0.2, offset_nN=0.005)


def cheap_plugin_shear(**changes) -> ShearProtocol:
    base = dict(big=PlateletSpec(diameter_um=0.6, seed=1), small=PlateletSpec(diameter_um=0.2, seed=2),
                tangential=COULOMB, tangential_backend="plugin", loads_nN=(0.0, 1.0),
                shear_travel_um=0.03, shear_steps=3000, settle_steps=1000, sample_every=50)
    return ShearProtocol(**{**base, **changes})


# ------------------------------------------------------------------ fallback

@pytest.fixture
def no_compiler(tmp_path, monkeypatch):
    """A machine without a C++ compiler and with no plugin built yet."""
    monkeypatch.setenv(plugin.CXX_ENV, str(tmp_path / "no-such-c++"))
    monkeypatch.setenv(plugin.CACHE_ENV, str(tmp_path / "empty-cache"))
    monkeypatch.setattr(backend, "_said", set())
    return tmp_path


def test_without_a_compiler_auto_falls_back_to_granular_in_one_line(no_compiler, caplog):
    with pytest.raises(PluginBuildError, match=r"no C\+\+ compiler found"):
        plugin.build_plugin()
    shear = cheap_plugin_shear(tangential=TangentialLaw("coulomb", 20.0, 0.2),
                               tangential_backend="auto")
    assert shear.backend.backend == "granular" and shear.backend.reason.startswith("fallback")
    said = [r.getMessage() for r in caplog.records if r.name == "clayflow"]
    assert len(said) == 1 and "\n" not in said[0]
    assert "no C++ compiler" in said[0] and "granular" in said[0]
    shear.check()  # the granular deck is what runs: tables and timestep checked for it
    # a law granular cannot express is refused, naming why, before anything runs
    with pytest.raises(LawError, match="needs the clayflow/table plugin.*F_s0"):
        cheap_plugin_shear(tangential_backend="auto").check()
    with pytest.raises(PluginBuildError, match=r"no C\+\+ compiler"):
        cheap_plugin_shear().check()  # asked for the plugin: no silent fallback


def test_cli_without_a_compiler(no_compiler):
    env = {**os.environ}
    run = lambda *args: subprocess.run([sys.executable, "-m", "clayflow.cli", "deck", "shear",  # noqa: E731
                                        "--tangential", "coulomb", "--mu-s", "0.2", *args],
                                       cwd=no_compiler, env=env, capture_output=True, text=True)
    fallback = run("--out", "a")
    assert fallback.returncode == 0, fallback.stderr
    assert len(fallback.stderr.strip().splitlines()) == 1 and "granular" in fallback.stderr
    assert not (no_compiler / "a" / "deck" / "plugin").exists()
    refused = run("--fs0", "0.01", "--out", "b")
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1
    assert "F_s0" in refused.stderr and not (no_compiler / "b").exists()


# ------------------------------------------------------------------ standalone decks

@pytest.mark.lammps
def test_deck_runs_under_lmp_and_rebuilds_from_its_own_folder(tmp_path):
    check = TwoSphereCheck(tangential=COULOMB, tangential_backend="plugin", distances_um=(0.042,))
    in_process = next(iter(check.compare_all(run_protocol(check, tmp_path / "run").analysis).values()))
    deck = tmp_path / "run" / "deck"
    assert sorted(p.name for p in (deck / "plugin").iterdir()) == sorted(
        ["build.json", "build.sh", plugin.SOURCE_NAME, Path(check.backend.plugin_path).name])

    def lmp(out, **variables):
        engine.run_lmp(deck / "r_0.0420.lmp", cwd=deck, variables={"out": out, **variables})
        return read_forces_dat(out / "r_0.0420" / "forces.dat")["tangential_force_nN"]

    measured = np.array(in_process["curve"]["tangential_force_nN"])
    np.testing.assert_array_equal(lmp(tmp_path / "lmp"), measured)  # the very same deck
    # a cluster user's rebuild: build.sh with their headers and MPI wrapper
    headers = plugin.lammps_headers()["include"]
    env = {**os.environ, "LAMMPS_INCLUDE": str(headers),
           "MPICXX": str(Path(sys.executable).with_name("mpicxx")),
           "MPICH_CXX": plugin.find_compiler()}
    subprocess.run(["sh", str(deck / "plugin" / "build.sh")], env=env, check=True,
                   capture_output=True, text=True)
    rebuilt = lmp(tmp_path / "rebuilt", plugin="plugin/clayflow_table.so")
    np.testing.assert_allclose(rebuilt, measured, rtol=0, atol=1e-15)
    log = (tmp_path / "rebuilt" / "r_0.0420" / "log.lammps")
    assert not log.exists() or "clayflow_table.so" in log.read_text()


# ------------------------------------------------------------------ history

def replay(deck: Path, deck_dir: Path, out: Path, before_first_run: str = ""):
    """Run a case deck command by command in-process, with one extra command before its first
    ``run`` (tests only: the shipped decks are never changed); returns the log text."""
    out.mkdir(parents=True, exist_ok=True)
    lmp = engine.new_lammps(["-log", str(out / "log.lammps"), "-screen", "none", "-var", "deck",
                             str(deck_dir), "-var", "out", str(out)])
    try:
        inserted = False
        for line in engine.logical_lines(deck):
            if line.strip().startswith("run ") and not inserted and before_first_run:
                lmp.command(before_first_run)
                inserted = True
            lmp.command(line)
    finally:
        lmp.close()
    return (out / "log.lammps").read_text()


def neighbour_builds(log: str) -> int:
    return sum(int(line.split("=")[1]) for line in log.splitlines()
               if line.startswith("Neighbor list builds"))


@pytest.mark.lammps
def test_history_survives_neighbour_list_rebuilds(tmp_path):
    protocol = cheap_plugin_shear(loads_nN=(1.0,))
    protocol.write_deck(tmp_path / "deck")
    deck = tmp_path / "deck" / f"{load_tag(1.0)}.lmp"
    rarely = replay(deck, tmp_path / "deck", tmp_path / "rarely")
    always = replay(deck, tmp_path / "deck", tmp_path / "always",
                    "neigh_modify every 1 delay 0 check no")
    assert neighbour_builds(always) > 20 * neighbour_builds(rarely) > 0
    a, b = (read_forces_dat(tmp_path / name / load_tag(1.0) / "forces.dat")
            for name in ("rarely", "always"))
    assert np.abs(a["tangential_force_nN"]).max() > 0.1  # the tangential springs carry load
    np.testing.assert_allclose(b["tangential_force_nN"], a["tangential_force_nN"], rtol=0,
                               atol=1e-9 * np.abs(a["tangential_force_nN"]).max())


@pytest.mark.lammps
def test_history_is_reset_once_a_pair_leaves_the_cutoff(tmp_path):
    from helpers import load_deck

    check = TwoSphereCheck(tangential=COULOMB, tangential_backend="plugin", distances_um=(0.040,))
    deck = check.write_deck(tmp_path / "deck")[0]
    cutoff, reach = check.law.cutoff_um, check.law.cutoff_um + 0.005  # 0.005: the deck's skin
    after = {}
    for far in (cutoff - 0.002, cutoff + 0.002, reach + 0.02):  # kept; reset; out of the list
        lmp = load_deck(deck, tmp_path / "deck", tmp_path / f"out-{far}")
        try:
            lmp.command("run 2000")  # slide: the spring reaches its limit
            assert lmp.extract_variable("ft") > 0.02
            x = lmp.numpy.extract_atom("x")[:2][np.argsort(lmp.numpy.extract_atom("id")[:2])]
            n = (x[1] - x[0]) / np.linalg.norm(x[1] - x[0])
            out = far - np.linalg.norm(x[1] - x[0])
            steps = 1000
            v = out / (steps * check.timestep_us)
            lmp.command("unfix slide")
            for sign in (1, -1):  # straight out along the centre line and back: no tangential motion
                lmp.command(f"fix radial mover move linear {sign * v * n[0]:.17g} "
                            f"{sign * v * n[1]:.17g} 0.0 units box")
                lmp.command(f"run {steps}")
                lmp.command("unfix radial")
            after[far] = lmp.extract_variable("ft")
        finally:
            lmp.close()
    kept, reset, dropped = after.values()
    assert kept > 1e-3  # within the cutoff the spring is kept (limited by F_s0 + mu_s F_N)
    assert abs(reset) < 1e-12 and abs(dropped) < 1e-12  # a pair that left starts afresh


# ------------------------------------------------------------------ MPI

@pytest.mark.lammps
def test_one_and_two_ranks_give_the_same_shear_curves(tmp_path):
    protocol = cheap_plugin_shear()
    run_protocol(protocol, tmp_path / "run", progress=lambda line: None, figures=False)
    deck = tmp_path / "run" / "deck"
    for n in (1, 2):
        engine.run_lmp(deck / "in.shear.lmp", cwd=deck, nprocs=n,
                       variables={"out": tmp_path / f"np{n}"}, log_file=tmp_path / f"np{n}.log")
    assert "1 by 2 by 1 MPI processor grid" in (tmp_path / "np2.log").read_text()
    # the split plane y = mid-box crosses the driven platelet's path: atoms change rank
    data = (deck / "data" / "shear.data").read_text().splitlines()
    ylo, yhi = (float(v) for v in next(line for line in data if "ylo" in line).split()[:2])
    atoms = np.array([line.split()[:8] for line in data[data.index("Atoms # hybrid sphere molecular") + 2:]
                      if line.strip()][:], float)
    y_small = atoms[atoms[:, 7] == 2, 3]
    mid = 0.5 * (ylo + yhi)
    assert np.sum((y_small < mid) & (y_small > mid - protocol.shear_travel_um)) > 5
    for load in protocol.loads_nN:
        tag = load_tag(load)
        runs = [read_forces_dat(folder / tag / "forces.dat")
                for folder in (tmp_path / "run" / "raw", tmp_path / "np1", tmp_path / "np2")]
        scale = np.abs(runs[0]["tangential_force_nN"]).max()
        assert scale > 0.1
        for other in runs[1:]:
            for column in ("tangential_force_nN", "normal_force_nN", "separation_um"):
                np.testing.assert_allclose(other[column], runs[0][column], rtol=0,
                                           atol=1e-9 * max(np.abs(runs[0][column]).max(), 1e-3))


def test_new_protocols_reuse_the_build(monkeypatch):
    calls = []
    monkeypatch.setattr(plugin, "_outcomes", {})
    real = plugin.build_plugin
    monkeypatch.setattr(plugin, "build_plugin", lambda *a, **k: calls.append(1) or real(*a, **k))
    for mu in (0.1, 0.2, 0.3):
        assert replace(cheap_plugin_shear(), tangential=TangentialLaw("coulomb", 20.0, mu)).backend.backend == "plugin"
    assert len(calls) == 1


@pytest.mark.lammps
def test_a_deck_whose_plugin_cannot_load_says_why(tmp_path):
    from clayflow.errors import SimulationError

    check = TwoSphereCheck(tangential=COULOMB, tangential_backend="plugin", distances_um=(0.042,))
    deck = check.write_deck(tmp_path / "deck")[0]
    with pytest.raises(SimulationError, match="plugin was not loaded") as info:
        engine.run_deck(deck, {"deck": tmp_path / "deck", "out": tmp_path / "raw",
                               "plugin": tmp_path / "missing.so"}, tmp_path / "log.lammps")
    assert "Unrecognized pair style 'clayflow/table'" in str(info.value)
