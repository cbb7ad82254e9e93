"""Residual lattice order of sphere layers, and how strongly two layers can lock into registry.

The force between two sphere layers is a sum over their reciprocal lattices: besides the mean
(continuum) term, every wave vector G that both layers share adds a part that depends on their
relative in-plane position. With the structure factor S(q) = mean_k exp(i q . r_k) of each
layer, the strength of that registry coupling at the first reciprocal shell of the fixed
platelet's lattice is |S_big(G) S_small(G)|: 1 for aligned regular lattices, about A^2 with
A = sinc(G_u j l / 2) sinc(G_v j l / 2) for uniform jitter j, about 1/N (N spheres) for an
arrangement with no lattice. Lengths um, wave vectors 1/um.
"""

from __future__ import annotations

import math

import numpy as np



def first_shell(spacing_um: float, rotation_deg: float = 0.0) -> np.ndarray:
    """The six shortest reciprocal vectors (1/um) of clayflow's hexagonal lattice.

    The lattice has basis a1 = (l, 0), a2 = (l/2, l sqrt(3)/2), turned by rotation_deg;
    |G| = 4 pi / (sqrt(3) l).

    >>> g = first_shell(0.025)
    >>> round(float(np.linalg.norm(g[0])), 3), len(g)
    (290.208, 6)
    """
    b1 = 2.0 * math.pi / spacing_um * np.array([1.0, -1.0 / math.sqrt(3.0)])
    b2 = 2.0 * math.pi / spacing_um * np.array([0.0, 2.0 / math.sqrt(3.0)])
    shell = np.array([b1, b2, b1 + b2, -b1, -b2, -b1 - b2])
    t = math.radians(rotation_deg)
    turn = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    return shell @ turn.T


def structure_factor(uv_um: np.ndarray, q: np.ndarray) -> np.ndarray:
    """S(q) = mean over spheres of exp(i q . r) for each wave vector q (rows of ``q``)."""
    return np.exp(1j * (uv_um @ np.atleast_2d(q).T)).mean(axis=0)


def registry_coupling(big_uv_um: np.ndarray, small_uv_um: np.ndarray, spacing_um: float,
                      rotation_deg: float = 0.0) -> float:
    """max over the fixed layer's first shell of |S_big(G) S_small(G)| (both in one frame)."""
    g = first_shell(spacing_um, rotation_deg)
    return float(np.abs(structure_factor(big_uv_um, g) * structure_factor(small_uv_um, g)).max())
