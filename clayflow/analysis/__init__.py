"""Analysis: a run folder's raw outputs -> a results object per protocol (numpy, MDAnalysis).

Every analysis follows MDAnalysis's habit: ``Analysis(run_dir).run()`` returns itself, results
as attributes; none draws, reports or writes a file (that is :mod:`clayflow.present`).
"""

from clayflow.analysis.approach import CURVE_COLUMNS, ApproachAnalysis
from clayflow.analysis.forces import read_forces_dat
from clayflow.analysis.shear import ShearAnalysis, fit_envelope, shear_metrics

__all__ = ["CURVE_COLUMNS", "ApproachAnalysis", "ShearAnalysis", "fit_envelope",
           "read_forces_dat", "shear_metrics"]
