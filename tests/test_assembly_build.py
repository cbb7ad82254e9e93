"""Building assemblies: sizes, fabric, no initial overlap, walls, data files (numpy + LAMMPS)."""

import math
import re
import warnings

import numpy as np
import pytest

from clayflow import engine
from clayflow.analysis.fabric import orientation_tensor, platelet_normals
from clayflow.errors import ParameterError
from clayflow.laws import BarrierWellLaw
from clayflow.scenes.assembly import DEFAULT_MIN_DISTANCE_UM, AssemblySpec, build_assembly, sample_normals
from helpers import min_interplatelet_distance
from clayflow.scenes.datafile import MDANALYSIS_ATOM_STYLE, wrap


def small(**changes):
    base = dict(n_platelets=20, diameters_um=(0.2, 0.3), solids_fraction=0.04, seed=5)
    base.update(changes)
    return AssemblySpec(**base)


@pytest.mark.parametrize("boundary", ["periodic", "z-walls", "walls"])
def test_no_two_platelets_start_within_the_law_cutoff(boundary):
    spec = small(boundary=boundary, box_aspect=(1, 1, 1.5),
                 solids_fraction=0.04 if boundary != "walls" else 0.025)
    a = build_assembly(spec)
    d = min_interplatelet_distance(a.xyz, a.mol, a.box_um, spec.periodic)
    assert d >= BarrierWellLaw().cutoff_um  # no sphere pair of two platelets interacts
    assert d < 0.2  # and the check is not vacuous: platelets do come close
    clearance = 0.02 + DEFAULT_MIN_DISTANCE_UM
    for axis in np.flatnonzero(~np.array(spec.periodic)):  # every sphere clears every wall
        assert a.xyz[:, axis].min() >= clearance - 1e-12
        assert a.xyz[:, axis].max() <= a.box_um[axis] - clearance + 1e-12


def test_contact_distance_criterion_packs_closer():
    law = BarrierWellLaw()
    a = build_assembly(small(min_centre_distance_um=law.contact_distance_um, solids_fraction=0.07))
    d = min_interplatelet_distance(a.xyz, a.mol, a.box_um, (True, True, True))
    assert law.contact_distance_um <= d < law.cutoff_um


def test_solids_fraction_masses_counts_and_types():
    from clayflow.geometry.volume import sphere_union_volume_um3

    a = build_assembly(small())
    assert math.isclose(a.solids_fraction, 0.04, rel_tol=1e-12)
    # the solid volume is the union of each platelet's spheres (in place, rotated), the
    # nominal hexagon x thickness beside it
    union = [sphere_union_volume_um3(a.xyz[a.mol == m] @ np.linalg.svd(
        a.xyz[a.mol == m] - a.xyz[a.mol == m].mean(axis=0))[2][:2].T, 0.04)
        for m in range(1, a.n_platelets + 1)]
    np.testing.assert_allclose(a.platelet_volumes, union, rtol=1e-4)  # the rule in another frame
    summary = a.summary()
    assert summary["solid_volume_um3"] == pytest.approx(sum(union), rel=1e-4)
    assert summary["nominal_solid_volume_um3"] == pytest.approx(
        (3 * math.sqrt(3) / 8 * a.platelet_diameters ** 2).sum() * 0.04, rel=1e-12)
    assert 1.2 < summary["union_over_nominal_volume"] < 1.9  # D 0.2-0.3 um
    masses = np.bincount(a.mol, weights=a.density * math.pi * 0.04 ** 3 / 6)[1:]
    np.testing.assert_allclose(masses, a.platelet_masses, rtol=1e-12)
    np.testing.assert_allclose(a.platelet_masses, 2.6 * 0.04 * 3 * math.sqrt(3) / 8
                               * a.platelet_diameters ** 2, rtol=1e-12)
    assert a.n_atoms == a.n_spheres_per_platelet.sum()
    assert set(np.unique(a.types)) == {1, 2}
    assert a.summary()["max_body_extent_um"] < 0.5 * a.platelet_diameters.max() + 0.03


