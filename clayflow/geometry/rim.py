"""Rim designs: how densely the rim's spheres sit, and whether its corners are jittered.

An edge interaction is carried by the rim's spheres sampling the other platelet's spheres
(edge-face: its bumpy face; edge-edge: its rim). A law's steep features reach only about
sqrt(2 D delta) sideways (D the centre distance, delta the feature's width in r), less than
the spacing for the library's edge laws on the default scene, so each rim sphere sees one
sphere or none in that footprint and the force depends on where the rim falls
(``benchmarks/results/edge_repeatability.md``). Two remedies live here: corner spheres kept on
their sites (a Poisson-disk rim is jittered along the rim, and a corner, jittered along its
other side, leaves the facing row and touches first) and more spheres per lattice spacing
along the rim (a rim row k times denser). All lengths in um.
"""

from __future__ import annotations

import numpy as np


def at_corner(sites: np.ndarray, spacing_um: float) -> np.ndarray:
    """Mask of the sites (um, about the centre of an unrotated hexagon) on a vertex direction
    of the hexagon: their two largest projections on its edge normals tie (to 1e-9 l).

    >>> at_corner(np.array([[1.0, 0.0], [0.75, 0.433]]), 0.25)
    array([ True, False])
    """
    angles = np.deg2rad(30.0 + 60.0 * np.arange(6))
    normals = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    projections = np.sort(sites @ normals.T, axis=1)
    return np.isclose(projections[:, -1], projections[:, -2], rtol=0.0, atol=1e-9 * spacing_um)


def denser_rim(rim_sites: np.ndarray, per_spacing: int) -> np.ndarray:
    """The rim row's sites (um, about the centre) with ``per_spacing`` - 1 more points evenly
    between neighbours: a row k times denser on the same hexagon. Sites are joined in order
    of angle about the centre by straight segments (the hexagon's sides; across a corner that
    is no site, its chord).

    >>> hexagon = np.array([[np.cos(a), np.sin(a)] for a in np.arange(6) * np.pi / 3])
    >>> denser_rim(hexagon, 4).shape
    (24, 2)
    """
    ring = rim_sites[np.argsort(np.arctan2(rim_sites[:, 1], rim_sites[:, 0]))]
    fractions = np.arange(per_spacing) / per_spacing
    following = np.roll(ring, -1, axis=0)
    return (ring[:, None, :] + fractions[None, :, None] * (following - ring)[:, None, :]).reshape(-1, 2)
