import math
from dataclasses import replace

import numpy as np
import pytest

from clayflow.errors import ParameterError
from clayflow.geometry import (EDGE_TYPE, FACE_TYPE, PlateletSpec, build_platelet, count_report,
                               hexagon_distance_inside)


def test_default_counts_are_centred_hexagonal_numbers_within_2_percent_of_paper():
    rows = {r["diameter_um"]: r for r in count_report()}
    # D/(2l) + 1 rings: 3m(m+1)+1 with m = 41 and 21
    assert rows[2.0]["spheres"] == 3 * 41 * 42 + 1 == 5167
    assert rows[1.0]["spheres"] == 3 * 21 * 22 + 1 == 1387
    for row in rows.values():
        assert abs(row["relative_difference"]) < 0.02


def test_jitter_stays_inside_its_square_and_uses_it():
    spec = PlateletSpec(diameter_um=0.6, jitter=0.4, seed=3)
    p = build_platelet(spec)
    offset = p.uv - p.site_uv
    half = 0.5 * 0.4 * spec.spacing_um
    assert np.abs(offset).max() <= half * (1 + 1e-12)
    # uniform in the square: the extremes come close to the bound, the mean close to 0
    assert np.abs(offset).max() > 0.95 * half
    assert np.abs(offset.mean(axis=0)).max() < 0.1 * half


def test_zero_jitter_is_the_regular_lattice():
    p = build_platelet(PlateletSpec(diameter_um=0.6, jitter=0.0))
    np.testing.assert_array_equal(p.uv, p.site_uv)
    d = np.linalg.norm(p.uv[:, None] - p.uv[None], axis=-1)
    d[d == 0] = np.inf
    assert d.min() == pytest.approx(0.025, rel=1e-12)


def test_same_seed_same_platelet_other_seed_other_platelet():
    spec = PlateletSpec(diameter_um=0.6, seed=7)
    np.testing.assert_array_equal(build_platelet(spec).uv, build_platelet(spec).uv)
    other = build_platelet(replace(spec, seed=8)).uv
    assert np.abs(other - build_platelet(spec).uv).max() > 1e-3


def test_edge_spheres_are_the_outer_ring():
    spec = PlateletSpec(diameter_um=1.0, jitter=0.0)
    p = build_platelet(spec)
    assert p.n_edge == 6 * 21  # the ring m = 21 has 6m sites
    depth = hexagon_distance_inside(p.site_uv, 0.5 + spec.spacing_um, 0.0)
    assert np.all(depth[p.is_edge] < 1e-12)
    assert np.all(depth[~p.is_edge] > 0.8 * spec.spacing_um * math.sqrt(3) / 2)
    assert set(np.unique(p.types)) == {FACE_TYPE, EDGE_TYPE}


@pytest.mark.parametrize("arrangement", ["jitter", "poisson-disk"])
def test_every_diameter_has_a_rim_row_of_six_sides(arrangement):
    # D/2 + l that is not a whole number of rows (D = 0.23, 0.28, 0.34, 0.39 um) puts the
    # outermost row inside the boundary: it is still the rim, a whole ring of 6 m sites
    for d in np.round(np.arange(0.20, 0.405, 0.01), 3):
        spec = PlateletSpec(diameter_um=float(d), jitter=0.0, arrangement=arrangement)
        p = build_platelet(spec)
        rings = round((math.sqrt(12 * p.n_spheres - 3) - 3) / 6)  # N = 3 m (m + 1) + 1
        assert p.n_edge == 6 * rings, d
        depth = hexagon_distance_inside(p.site_uv, d / 2 + spec.spacing_um, 0.0)
        row = spec.spacing_um * math.sqrt(3) / 2
        # the rim row at one depth, the face half a row or more inside it (Poisson disks'
        # face spheres keep half a row off the rim, the lattice's a whole row)
        assert np.ptp(depth[p.is_edge]) < 1e-9
        assert depth[~p.is_edge].min() >= depth[p.is_edge].max() + 0.5 * row - 1e-9


def test_mass_is_density_area_thickness_shared_equally():
    spec = PlateletSpec(diameter_um=2.0)
    p = build_platelet(spec)
    expected = 2.6 * (3 * math.sqrt(3) / 2) * 1.0 ** 2 * 0.04
    assert spec.mass_pg == pytest.approx(expected, rel=1e-12)
    assert p.sphere_mass_pg * p.n_spheres == pytest.approx(expected, rel=1e-12)


def test_rotation_by_60_degrees_maps_the_lattice_onto_itself():
    a = build_platelet(PlateletSpec(diameter_um=0.6, jitter=0.0))
    b = build_platelet(PlateletSpec(diameter_um=0.6, jitter=0.0, rotation_deg=60.0))
    key = lambda uv: np.round(uv / 1e-9).astype(np.int64)  # noqa: E731
    assert set(map(tuple, key(a.uv))) == set(map(tuple, key(b.uv)))
    c = build_platelet(PlateletSpec(diameter_um=0.6, jitter=0.0, rotation_deg=30.0))
    assert set(map(tuple, key(a.uv))) != set(map(tuple, key(c.uv)))


