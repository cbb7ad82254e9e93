"""Data files round-trip through LAMMPS and MDAnalysis."""

import warnings

import numpy as np
import pytest

from clayflow import engine
from clayflow.geometry import PlateletSpec
from clayflow.scenes import INTERACTIONS, MDANALYSIS_ATOM_STYLE, pair_scene


@pytest.fixture(params=INTERACTIONS)
def scene(tmp_path, request):
    scene = pair_scene(request.param, PlateletSpec(diameter_um=0.4, seed=1),
                       PlateletSpec(diameter_um=0.2, seed=2), 0.01, 15.0)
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


def test_cropped_scene_keeps_the_driven_platelet_and_an_anchor_first(tmp_path):
    full = pair_scene("face-face", PlateletSpec(diameter_um=0.6, seed=1),
                      PlateletSpec(diameter_um=0.2, seed=2), 0.01)
    cropped = full.cropped(0.1, 0.0)
    assert 0 < cropped.n_big < full.n_big
    xyz, _, mol, _, _ = cropped.arrays()
    assert mol[0] == 1 and (mol == 2).sum() == full.small.n_spheres
    # every kept fixed sphere is within reach of the driven platelet at the closest approach
    closest = full.at(0.0).small_xyz
    d = np.linalg.norm(xyz[mol == 1][:, None] - closest[None], axis=-1).min(axis=1)
    assert d.max() <= 0.1 + 1e-12
    left_out = np.linalg.norm(full.big_xyz[:, None] - closest[None], axis=-1).min(axis=1)
    assert (left_out <= 0.1).sum() == cropped.n_big  # and none within reach was dropped
