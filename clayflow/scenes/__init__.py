"""Scenes: platelets placed in a box, written as LAMMPS data files."""

from .datafile import DATA_ATOM_STYLE, MDANALYSIS_ATOM_STYLE, write_atoms, write_single_platelet
from .face_face import BIG, SMALL, FaceFaceScene

__all__ = ["BIG", "DATA_ATOM_STYLE", "FaceFaceScene", "MDANALYSIS_ATOM_STYLE", "SMALL",
           "write_atoms", "write_single_platelet"]