@pytest.mark.parametrize("k", [2, 4])
def test_a_denser_rim_puts_k_spheres_per_spacing_on_the_same_hexagon(k):
    spec = PlateletSpec(diameter_um=1.0, jitter=0.4, arrangement="poisson-disk", seed=3,
                        rim_spheres_per_spacing=k)
    p = build_platelet(spec)
    plain = build_platelet(replace(spec, rim_spheres_per_spacing=1))
    assert p.n_edge == 6 * 21 * k and p.n_spheres - p.n_edge == plain.n_spheres - plain.n_edge
    rim = p.site_uv[p.is_edge]
    assert np.abs(hexagon_distance_inside(rim, 0.5 + spec.spacing_um, 0.0)).max() < 1e-12
    d = np.linalg.norm(rim[:, None] - rim[None], axis=-1)
    d[d == 0] = np.inf
    np.testing.assert_allclose(d.min(axis=1), spec.spacing_um / k, rtol=1e-9)
    # jittered along the rim by j l / (2k) at most: the spheres keep their order and their row
    offset = p.uv[p.is_edge] - rim
    assert np.linalg.norm(offset, axis=1).max() <= 0.5 * 0.4 * spec.spacing_um / k * math.sqrt(2)
    assert np.abs(hexagon_distance_inside(p.uv[p.is_edge & ~_corners(p)], 0.5 + spec.spacing_um,
                                          0.0)).max() < 1e-12


def _corners(p):
    rim = np.linalg.norm(p.site_uv, axis=1)
    return p.is_edge & np.isclose(rim, rim[p.is_edge].max())


def test_fixed_rim_corners_keep_the_corner_spheres_on_their_sites_and_only_them():
    spec = PlateletSpec(diameter_um=1.0, jitter=0.4, arrangement="poisson-disk", seed=3)
    jittered, fixed = build_platelet(spec), build_platelet(replace(spec, fixed_rim_corners=True))
    corners = _corners(jittered)
    assert corners.sum() == 6
    # jittered along one of its two sides, a corner leaves the other side's row
    assert np.abs(hexagon_distance_inside(jittered.uv[corners], 0.5 + spec.spacing_um, 0.0)).max() > 1e-4
    np.testing.assert_array_equal(fixed.uv[corners], fixed.site_uv[corners])
    np.testing.assert_array_equal(fixed.uv[~corners & fixed.is_edge], jittered.uv[~corners & jittered.is_edge])


@pytest.mark.parametrize("field,value", [("diameter_um", -1.0), ("diameter_um", 0.0),
                                         ("thickness_um", 0.0), ("spacing_um", -0.01),
                                         ("jitter", 1.5), ("jitter", -0.1),
                                         ("spacing_um", 3.0), ("seed", -1),
                                         ("rim_spheres_per_spacing", 0),
                                         ("rim_spheres_per_spacing", 1.5),
                                         ("fixed_rim_corners", "yes")])
def test_bad_geometry_names_the_parameter(field, value):
    with pytest.raises(ParameterError, match=field):
        PlateletSpec(**{field: value})


def test_the_union_volume_of_spheres_against_analytic_cases():
    """One sphere, isolated spheres and two overlapping spheres (the lens formula), to the
    stated error; whole platelets converge with the number of angles."""
    from dataclasses import replace

    from clayflow.geometry.volume import (UNION_VOLUME_RELATIVE_ERROR, nominal_volume_um3,
                                          platelet_union_volume_um3, sphere_union_volume_um3)

    d = 0.04
    r = d / 2
    one = 4.0 / 3.0 * math.pi * r ** 3
    assert sphere_union_volume_um3(np.zeros((1, 2)), d) == pytest.approx(one, rel=1e-13)
    apart = np.array([[0.0, 0.0], [0.05, 0.0], [0.0, 0.041], [0.1, 0.1]])  # none overlaps
    assert sphere_union_volume_um3(apart, d) == pytest.approx(4 * one, rel=1e-13)
    for s in np.linspace(d / 8, 0.999 * d, 40):
        lens = math.pi * (4 * r + s) * (2 * r - s) ** 2 / 12
        got = sphere_union_volume_um3(np.array([[0.0, 0.0], [s * 0.6, s * 0.8]]), d)
        assert abs(got / (2 * one - lens) - 1) < UNION_VOLUME_RELATIVE_ERROR, s
    # three spheres on a line, each overlapping the next only: 3 spheres - 2 lenses
    s = 0.03
    lens = math.pi * (4 * r + s) * (2 * r - s) ** 2 / 12
    line = np.array([[0.0, 0.0], [s, 0.0], [2 * s, 0.0]])
    assert sphere_union_volume_um3(line, d) == pytest.approx(3 * one - 2 * lens,
                                                             rel=UNION_VOLUME_RELATIVE_ERROR)
    spec = PlateletSpec(diameter_um=0.3, jitter=0.8, seed=3)
    fine = sphere_union_volume_um3(build_platelet(spec).uv, d, 16384)
    assert platelet_union_volume_um3(spec) == pytest.approx(fine, rel=1e-5)
    # the rotation does not change it; a small platelet is mostly rim: far above its hexagon
    assert platelet_union_volume_um3(replace(spec, rotation_deg=17.0)) == platelet_union_volume_um3(spec)
    assert 1.3 < platelet_union_volume_um3(spec) / nominal_volume_um3(spec) < 1.5
