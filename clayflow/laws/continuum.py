"""Continuum estimates that link sphere laws to platelet laws (the first guess of calibration).

For two uniform sheets of n spheres per um^2 a sphere pair energy E(r) gives the platelet
pressure p(D) = 2 pi n^2 D E(D), D the mid-plane distance (um); a single sphere against a
sheet feels 2 pi n D E(D) (nN).
"""

from __future__ import annotations

import math

import numpy as np

from .normal import SphereLaw


def continuum_pressure(law: SphereLaw, midplane_distance_um, density_per_um2: float):
    """Continuum estimate of the platelet pressure (nN/um^2) between two uniform sphere sheets.

    p(D) = 2 pi n^2 D E(D), D = mid-plane distance (um), n = spheres per um^2 on each face.
    Positive = repulsive.
    """
    d = np.asarray(midplane_distance_um, float)
    return 2.0 * math.pi * density_per_um2 ** 2 * d * law.energy(d)
