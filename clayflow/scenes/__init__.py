"""Scenes: platelets placed in a box, written as LAMMPS data files."""

from dataclasses import replace

from clayflow.errors import ParameterError
from clayflow.scenes.datafile import DATA_ATOM_STYLE, MDANALYSIS_ATOM_STYLE, write_atoms, write_single_platelet
from clayflow.scenes.edge_edge import edge_edge
from clayflow.scenes.edge_face import edge_face
from clayflow.scenes.face_face import face_face
from clayflow.scenes.pair import ANCHOR_ID, BIG, SMALL, PairScene

INTERACTIONS = ("face-face", "edge-face", "edge-edge")


def pair_scene(interaction: str, big, small, separation_um: float, rotation_deg: float = 0.0,
               offset_um: float = 0.0) -> PairScene:
    """The pair scene of an interaction, the driven platelet turned by ``rotation_deg`` about
    the approach axis (face-face: added to its own rotation; edge-edge: the cross angle) and
    shifted by ``offset_um``."""
    if interaction == "face-face":
        turned = replace(small, rotation_deg=small.rotation_deg + rotation_deg)
        return face_face(big, turned, separation_um, offset_um)
    if interaction == "edge-face":
        return edge_face(big, small, separation_um, rotation_deg, offset_um)
    if interaction == "edge-edge":
        return edge_edge(big, small, separation_um, rotation_deg, offset_um)
    raise ParameterError("interaction", interaction, "one of " + ", ".join(INTERACTIONS))


__all__ = ["ANCHOR_ID", "BIG", "DATA_ATOM_STYLE", "INTERACTIONS", "MDANALYSIS_ATOM_STYLE",
           "PairScene", "SMALL", "edge_edge", "edge_face", "face_face", "pair_scene",
           "write_atoms", "write_single_platelet"]


def interaction_area_um2(interaction: str, small) -> float:
    """Area (um^2) that turns a platelet pressure into a force: the small platelet's face
    (face-face) or its edge strip, edge length x thickness (edge-face, edge-edge)."""
    if interaction == "face-face":
        return small.area_um2
    return (small.diameter_um / 2.0) * small.thickness_um
