"""Calibrations: inverse problems on top of the protocols (sphere laws for platelet laws)."""

from .friction import FrictionCalibration, calibrate_friction
from .solvers import broyden, illinois

__all__ = ["FrictionCalibration", "calibrate_friction", "broyden", "illinois"]
