"""The solid volume of a platelet: the union of its spheres (um^3), beside the nominal hexagon.

Every sphere of a platelet has the diameter d = thickness and its centre in the platelet plane,
so at a point p of the plane the union spans |z| <= sqrt(r^2 - s(p)^2), r = d/2 and s(p) the
distance to the nearest centre. Split the plane into the Voronoi cells of the centres: in
polar coordinates about centre i the cell reaches rho_i(theta), the nearest bisector with a
neighbour closer than 2r (or r, where none cuts), and

    V = sum_i  integral dtheta  (2/3) (r^3 - (r^2 - min(rho_i, r)^2)^(3/2)),

the radial integral done exactly. Only the angle is integrated numerically (midpoint rule,
:data:`UNION_ANGLES` angles): one sphere is exact, two overlapping spheres at least d / 8 apart
are within :data:`UNION_VOLUME_RELATIVE_ERROR` of the analytic lens formula, and whole
platelets within 2e-6 of the same rule with 64 times the angles (tests/test_geometry.py). The volume of
a platelet is cached per platelet shape (its spec without the in-plane rotation, which does
not change it).

The nominal volume, hexagon area x thickness, is the one the platelet mass uses (DESIGN.md:
overlapping spheres do not inflate the mass); the union is larger for small platelets, whose
rim of spheres standing out of the hexagon is a larger part of them: 2.16x (D = 0.15 um),
1.75 (0.2), 1.39 (0.3), 1.23 (0.4), 0.98 (1.0 um). Lengths um, volumes um^3.

>>> round(sphere_union_volume_um3(np.zeros((1, 2)), 0.04) / (math.pi / 6 * 0.04 ** 3), 12)
1.0
"""

from __future__ import annotations

import functools
import math
from dataclasses import replace

import numpy as np
from scipy.spatial import cKDTree

from clayflow.geometry.platelet import PlateletSpec, build_platelet

#: angles of the midpoint rule about each sphere centre
UNION_ANGLES = 256
#: the largest relative error measured with that rule for two spheres at least d / 8 apart (the
#: closest two spheres of a jitter-0.8 platelet of spacing 0.025 um are 0.0052 um = d / 7.6 apart);
#: 7e-4 at d / 40
UNION_VOLUME_RELATIVE_ERROR = 1e-4


def sphere_union_volume_um3(uv: np.ndarray, diameter_um: float, n_angles: int = UNION_ANGLES) -> float:
    """Volume (um^3) of the union of spheres of one diameter (um) whose centres lie in a
    plane at in-plane coordinates ``uv`` (n x 2, um): see the module docstring."""
    uv = np.asarray(uv, float).reshape(-1, 2)
    r = 0.5 * diameter_um
    theta = (np.arange(n_angles) + 0.5) * (2.0 * math.pi / n_angles)
    direction = np.stack([np.cos(theta), np.sin(theta)])  # 2 x M
    reach = np.full((uv.shape[0], n_angles), r)  # rho_i(theta), capped at r
    pairs = cKDTree(uv).query_pairs(2.0 * r, output_type="ndarray")
    if pairs.size:
        i = np.concatenate([pairs[:, 0], pairs[:, 1]])
        j = np.concatenate([pairs[:, 1], pairs[:, 0]])
        order = np.argsort(i, kind="stable")
        i, j = i[order], j[order]
        sep = uv[j] - uv[i]
        along = direction.T @ sep.T  # M x pairs: how far along theta each neighbour lies
        half = 0.5 * (sep ** 2).sum(axis=1)
        bisector = np.full(along.shape, r)  # where the bisector lies beyond r, r does
        np.divide(half, along, out=bisector, where=along * r > half)
        starts = np.flatnonzero(np.r_[True, np.diff(i) != 0])
        nearest = np.minimum.reduceat(bisector, starts, axis=1)  # M x spheres with neighbours
        reach[i[starts]] = np.minimum(nearest.T, r)
    radial = (2.0 / 3.0) * (r ** 3 - (r * r - reach ** 2) ** 1.5)
    return float(radial.sum() * (2.0 * math.pi / n_angles))


@functools.lru_cache(maxsize=4096)
def _union_of_shape(spec: PlateletSpec) -> float:
    return sphere_union_volume_um3(build_platelet(spec).uv, spec.thickness_um)


def platelet_union_volume_um3(spec: PlateletSpec) -> float:
    """The union volume of a platelet's spheres (um^3), cached per shape."""
    return _union_of_shape(replace(spec, rotation_deg=0.0))


def nominal_volume_um3(spec: PlateletSpec) -> float:
    """The nominal platelet volume: hexagon area x thickness (um^3)."""
    return spec.area_um2 * spec.thickness_um
