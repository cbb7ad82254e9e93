"""Platelets made of spheres: outline, sphere arrangement, edge/face typing, rotation."""

from clayflow.geometry.platelet import (EDGE_TYPE, FACE_TYPE, KAOLINITE_DENSITY_PG_PER_UM3, PAPER_SPHERE_COUNTS,
                       Platelet, PlateletSpec, build_platelet, count_report,
                       hexagon_distance_inside)
from clayflow.geometry.arrangements import lattice_sites

__all__ = ["EDGE_TYPE", "FACE_TYPE", "KAOLINITE_DENSITY_PG_PER_UM3", "PAPER_SPHERE_COUNTS",
           "Platelet", "PlateletSpec", "build_platelet", "count_report", "hexagon_distance_inside",
           "lattice_sites"]
