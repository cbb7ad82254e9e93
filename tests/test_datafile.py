"""Data files round-trip through LAMMPS and MDAnalysis."""

import warnings

import numpy as np
import pytest

from clayflow import engine
from clayflow.geometry import PlateletSpec, build_platelet
from clayflow.scenes import MDANALYSIS_ATOM_STYLE, FaceFaceScene


@pytest.fixture
def scene(tmp_path):
    big = build_platelet(PlateletSpec(diameter_um=0.4, seed=1))
    small = build_platelet(PlateletSpec(diameter_um=0.2, seed=2, rotation_deg=15.0))
    scene = FaceFaceScene(big=big, small=small, separation_um=0.01)
    return scene, scene.write(tmp_path / "two.data")


@pytest.mark.lammps
def test_lammps_reads_positions_types_molecules_and_masses(scene):
    scene, path = scene
    lmp = engine.new_lammps(["-log", "none", "-screen", "none"])
    try:
        for cmd in ["units micro", "atom_style hybrid sphere molecular", "atom_modify map array",
                    f"read_data {path}"]:
            lmp.command(cmd)
        n = lmp.get_natoms()
        ids = lmp.numpy.extract_atom("id")[:n]
        order = np.argsort(ids)
        x = lmp.numpy.extract_atom("x")[:n][order]
        mol = lmp.numpy.extract_atom("molecule")[:n][order]
        mass = lmp.numpy.extract_atom("rmass")[:n][order]
        types = lmp.numpy.extract_atom("type")[:n][order]
        radius = lmp.numpy.extract_atom("radius")[:n][order]
    finally:
        lmp.close()
    xyz, t, m, _, _ = scene.arrays()
    assert n == scene.n_atoms
    np.testing.assert_allclose(x, xyz, atol=1e-14)
    np.testing.assert_array_equal(types, t)
    np.testing.assert_array_equal(mol, m)
    np.testing.assert_allclose(radius, 0.02, rtol=1e-12)
    # masses: each platelet weighs rho * area * thickness, overlaps notwithstanding
    assert mass[mol == 1].sum() == pytest.approx(scene.big.spec.mass_pg, rel=1e-10)
    assert mass[mol == 2].sum() == pytest.approx(scene.small.spec.mass_pg, rel=1e-10)


def test_mdanalysis_reads_the_data_file(scene):
    import MDAnalysis as mda

    scene, path = scene
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(str(path), format="DATA", atom_style=MDANALYSIS_ATOM_STYLE)
    xyz, t, m, _, _ = scene.arrays()
    assert u.atoms.n_atoms == scene.n_atoms
    np.testing.assert_allclose(u.atoms.positions, xyz, atol=1e-5)  # float32
    np.testing.assert_array_equal(u.atoms.resids, m)
    np.testing.assert_array_equal(u.atoms.types.astype(int), t)
