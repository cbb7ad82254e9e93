"""Speed against accuracy: sweeps of method knobs, the Pareto front, stability and
repeatability maps (``clayflow tradeoff``, ``clayflow stability``)."""

from .pareto import cheapest_within, pareto_front
from .settings import KNOBS, Setting, apply_setting
from .sweep import SweepPoint, run_sweep

__all__ = ["KNOBS", "Setting", "SweepPoint", "apply_setting", "cheapest_within", "pareto_front",
           "run_sweep"]
