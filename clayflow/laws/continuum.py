"""Continuum estimates that link sphere laws to platelet laws.

A sphere at distance D (um) from a uniform sheet of n spheres per um^2, with the pair law F(r)
(nN) and its energy E(r) = integral_r^cutoff F (fJ), feels the normal force
f(D) = 2 pi n D E(D) (nN): integrate F(r) D/r over the sheet with r dr = rho drho. Two sheets
then press with p(D) = 2 pi n^2 D E(D) (nN/um^2). The same integral weighted by
J0(q rho) is the sheet force's Fourier component at wave vector q: what a lattice of the
other layer couples to (``clayflow.geometry.order``).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from clayflow.laws.normal import SphereLaw


def continuum_pressure(law: SphereLaw, midplane_distance_um, density_per_um2: float):
    """Platelet pressure (nN/um^2) between two uniform sphere sheets, positive = repulsive.

    p(D) = 2 pi n^2 D E(D), D = mid-plane distance (um), n = spheres per um^2 on each face.
    """
    d = np.asarray(midplane_distance_um, float)
    return 2.0 * math.pi * density_per_um2 ** 2 * d * law.energy(d)


def sheet_force(law: SphereLaw, distance_um, density_per_um2: float):
    """Normal force (nN, + repulsive) on one sphere at distance D from a uniform sheet."""
    d = np.asarray(distance_um, float)
    return 2.0 * math.pi * density_per_um2 * d * law.energy(d)


def sheet_stiffness(law: SphereLaw, distance_um, density_per_um2: float):
    """-d/dD of :func:`sheet_force` (nN/um): 2 pi n (D F(D) - E(D)); the stiffness per sphere
    of a platelet pressed face-on into a sheet (the platelet's normal mode, per sphere mass)."""
    d = np.asarray(distance_um, float)
    return 2.0 * math.pi * density_per_um2 * (d * law.force(d) - law.energy(d))


def bessel_j0(x):
    """J0(x) by its integral (1/pi) int_0^pi cos(x sin t) dt (numpy has no Bessel functions)."""
    t = np.linspace(0.0, math.pi, 257)
    weights = np.full(t.size, t[1] - t[0])
    weights[[0, -1]] *= 0.5
    return np.cos(np.multiply.outer(np.asarray(x, float), np.sin(t))) @ weights / math.pi


def sheet_force_transform(law: SphereLaw, q_per_um: float, distances_um,
                          n_points: int = 1500) -> np.ndarray:
    """Fourier components (nN um^2) of the normal force on a sphere at each distance D from a
    sheet: 2 pi int_0 rho J0(q rho) F(r) D/r drho with r^2 = rho^2 + D^2 (zero beyond the
    cutoff). At q = 0 it is the sheet force per unit density, 2 pi D E(D)."""
    d = np.atleast_1d(np.asarray(distances_um, float))
    rho = np.linspace(0.0, law.cutoff_um, n_points)
    kernel = rho * bessel_j0(q_per_um * rho)  # the same for every D
    r = np.sqrt(rho[None, :] ** 2 + d[:, None] ** 2)
    integrand = kernel[None, :] * np.where(r < law.cutoff_um, law.force(r), 0.0) * d[:, None] / r
    return 2.0 * math.pi * np.trapezoid(integrand, rho, axis=1)


@functools.lru_cache(maxsize=32)
def registry_law_factor(law: SphereLaw, q_per_um: float, distances_um: tuple) -> float:
    """max_D |transform at q| / max_D |transform at 0|: how much of the platelet force a
    wave vector q of the layers' structure can modulate (0: none)."""
    at_q = np.abs(sheet_force_transform(law, q_per_um, distances_um)).max()
    at_0 = np.abs(sheet_force_transform(law, 0.0, distances_um)).max()
    return float(at_q / max(at_0, 1e-300))
