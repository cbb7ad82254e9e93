"""Rim-row arrangements (poisson-disk, blue-noise, lloyd, spiral): counts, rim, distances,
density, determinism, and a numpy face-face force against the continuum (no LAMMPS)."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial import cKDTree

from clayflow.errors import ParameterError
from clayflow.geometry import PlateletSpec, build_platelet, hexagon_distance_inside
from clayflow.geometry.arrangements import golden_spiral, relaxed_apart
from clayflow.geometry.platelet import _layout, lattice_face_density
from clayflow.laws.continuum import sheet_force
from clayflow.laws.normal import BarrierWellLaw

NEW = ("blue-noise", "lloyd", "spiral")
L = 0.025  # um, the default spacing
#: the closest two face spheres / a face sphere and a rim sphere may come, in l (measured on
#: D = 1 um, seeds 1-3: blue-noise 0.80 / 0.81, lloyd 0.66 / 0.68, spiral 0.79 / 0.43)
MIN_FACE = {"blue-noise": 0.8 * (1 - 1e-9), "lloyd": 0.6, "spiral": 0.75}
MIN_RIM = {"blue-noise": 0.8 * (1 - 1e-9), "lloyd": 0.6, "spiral": 0.4}


def small(arrangement, seed=1, **changes):
    return build_platelet(PlateletSpec(diameter_um=1.0, arrangement=arrangement, seed=seed, **changes))


@pytest.mark.parametrize("arrangement", NEW)
def test_the_lattice_count_and_the_poisson_disk_rim(arrangement):
    lattice, poisson, p = small("jitter", jitter=0.0), small("poisson-disk"), small(arrangement)
    assert (p.n_spheres, p.n_edge) == (lattice.n_spheres, lattice.n_edge) == (1387, 126)
    np.testing.assert_array_equal(p.is_edge, lattice.is_edge)
    np.testing.assert_array_equal(p.uv[p.is_edge], poisson.uv[poisson.is_edge])
    depth = hexagon_distance_inside(p.uv[~p.is_edge], 0.5 + L, 0.0)
    # the face stays off the rim row: half a row spacing in (the spiral's n deepest points
    # end where the count puts them, 0.9966 of it on this platelet)
    assert depth.min() >= L * math.sqrt(3) / 4 * (0.99 if arrangement == "spiral" else 1 - 1e-9)


@pytest.mark.parametrize("arrangement", NEW)
def test_minimum_distances(arrangement):
    for seed in (1, 2):
        p = small(arrangement, seed)
        face, rim = p.uv[~p.is_edge], p.uv[p.is_edge]
        assert cKDTree(face).query(face, k=2)[0][:, 1].min() >= MIN_FACE[arrangement] * L
        assert cKDTree(rim).query(face)[0].min() >= MIN_RIM[arrangement] * L


def smooth_density(platelet, radius_um: float) -> float:
    """Face spheres per um^2 under the window (1 - r^2/R^2)^2 (no boundary counting noise)."""
    r2 = (platelet.uv[~platelet.is_edge] ** 2).sum(axis=1) / radius_um ** 2
    return float(np.clip(1.0 - r2, 0.0, None).__pow__(2).sum() / (math.pi * radius_um ** 2 / 3.0))


def test_interior_density_is_the_lattice_density():
    """Within 0.4 % over r < 0.35 um of the 1 um platelet for every seed; Poisson disks, with
    random sequential addition's count fluctuations, miss that on some of the same seeds."""
    n = lattice_face_density(L)
    for arrangement in NEW:
        for seed in (1, 2, 3):
            assert smooth_density(small(arrangement, seed), 0.35) == pytest.approx(n, rel=0.004)
    poisson = [abs(smooth_density(small("poisson-disk", s), 0.35) / n - 1) for s in (1, 2, 3)]
    assert max(poisson) > 0.004


@pytest.mark.parametrize("arrangement", NEW)
def test_same_seed_same_platelet_other_seed_other_face(arrangement):
    first = small(arrangement, 4).uv.copy()
    _layout.cache_clear()
    np.testing.assert_array_equal(small(arrangement, 4).uv, first)
    other = small(arrangement, 5)
    assert np.abs(other.uv[~other.is_edge] - first[~other.is_edge]).max() > L


def test_face_face_force_follows_the_continuum_without_lammps():
    """Sum of the default law over sphere pairs (numpy) at h = 0.008 um, mean of rotations
    0/15/30/45 deg: within 1 % of N_small 2 pi n D E(D) for blue-noise and lloyd (Poisson
    disks, seeds 1/2: 1.9 % below, their big platelet is 1.6 % short under the small one)."""
    law, h, thickness = BarrierWellLaw(), 0.008, 0.04
    distance = h + thickness
    reach = math.sqrt(law.cutoff_um ** 2 - distance ** 2)
    for arrangement in ("blue-noise", "lloyd"):
        big = build_platelet(PlateletSpec(diameter_um=2.0, arrangement=arrangement, seed=1))
        tree = cKDTree(big.uv)
        forces = []
        for rotation in (0.0, 15.0, 30.0, 45.0):
            driven = small(arrangement, 2, rotation_deg=rotation)
            pairs = tree.sparse_distance_matrix(cKDTree(driven.uv), reach, output_type="ndarray")
            r = np.sqrt(pairs["v"] ** 2 + distance ** 2)
            assert r.size > 10 * driven.n_spheres  # not vacuous: every sphere has neighbours
            forces.append(float((law.force(r) * distance / r).sum()))
        continuum = driven.n_spheres * sheet_force(law, distance, lattice_face_density(L))
        assert np.mean(forces) == pytest.approx(continuum, rel=0.01)


def test_bad_arrangement_and_unreachable_placements_raise_parameter_errors():
    with pytest.raises(ParameterError, match="blue-noise, lloyd, spiral"):
        PlateletSpec(arrangement="lloid")
    start = build_platelet(PlateletSpec(diameter_um=0.4, arrangement="poisson-disk")).uv
    with pytest.raises(ParameterError, match="minimum distance"):
        relaxed_apart(start, lambda p: hexagon_distance_inside(p, 0.2 + L, 0.0), 0.0, 1.2 * L,
                      np.zeros((0, 2)), max_iterations=20)
    with pytest.raises(ParameterError, match="at most"):
        golden_spiral(10_000, lambda p: -np.hypot(*p.T), 1847.5, 0.1, seed=1)


def test_rotation_turns_the_new_arrangements_with_the_outline():
    p = small("lloyd", 3)
    turned = build_platelet(replace(p.spec, rotation_deg=90.0))
    back = turned.uv @ np.array([[0.0, -1.0], [1.0, 0.0]])  # turned back by -90 deg
    np.testing.assert_allclose(back, p.uv, atol=1e-12)
