"""Calibrations: inverse problems on top of the protocols (sphere laws for platelet laws)."""

from clayflow.campaigns.calibrate.friction import FrictionCalibration, calibrate_friction
from clayflow.campaigns.calibrate.solvers import anchored_secant, broyden

__all__ = ["FrictionCalibration", "calibrate_friction", "anchored_secant", "broyden"]