def test_same_spec_same_assembly_other_seed_other_assembly():
    a, b, c = build_assembly(small()), build_assembly(small()), build_assembly(small(seed=6))
    assert np.array_equal(a.xyz, b.xyz)
    assert not np.array_equal(a.xyz[:50], c.xyz[:50])


@pytest.mark.parametrize("distribution,diameter", [("uniform", (0.2, 0.4)),
                                                   ("lognormal", (0.28, 0.3, 0.2, 0.4)),
                                                   ("fixed", (0.25,))])
def test_diameter_distributions_stay_in_bounds(distribution, diameter):
    spec = small(distribution=distribution, diameters_um=diameter, n_platelets=15, solids_fraction=0.03)
    a = build_assembly(spec)
    lo, hi = spec.diameter_bounds
    assert lo <= a.platelet_diameters.min() and a.platelet_diameters.max() <= hi


def test_random_and_aligned_fabric():
    rng = np.random.default_rng(0)
    assert abs(orientation_tensor(sample_normals(20000, 0.0, rng))["S_z"]) < 0.02
    assert orientation_tensor(sample_normals(20000, 50.0, rng))["S_z"] > 0.9
    a = build_assembly(small(fabric="aligned", kappa=50.0))
    _, _, n = platelet_normals(a.xyz, a.mol, np.diag(a.box_um))
    # normals recovered from the spheres are the ones used to place the platelets
    np.testing.assert_allclose(np.abs(np.sum(n * a.normals, axis=1)), 1.0, atol=1e-9)
    assert orientation_tensor(n)["S_z"] > 0.85


@pytest.mark.parametrize("changes,name", [
    (dict(n_platelets=0), "n_platelets"),
    (dict(diameters_um=(0.2,)), "diameters_um"),
    (dict(diameters_um=(0.4, 0.2)), "diameters_um"),
    (dict(diameters_um=(0.01, 0.3)), "diameters_um"),  # below the sphere spacing
    (dict(distribution="gamma"), "distribution"),
    (dict(fabric="woven"), "fabric"),
    (dict(boundary="closed"), "boundary"),
    (dict(solids_fraction=0.6), "solids_fraction"),
    (dict(solids_fraction=0.3, max_attempts=200), "solids_fraction"),  # RSA cannot fill it
    (dict(n_platelets=2, solids_fraction=0.2), "solids_fraction"),  # box smaller than a platelet
    (dict(box_um=(1.0, 1.0)), "box_um"),
])
def test_bad_geometry_is_a_clear_parameter_error(changes, name):
    with pytest.raises(ParameterError, match=name):
        build_assembly(small(**changes))


def test_data_file_wraps_with_image_flags_and_lammps_builds_whole_bodies(tmp_path):
    a = build_assembly(small(n_platelets=8, solids_fraction=0.03))
    path = a.write(tmp_path / "a.data")
    x, image = wrap(a.xyz, np.zeros(3), a.box_um, (True, True, True))
    assert np.all((x >= 0) & (x < a.box_um)) and np.abs(image).max() >= 1
    log = tmp_path / "log.lammps"
    lmp = engine.new_lammps(["-log", str(log), "-screen", "none"])
    try:
        for cmd in ["units micro", "atom_style hybrid sphere molecular", "atom_modify map array",
                    f"read_data {path}", "comm_modify cutoff 0.3", "fix b all rigid/small molecule"]:
            lmp.command(cmd)
        n = lmp.get_natoms()
        order = np.argsort(lmp.numpy.extract_atom("id")[:n])
        mass = lmp.numpy.extract_atom("rmass")[:n][order]
        mol = lmp.numpy.extract_atom("molecule")[:n][order]
    finally:
        lmp.close()
    assert n == a.n_atoms and np.array_equal(mol, a.mol)
    np.testing.assert_allclose(np.bincount(mol, weights=mass)[1:], a.platelet_masses, rtol=1e-10)
    text = log.read_text()
    assert f"{a.n_platelets} rigid bodies" in text
    extent = float(re.search(r"([\d.eE+-]+) = max distance from body owner", text).group(1))
    # whole bodies (not box-wide), and the extent is the one clayflow plans the ghost cutoff on
    assert extent == pytest.approx(a.max_body_extent_um, rel=1e-6)


