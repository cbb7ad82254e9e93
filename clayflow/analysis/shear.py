"""Shear runs to tangential curves, strengths and the strength envelope (numpy only).

Per load, from LAMMPS's own ``forces.dat`` (the force on the fixed platelet, which no load
touches): tangential resistance against shear displacement during the shear phase; the
strength is its maximum. The envelope is a least-squares line through (load, strength): its
slope is the inter-platelet friction coefficient mu_p, its intercept the strength at zero load.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from clayflow.errors import AnalysisError
from clayflow.scenes.datafile import read_data_state
from clayflow.store.runfolder import RunFolder, load_tag
from clayflow.analysis.forces import read_forces_dat

SHEAR_COLUMNS = ["load_nN", "step", "shear_displacement_um", "tangential_force_nN",
                 "separation_um", "normal_force_nN"]


def shear_phase(data: dict, settle_steps: int) -> dict:
    """The samples of the shear phase, displacement measured from where shearing began."""
    keep = data["step"] >= settle_steps
    if keep.sum() < 3:
        raise AnalysisError("the run stopped before the shear phase produced 3 samples")
    out = {k: v[keep] for k, v in data.items()}
    out["shear_displacement_um"] = out["shear_displacement_um"] - out["shear_displacement_um"][0]
    return out


def shear_metrics(displacement_um, tangential_nN, steady_from_um: float = 0.0) -> dict:
    """Strength and mobilisation of one shear curve (lengths um, forces nN).

    strength: max tangential force; steady: mean force beyond ``steady_from_um`` of travel
    (the study passes one lattice spacing: with a travel that is a multiple of the spacing the
    mean then spans whole periods of the lattice corrugation). Not mobilised: the maximum lies
    in the last 10 % of the travel and the force still rose there by more than 2 % of the
    strength (travel too short or tangential stiffness too low to reach the peak).
    """
    s = np.asarray(displacement_um, float)
    f = np.asarray(tangential_nN, float)
    i_peak = int(np.argmax(f))
    travel = s[-1] - s[0]
    tail = s >= s[0] + 0.9 * travel
    rise = f[tail][-1] - f[tail][0] if tail.sum() > 1 else 0.0
    strength = float(f[i_peak])
    mobilised = not (s[i_peak] >= s[0] + 0.9 * travel and rise > 0.02 * abs(strength))
    beyond = s >= s[0] + min(steady_from_um, 0.5 * travel)
    steady = float(f[beyond].mean())
    return {"strength_nN": strength, "displacement_at_peak_um": float(s[i_peak] - s[0]),
            "steady_tangential_nN": steady, "mobilised": bool(mobilised)}


def fit_envelope(loads_nN, strengths_nN) -> dict:
    """Least-squares strength = intercept + mu_p * load, with standard errors (n >= 3)."""
    x = np.asarray(loads_nN, float)
    y = np.asarray(strengths_nN, float)
    if x.size < 2 or np.ptp(x) == 0:
        raise AnalysisError("an envelope needs at least two different loads")
    a = np.vstack([np.ones_like(x), x]).T
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    residual = y - a @ coef
    dof = x.size - 2
    if dof > 0:
        sigma2 = float(residual @ residual) / dof
        cov = sigma2 * np.linalg.inv(a.T @ a)
        se = np.sqrt(np.diag(cov))
    else:
        se = np.array([math.nan, math.nan])
    total = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - float(residual @ residual) / total if total > 0 else math.nan
    return {"mu_p": float(coef[1]), "mu_p_std_error": float(se[1]),
            "intercept_nN": float(coef[0]), "intercept_std_error_nN": float(se[0]),
            "r_squared": r2, "n_loads": int(x.size)}


class ShearAnalysis:
    """Curves per load, strengths, the envelope fit of a shear run, from its raw outputs.

    ``ShearAnalysis(run_dir).run()`` returns itself with ``curves`` (load -> arrays),
    ``rows`` (curves.csv), ``per_load`` metrics, ``envelope`` (the paper's: peak strengths)
    and ``envelope_steady`` (mean sliding forces). It writes nothing.
    """

    columns = SHEAR_COLUMNS

    def __init__(self, run_dir):
        self.run_dir = Path(run_dir)
        self.inputs: dict = {}
        self.resolved: dict = {}
        self.curves: dict = {}
        self.rows: list = []
        self.per_load: dict = {}
        self.envelope: dict = {}
        self.envelope_steady: dict = {}
        self.scene: dict | None = None  # the scene's data file (read_data_state)

    def summary(self) -> dict:
        return {"per_load": {f"{k:g}": v for k, v in self.per_load.items()},
                "envelope": self.envelope, "envelope_steady": self.envelope_steady,
                "not_mobilised_loads": [k for k, v in self.per_load.items() if not v["mobilised"]]}

    def run(self) -> "ShearAnalysis":
        folder = RunFolder(self.run_dir)
        statepoint = folder.statepoint
        self.inputs = inputs = statepoint["inputs"]
        self.resolved = statepoint.get("resolved", {})
        for load in inputs["loads_nN"]:
            path = folder.raw / load_tag(float(load)) / "forces.dat"
            if not path.exists():
                continue
            data = shear_phase(read_forces_dat(path), int(inputs["timing"]["settle_steps"]))
            self.curves[float(load)] = data
            metrics = shear_metrics(data["shear_displacement_um"], data["tangential_force_nN"],
                                    steady_from_um=float(inputs["big"]["spacing_um"]))
            metrics["mean_separation_um"] = float(data["separation_um"].mean())
            metrics["mean_normal_force_nN"] = float(data["normal_force_nN"].mean())
            self.per_load[float(load)] = metrics
            self.rows += [{"load_nN": float(load),
                           **{c: float(data[c][i]) if c != "step" else int(data[c][i])
                              for c in SHEAR_COLUMNS[1:]}} for i in range(len(data["step"]))]
        if not self.per_load:
            raise AnalysisError(f"{folder.path} has no shear outputs to analyse (raw/ is empty)")
        data_file = folder.deck / "data" / "shear.data"
        self.scene = read_data_state(data_file) if data_file.is_file() else None
        if len(self.per_load) >= 2:
            loads = sorted(self.per_load)
            self.envelope = fit_envelope(loads, [self.per_load[x]["strength_nN"] for x in loads])
            self.envelope_steady = fit_envelope(
                loads, [self.per_load[x]["steady_tangential_nN"] for x in loads])
        return self
