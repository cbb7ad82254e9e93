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


@pytest.mark.parametrize("field,value", [("diameter_um", -1.0), ("diameter_um", 0.0),
                                         ("thickness_um", 0.0), ("spacing_um", -0.01),
                                         ("jitter", 1.5), ("jitter", -0.1),
                                         ("spacing_um", 3.0), ("seed", -1)])
def test_bad_geometry_names_the_parameter(field, value):
    with pytest.raises(ParameterError, match=field):
        PlateletSpec(**{field: value})
