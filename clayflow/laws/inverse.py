"""Continuum forward models and inverses between sphere laws and platelet laws.

The driven platelet is seen as groups of spheres (:class:`Group`) at heights z above the
interacting layer of the fixed platelet, which is continuous in the directions it extends in:

- ``sheet``: a sphere at distance D from a uniform sheet of n spheres per um^2 feels
  f(D) = n int F(r) D/r 2 pi rho drho = 2 pi n D E(D)   (face-face, edge-face);
- ``row``: a sphere at distance x from a straight row of lambda spheres per um, in the row's
  plane, feels f(x) = 2 lambda x int_x^rc F(r) / sqrt(r^2 - x^2) dr (an Abel transform of F:
  coplanar edge-edge, rows against rows);
- ``cross``: two straight rows crossing at an angle theta, distance D apart, with densities
  lambda1, lambda2: f(D) = lambda1 lambda2 2 pi D E(D) / sin(theta) (crossed edge-edge).

The platelet force is F(h) = sum over groups of count x kernel(h + t + z) for the group's law;
every kernel is linear in the sphere law F(r), so with F constant on each cell of a grid of r
the forward model is a matrix and the inverse (the sphere law that gives a target platelet
law, the other type pairs' laws known) a linear solve. Constant cells matter: with F linear
between grid points and trapezoid integrals, a force alternating from point to point is
almost invisible to every kernel, and the inverse fills it with noise. Each cell's weight in
every kernel has a closed form (no quadrature, whose errors the inverse would amplify), and
the platelet curve is sampled at the grid points, where each cell's force follows from the
energy difference across it. Lengths um, forces nN, energies fJ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from clayflow.errors import LawError
from clayflow.laws.normal import SphereLaw, TabulatedLaw

KERNELS = ("sheet", "row", "cross")


@dataclass(frozen=True)
class Group:
    """Driven spheres that see the fixed layer the same way.

    ``count``: spheres (sheet, row), or 1 for a crossing (cross); ``height_um``: added to
    D = h + thickness; ``pair``: which type pair's law acts; ``density``: n (per um^2) of the
    sheet, lambda (per um) of the fixed row, or lambda1 lambda2 / sin(theta) for a crossing.
    """

    count: float
    height_um: float
    pair: str
    kernel: str
    density: float


def kernel_weights(kernel: str, grid: np.ndarray, distance_um: float, density: float) -> np.ndarray:
    """Row vector w with kernel(D) = w @ F_cells (nN per unit count), see the module docstring.

    F is constant on each cell [grid[j], grid[j+1]) and zero from the last grid point on, so
    each cell's weight is exact: with s ds = r dr (sheet, cross) the sheet integral of a cell is
    2 pi n D (its length above D); with dy = r dr / y (row) it is
    2 lambda D [acosh(r_hi / D) - acosh(r_lo / D)].
    """
    if kernel not in KERNELS:
        raise LawError(f"unknown kernel {kernel!r} (one of {', '.join(KERNELS)})")
    d = float(distance_um)
    lo = np.maximum(grid[:-1], d)
    hi = np.maximum(grid[1:], d)
    if kernel == "row":
        return 2.0 * density * d * (np.arccosh(hi / d) - np.arccosh(lo / d))
    return 2.0 * math.pi * density * d * (hi - lo)


def cell_centres(grid: np.ndarray) -> np.ndarray:
    """Mid-points of the grid's cells (um): where a solved force is located."""
    return 0.5 * (grid[1:] + grid[:-1])


def forward_matrix(groups: list[Group], pair: str, grid: np.ndarray, h_um: np.ndarray,
                   thickness_um: float) -> np.ndarray:
    """M (len(h) x cells) with F_platelet(h) = M @ F_cells from the groups of ``pair``."""
    m = np.zeros((h_um.size, grid.size - 1))
    for g in groups:
        if g.pair != pair:
            continue
        for i, h in enumerate(h_um):
            m[i] += g.count * kernel_weights(g.kernel, grid, h + thickness_um + g.height_um, g.density)
    return m


def platelet_force(groups: list[Group], laws: dict[str, SphereLaw], h_um, thickness_um: float,
                   grid: np.ndarray) -> np.ndarray:
    """The continuum platelet force (nN) at separations h for the given pair laws."""
    h = np.atleast_1d(np.asarray(h_um, float))
    centres = cell_centres(grid)
    total = np.zeros(h.size)
    for pair in {g.pair for g in groups}:
        law = laws[pair]
        sampled = np.where(centres < law.cutoff_um, law.force(np.minimum(centres, law.cutoff_um)), 0.0)
        total += forward_matrix(groups, pair, grid, h, thickness_um) @ sampled
    return total


def invert(groups: list[Group], pair: str, target_nN, h_um, thickness_um: float,
           grid: np.ndarray, known: dict[str, SphereLaw] | None = None,
           smoothing: float = 1e-6) -> np.ndarray:
    """The sphere force of ``pair`` on the grid's cells (nN, at :func:`cell_centres`) whose
    continuum platelet force, added to that of the ``known`` pair laws, best matches
    ``target_nN`` at ``h_um``.

    Least squares with a small second-difference penalty (``smoothing`` x the matrix scale)
    against noise in measured residuals.
    """
    h = np.asarray(h_um, float)
    b = np.asarray(target_nN, float).copy()
    if known:
        b -= platelet_force([g for g in groups if g.pair in known], known, h, thickness_um, grid)
    m = forward_matrix(groups, pair, grid, h, thickness_um)
    scale = max(float(np.abs(m).max()), 1e-300)
    n = m.shape[1]
    d2 = np.zeros((max(n - 2, 0), n))
    for i in range(n - 2):
        d2[i, i:i + 3] = (1.0, -2.0, 1.0)
    m = m / scale
    normal = m.T @ m + smoothing ** 2 * (d2.T @ d2)  # the normal equations of the penalised fit
    return np.linalg.solve(normal, m.T @ (b / scale))


def tabulated(grid: np.ndarray, cell_force_nN: np.ndarray, source: str) -> TabulatedLaw:
    """A sphere law from forces on the grid's cells: points at the cell centres, the first
    cell's force at the grid's first point, and zero at its last point (the cutoff)."""
    cells = np.asarray(cell_force_nN, float)
    r = np.concatenate([[grid[0]], cell_centres(grid), [grid[-1]]])
    f = np.concatenate([[cells[0]], cells, [0.0]])
    return TabulatedLaw(r_um=tuple(float(x) for x in r), force_nN=tuple(float(x) for x in f),
                        source=source)
