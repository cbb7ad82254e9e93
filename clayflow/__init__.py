"""clayflow: clay platelets made of spheres, calibrated and run on LAMMPS.

Units are LAMMPS ``units micro`` throughout (um, pg, us; force nN; energy fJ).
"""

__version__ = "0.1.0"
