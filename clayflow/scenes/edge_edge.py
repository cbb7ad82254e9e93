"""Edge to edge: two platelets with flat rims facing each other across the gap h.

Both platelets are built turned by -30 deg in their plane, so a flat edge faces +x (fixed) and
-x (driven); the fixed one lies in the plane z = 0 and h is the gap between the two rows of
rim lattice sites (minus the thickness). ``cross_deg`` turns the driven platelet about the
approach axis x: 0 is coplanar (it stays coplanar: free to slide along the rims, y, only),
90 is crossed (free to slide along both rims, y and z). ``offset_um`` shifts it along y.
The driven platelet's own ``rotation_deg`` must be 0.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from clayflow.errors import ParameterError
from clayflow.geometry import PlateletSpec, build_platelet
from clayflow.scenes.face_face import check_same_thickness
from clayflow.scenes.pair import PairScene

#: in-plane turn that brings a flat edge of the hexagon normal to +u (its edges' normals lie
#: at 30 + k 60 deg from the first vertex)
FLAT_EDGE_TURN_DEG = -30.0


def edge_edge(big: PlateletSpec, small: PlateletSpec, separation_um: float,
              cross_deg: float = 0.0, offset_um: float = 0.0) -> PairScene:
    """The edge-edge scene at separation h (um); coplanar at cross_deg = 0, crossed at 90."""
    check_same_thickness(big, small)
    for name, spec in (("big", big), ("small", small)):
        if spec.rotation_deg != 0.0:
            raise ParameterError(f"{name}.rotation_deg", spec.rotation_deg,
                                 "0 in edge scenes (the scene sets which edges face each other)")
    fixed = build_platelet(replace(big, rotation_deg=FLAT_EDGE_TURN_DEG))
    driven = build_platelet(replace(small, rotation_deg=FLAT_EDGE_TURN_DEG))
    big_xyz = np.column_stack([fixed.uv, np.zeros(fixed.n_spheres)])
    u_rim_fixed = float(fixed.site_uv[:, 0].max())
    u_rim_driven = float(driven.site_uv[:, 0].min())
    theta = math.radians(cross_deg)
    u, v = driven.uv[:, 0], driven.uv[:, 1]
    small_xyz = np.column_stack([
        u_rim_fixed + big.thickness_um + separation_um + (u - u_rim_driven),
        offset_um + v * math.cos(theta),
        v * math.sin(theta)])
    coplanar = math.isclose(math.sin(theta), 0.0, abs_tol=1e-12)
    return PairScene(kind="edge-edge", big=fixed, small=driven, big_xyz=big_xyz,
                     small_xyz=small_xyz, separation_um=float(separation_um),
                     free_force=(True, not coplanar), free_torque=(False, False, False))
