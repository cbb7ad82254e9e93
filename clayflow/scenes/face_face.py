"""Face to face: two parallel platelets, the driven one facing the fixed one (paper Fig. 4a).

The fixed platelet lies in the plane x = 0, the driven one in x = thickness + h; it stays
parallel: free to translate in y, z and to twist about x. Its rotation about x is its own
``rotation_deg`` (lattice and outline turn together); ``offset_um`` shifts it along y.
"""

from __future__ import annotations

import math

import numpy as np

from clayflow.errors import ParameterError
from clayflow.geometry import Platelet, PlateletSpec, build_platelet
from clayflow.scenes.pair import PairScene


def in_plane(platelet: Platelet, x_um: float) -> np.ndarray:
    """Sphere centres (um) of a platelet lying in the plane x = x_um, (u, v) -> (y, z)."""
    xyz = np.empty((platelet.n_spheres, 3))
    xyz[:, 0] = x_um
    xyz[:, 1:] = platelet.uv
    return xyz


def check_same_thickness(big: PlateletSpec, small: PlateletSpec) -> None:
    """Both platelets of a pair scene must be equally thick (the separation assumes it)."""
    if not math.isclose(big.thickness_um, small.thickness_um):
        raise ParameterError("small thickness_um", small.thickness_um,
                             f"the fixed platelet's thickness ({big.thickness_um} um)")


def face_face(big: PlateletSpec, small: PlateletSpec, separation_um: float,
              offset_um: float = 0.0) -> PairScene:
    """The face-face scene at separation h (um)."""
    check_same_thickness(big, small)
    fixed, driven = build_platelet(big), build_platelet(small)
    small_xyz = in_plane(driven, big.thickness_um + separation_um)
    small_xyz[:, 1] += offset_um
    return PairScene(kind="face-face", big=fixed, small=driven, big_xyz=in_plane(fixed, 0.0),
                     small_xyz=small_xyz, separation_um=float(separation_um),
                     free_force=(True, True), free_torque=(True, False, False))
