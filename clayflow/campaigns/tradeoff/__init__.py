"""Speed against accuracy: sweeps of method knobs, the Pareto front, stability and
repeatability maps (``clayflow tradeoff``, ``clayflow stability``)."""

from clayflow.campaigns.tradeoff.pareto import cheapest_within, pareto_front
from clayflow.campaigns.tradeoff.settings import KNOBS, Setting, apply_setting
from clayflow.campaigns.tradeoff.sweep import SweepPoint, run_sweep

__all__ = ["KNOBS", "Setting", "SweepPoint", "apply_setting", "cheapest_within", "pareto_front",
           "run_sweep"]
