"""Shear runs to tangential curves, strengths and the strength envelope (numpy only).

Per load, from LAMMPS's own ``forces.dat`` (the force on the fixed platelet, which no load
touches): tangential resistance against shear displacement during the shear phase; the
strength is its maximum. The envelope is a least-squares line through (load, strength): its
slope is the inter-platelet friction coefficient mu_p, its intercept the strength at zero load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import AnalysisError
from ..report import figure_links, write_report
from ..runfolder import RunFolder, load_tag, write_csv, write_json
from .forces import read_forces_dat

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


@dataclass
class ShearAnalysis:
    """Curves per load, strengths, the envelope fit."""

    run_dir: Path
    curves: dict = field(default_factory=dict)  # load -> dict of arrays
    per_load: dict = field(default_factory=dict)  # load -> metrics
    envelope: dict = field(default_factory=dict)  # fit of the peak strengths (the paper's)
    envelope_steady: dict = field(default_factory=dict)  # fit of the steady sliding forces
    figures: list = field(default_factory=list)

    def summary(self) -> dict:
        return {"per_load": {f"{k:g}": v for k, v in self.per_load.items()},
                "envelope": self.envelope, "envelope_steady": self.envelope_steady,
                "not_mobilised_loads": [k for k, v in self.per_load.items() if not v["mobilised"]],
                "figures": [str(Path(p).relative_to(self.run_dir)) for p in self.figures]}


def analyse_shear(run_dir, figures: bool = True) -> ShearAnalysis:
    """Recompute curves.csv, summary.json, figures and report.md of a shear run from raw/."""
    folder = RunFolder(run_dir)
    inputs = folder.statepoint["inputs"]
    result = ShearAnalysis(run_dir=folder.path)
    rows = []
    for load in inputs["loads_nN"]:
        path = folder.raw / load_tag(float(load)) / "forces.dat"
        if not path.exists():
            continue
        data = shear_phase(read_forces_dat(path), int(inputs["timing"]["settle_steps"]))
        result.curves[float(load)] = data
        metrics = shear_metrics(data["shear_displacement_um"], data["tangential_force_nN"],
                                steady_from_um=float(inputs["big"]["spacing_um"]))
        metrics["mean_separation_um"] = float(data["separation_um"].mean())
        metrics["mean_normal_force_nN"] = float(data["normal_force_nN"].mean())
        result.per_load[float(load)] = metrics
        rows += [{"load_nN": float(load), **{c: float(data[c][i]) if c != "step" else int(data[c][i])
                                           for c in SHEAR_COLUMNS[1:]}}
                 for i in range(len(data["step"]))]
    if not result.per_load:
        raise AnalysisError(f"{folder.path} has no shear outputs to analyse (raw/ is empty)")
    if len(result.per_load) >= 2:
        loads = sorted(result.per_load)
        result.envelope = fit_envelope(loads, [result.per_load[x]["strength_nN"] for x in loads])
        result.envelope_steady = fit_envelope(
            loads, [result.per_load[x]["steady_tangential_nN"] for x in loads])
    write_csv(folder.path / "curves.csv", SHEAR_COLUMNS, rows)
    if figures:
        from ..plots import envelope_figure, shear_curves_figure

        result.figures = [shear_curves_figure(result.curves, folder.figures / "shear_curves.png"),
                          envelope_figure({folder.path.name: result}, folder.figures / "envelope.png")]
    write_json(folder.path / "summary.json", result.summary())
    write_report(folder.path / "report.md",
                 shear_report_lines(folder.path, inputs, {folder.path.name: result}))
    return result


def shear_report_lines(folder: Path, inputs: dict, analyses: dict, figures=None,
                       extra: str = "") -> list[str]:
    """The shear report: envelope table, per-load strengths, figures."""
    folder = Path(folder)
    lines = ["# clayflow shear report", "",
             f"Shear direction {inputs.get('direction_deg', 0):g} deg; loads "
             f"{', '.join(f'{x:g}' for x in inputs.get('loads_nN', []))} nN "
             "(positive pushes the platelets together)."
             + (f" Tangential backend: {inputs['backend']['backend']} "
                f"({inputs['backend']['reason']})." if "backend" in inputs else ""), "",
             "Envelope of the peak tangential force per load (the paper's strength); the "
             "steady column fits the mean sliding force beyond the first lattice spacing instead.", "",
             "| case | mu_p | +- | strength at zero load (nN) | +- | R^2 | mu_p (steady) | "
             "not mobilised |", "|---|---|---|---|---|---|---|---|"]
    for name, a in analyses.items():
        e = a.envelope
        bad = [f"{k:g}" for k, v in a.per_load.items() if not v["mobilised"]]
        if e:
            lines.append(f"| {name} | {e['mu_p']:.4f} | {e['mu_p_std_error']:.4f} | "
                         f"{e['intercept_nN']:.4g} | {e['intercept_std_error_nN']:.3g} | "
                         f"{e['r_squared']:.3f} | {a.envelope_steady.get('mu_p', math.nan):.4f} | "
                         f"{', '.join(bad) if bad else 'none'} |")
    lines += ["", "| case | load (nN) | strength (nN) | steady (nN) | mean h (um) | mobilised |",
              "|---|---|---|---|---|---|"]
    for name, a in analyses.items():
        for load, m in sorted(a.per_load.items()):
            lines.append(f"| {name} | {load:g} | {m['strength_nN']:.4g} | "
                         f"{m['steady_tangential_nN']:.4g} | {m['mean_separation_um']:.5f} | "
                         f"{'yes' if m['mobilised'] else 'NO: longer travel or stiffer k_t'} |")
    if extra:
        lines += ["", extra]
    figures = figures or [p for a in analyses.values() for p in a.figures]
    return lines + [""] + figure_links(folder, figures)
