"""Analysis: raw outputs of runs -> curves and metrics per protocol (numpy, MDAnalysis).

``open_dump``, ``PlateletCurve``, ``analyse_assembly`` and ``AssemblyFabric`` import
MDAnalysis, so they load on first use.
"""

from .approach import CURVE_COLUMNS, ApproachAnalysis, analyse_approach
from .forces import read_forces_dat
from .metrics import METRICS, curve_metrics, outliers, spread_metrics
from .shear import ShearAnalysis, analyse_shear, fit_envelope, shear_metrics

__all__ = ["CURVE_COLUMNS", "METRICS", "ApproachAnalysis", "PlateletCurve", "ShearAnalysis",
           "analyse_approach", "analyse_shear", "curve_metrics", "fit_envelope", "open_dump",
           "outliers", "read_forces_dat", "shear_metrics", "spread_metrics"]


def __getattr__(name):
    if name in ("open_dump", "PlateletCurve", "platelet_curve"):
        from . import dump

        return getattr(dump, name)
    if name in ("analyse_assembly", "AssemblyFabric"):
        from . import assembly

        return getattr(assembly, name)
    raise AttributeError(f"module 'clayflow.analysis' has no attribute {name!r}")