def test_mdanalysis_reads_the_assembly_data_file(tmp_path):
    import MDAnalysis as mda

    a = build_assembly(small(n_platelets=8, solids_fraction=0.03))
    path = a.write(tmp_path / "a.data")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(str(path), atom_style=MDANALYSIS_ATOM_STYLE)
    assert len(u.atoms) == a.n_atoms and len(u.residues) == a.n_platelets
    np.testing.assert_array_equal(u.atoms.resids, a.mol)
    x, _ = wrap(a.xyz, np.zeros(3), a.box_um, (True, True, True))
    np.testing.assert_allclose(u.atoms.positions, x, atol=1e-5)  # float32


def test_stacks_are_face_face_platelets_with_aligned_normals():
    from clayflow.analysis.fabric import frame_fabric
    from clayflow.geometry import PlateletSpec, build_platelet

    p = build_platelet(PlateletSpec(diameter_um=0.2, jitter=0.0))
    flat = np.column_stack([p.uv, np.zeros(p.n_spheres)])
    types = np.where(p.is_edge, 2, 1)
    # three platelets stacked face to face 0.039 um apart (in contact), a fourth standing on
    # its edge beside them (its normal along x), touching the top one's face, and a fifth alone
    standing = np.column_stack([np.zeros(p.n_spheres), p.uv[:, 0], p.uv[:, 1]])
    bodies = [flat, flat + [0, 0, 0.039], flat + [0, 0, 0.078],
              standing + [0, 0, 0.078 + 0.039 + 0.1], flat + [1.0, 1.0, 0.5]]
    xyz = np.vstack(bodies)
    mol = np.repeat(np.arange(1, 6), p.n_spheres)
    fab = frame_fabric(xyz, [3.0, 3.0, 3.0, 90, 90, 90], mol, np.tile(types, 5),
                       (False, False, False), contact_distance_um=0.045, cutoff_um=0.06)
    assert fab["contacts"]["FF"] == 2  # the stack's two contacts
    assert fab["n_contacts"] == 3  # and the standing platelet's edge on the top face
    # stacks of 3, 1 and 1: a platelet picked at random is in a stack of (9 + 1 + 1) / 5
    assert fab["stack_max_size"] == 3
    assert fab["stack_mean_size"] == pytest.approx(11 / 5)
    assert fab["stacked_fraction"] == pytest.approx(3 / 5)


def test_a_platelet_longer_than_half_the_box_keeps_its_normal_and_centre():
    """In a compressed periodic sample a platelet standing on its edge can span more than half
    the box's z edge: its spheres, wrapped into the box, must still come back whole (the
    minimum image about its first sphere alone broke 6-8 of 40 platelets there)."""
    from clayflow.geometry import PlateletSpec, build_platelet

    p = build_platelet(PlateletSpec(diameter_um=0.25, jitter=0.0))
    standing = np.column_stack([np.zeros(p.n_spheres), p.uv[:, 0], p.uv[:, 1]])  # normal x
    tilted = standing @ np.array([[1, 0, 0], [0, np.cos(0.3), -np.sin(0.3)],
                                  [0, np.sin(0.3), np.cos(0.3)]]).T
    box = np.array([0.6, 0.6, 0.3])  # z edge 0.3: the platelets span 0.26 and 0.29 in z
    centres = np.array([[0.1, 0.3, 0.15], [0.4, 0.2, 0.02]])
    xyz = np.vstack([standing + centres[0], tilted + centres[1]])
    assert np.ptp(xyz[:p.n_spheres, 2]) > 0.5 * box[2] and np.ptp(xyz[p.n_spheres:, 2]) > 0.5 * box[2]
    mol = np.repeat([1, 2], p.n_spheres)
    wrapped = np.mod(xyz, box)
    ids, found, normals = platelet_normals(wrapped, mol, np.diag(box))
    np.testing.assert_allclose(np.mod(found - centres + 0.5 * box, box) - 0.5 * box, 0.0,
                               atol=1e-12)
    np.testing.assert_allclose(np.abs(normals[0]), [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(np.abs(normals[1]), [1, 0, 0], atol=1e-12)
