"""Edge to face: the driven platelet stands perpendicular to the fixed one, its rim approaching.

The fixed platelet lies in the plane x = 0. The driven one lies in a plane containing x, with
one flat edge of its hexagon facing the fixed face; h is the gap between that face and the
row of rim lattice sites (h = x_rim - thickness). It stays perpendicular: free to translate in
y and z, not to turn. ``rotation_deg`` turns it about x (the rim direction in the yz plane: a
case parameter, so every case keeps its orientation), ``offset_um`` shifts it across its rim
direction. A free turn about x would not keep it perpendicular exactly: jitter makes its
in-plane inertia slightly anisotropic, x is then no principal axis, and a torque about x alone
tilts it (measured 1e-5 rad in 2000 steps). The driven platelet's own ``rotation_deg`` must be
0: the scene sets which edge faces the other platelet.
"""

from __future__ import annotations

import math

import numpy as np

from clayflow.errors import ParameterError
from clayflow.geometry import PlateletSpec, build_platelet
from clayflow.scenes.face_face import check_same_thickness, in_plane
from clayflow.scenes.pair import PairScene


def edge_face(big: PlateletSpec, small: PlateletSpec, separation_um: float,
              rotation_deg: float = 0.0, offset_um: float = 0.0) -> PairScene:
    """The edge-face scene at separation h (um), rim direction turned by rotation_deg about x."""
    check_same_thickness(big, small)
    if small.rotation_deg != 0.0:
        raise ParameterError("small.rotation_deg", small.rotation_deg,
                             "0 in edge scenes (the scene decides which edge faces the other "
                             "platelet; turn it about the approach axis with the rotations)")
    fixed, driven = build_platelet(big), build_platelet(small)
    v_rim = float(driven.site_uv[:, 1].min())  # the flat bottom edge's row of sites
    u, v = driven.uv[:, 0], driven.uv[:, 1]
    phi = math.radians(rotation_deg)
    small_xyz = np.column_stack([
        big.thickness_um + separation_um + (v - v_rim),
        u * math.cos(phi) - offset_um * math.sin(phi),
        u * math.sin(phi) + offset_um * math.cos(phi)])
    return PairScene(kind="edge-face", big=fixed, small=driven, big_xyz=in_plane(fixed, 0.0),
                     small_xyz=small_xyz, separation_um=float(separation_um),
                     free_force=(True, True), free_torque=(False, False, False))
