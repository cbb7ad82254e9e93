"""Oedometer stages: the per-stage table, e against log10 sigma_v, Cc, Cs, K0 (a results object).

Reads what :class:`~clayflow.analysis.assembly.AssemblyAnalysis` reads, and ``raw/stages.dat``
(one line per stage, written by LAMMPS after the stage's run: stage, target kPa, the stage's
lid rate cap 1/us, first and last step, equilibrium 1 or 0). A stage's state is the record row of its last step (the deck
records a row at every equilibrium check, and a stage ends on a check step):

- void ratio e = sample volume / solid volume - 1 (the union of the platelets' spheres, the
  one solid volume of every stage; the sample from the fixed floor to the lid);
- sigma_v (``sigma_v_kPa``, what Cc and Cs use): the lid stress (the applied stress) of a
  walled oedometer, the floor stress beside it; the virial P_zz of a periodic one (no lid, no
  floor: those columns empty);
- sigma_h: the side walls' stress (``walls`` boxes) and the virial's (P_xx + P_yy) / 2;
  K0 = sigma_h / sigma_v from the walls (over the lid stress) and from the virial (over the
  virial's P_zz: one source for both components; a periodic oedometer's only K0);
- quasi-static measures: the stage's inertial number I = peak |lid rate| d sqrt(rho_s /
  target) (d the mean platelet diameter, rho_s the platelet mass over the union solid volume;
  the peak over the stage's rows, so the loading, not the rest it ends in), the same with the
  density the run integrated, density_scale x rho_s (``inertial_number_scaled``, sqrt(S) x
  I: the one that governs the dynamics of a density-scaled run), and kinetic energy / (target
  x solid volume) over its last ``checks`` rows (LAMMPS's energy, of the scaled masses);
- fabric: the stage's end state (``raw/stage<k>.lammpstrj``, written by LAMMPS after the
  stage's run): coordination, S_z, FF/EF/EE fractions, stacks (mean size, stacked fraction).

Branches: a stage is ``loading`` above every earlier target (virgin compression),
``unloading`` below the stage before it, ``reloading`` otherwise. Cc = -de/dlog10 sigma_v, a
least-squares line through the loading stages at the highest stresses (the last three, or two
when there are only two); Cs the same through the first unloading branch (its peak, the
loading stage before it, included). Stresses kPa, lengths um.
"""

from __future__ import annotations

import numpy as np

from clayflow.analysis.assembly import AssemblyAnalysis, dump_fabric, measured
from clayflow.errors import AnalysisError

#: loading stages at the highest stresses that the compression index is fitted through
CC_STAGES = 3
STAGE_COLUMNS = ["stage", "branch", "target_kPa", "max_rate_per_us", "first_step", "last_step",
                 "steps", "equilibrium", "void_ratio", "solids_fraction", "sigma_v_kPa",
                 "lid_stress_kPa",
                 "floor_stress_kPa", "lid_error", "virial_pzz_kPa", "side_walls_kPa",
                 "side_virial_kPa", "K0_walls", "K0_virial", "OCR", "peak_rate_per_us",
                 "inertial_number", "inertial_number_scaled", "kinetic_ratio", "fabric_step", "coordination", "S_z",
                 "fraction_FF", "fraction_EF", "fraction_EE", "stack_mean_size",
                 "stacked_fraction"]


def read_stages(path) -> list[dict]:
    """``raw/stages.dat``: stage, target_kPa, max_rate_per_us, first_step, last_step,
    equilibrium per line."""
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise AnalysisError(f"no stage list: {path} ({exc.strerror})") from None
    out = []
    for line in lines:
        if line.startswith("#") or not line.strip():
            continue
        fields = line.split()
        if len(fields) == 5:  # written before the stages had caps of their own
            fields.insert(2, "nan")
        if len(fields) != 6:
            raise AnalysisError(f"{path}: a stage line is not stage, target, cap, first and "
                                f"last step, equilibrium: {line!r}")
        k, target, cap, first, last, ok = fields
        out.append({"stage": int(k), "target_kPa": float(target), "max_rate_per_us": float(cap),
                    "first_step": int(float(first)),
                    "last_step": int(float(last)), "equilibrium": bool(int(float(ok)))})
    return out


def branches(targets) -> list[str]:
    """loading / unloading / reloading of each target in order (module docstring)."""
    out, peak = [], -np.inf
    for k, s in enumerate(targets):
        if s > peak:
            out.append("loading")
        elif k and s < targets[k - 1]:
            out.append("unloading")
        else:
            out.append("reloading")
        peak = max(peak, s)
    return out


def fit_index(stages: list[dict]) -> dict | None:
    """-de/dlog10(sigma_v) through ``stages`` (None below 2 points, with a sigma_v that is
    not positive, or over a stress span of less than 0.1 decade), with its points and whether
    all were in equilibrium."""
    sigma = np.array([s["sigma_v_kPa"] for s in stages], float)
    if len(stages) < 2 or not np.all(np.isfinite(sigma) & (sigma > 0)):
        return None
    x = np.log10(sigma)
    if np.ptp(x) < 0.1:
        return None
    slope, intercept = np.polyfit(x, [s["void_ratio"] for s in stages], 1)
    return {"index": float(-slope), "intercept": float(intercept),
            "stages": [s["stage"] for s in stages],
            "all_in_equilibrium": all(s["equilibrium"] for s in stages)}


def unloading_exponent(stages: list[dict]) -> dict | None:
    """K0 on the first unloading branch against OCR: the least-squares slope of log K0 against
    log OCR through the branch's peak (the loading stage before it, OCR 1) and its unloading
    stages, K0 = K0_NC OCR^m (Mayne and Kulhawy 1982: m = sin(phi')). From the side walls
    where the stages have them, else from the virial; None without an unloading branch of 2+
    points with positive K0."""
    first = next((k for k, s in enumerate(stages) if s["branch"] == "unloading"), None)
    if first is None:
        return None
    branch = [stages[first - 1]]
    for s in stages[first:]:
        if s["branch"] != "unloading":
            break
        branch.append(s)
    source = "walls" if all(s["K0_walls"] is not None for s in branch) else "virial"
    k0 = np.array([s[f"K0_{source}"] for s in branch], float)
    ocr = np.array([s["OCR"] for s in branch], float)
    if len(branch) < 2 or not np.all(np.isfinite(k0) & (k0 > 0)) or np.ptp(np.log(ocr)) <= 0:
        return None
    slope, intercept = np.polyfit(np.log(ocr), np.log(k0), 1)
    return {"exponent": float(slope), "K0_NC_fit": float(np.exp(intercept)), "source": source,
            "stages": [s["stage"] for s in branch],
            "all_in_equilibrium": all(s["equilibrium"] for s in branch)}


def _ratio(a, b):
    return float(a / b) if b else None


class OedometerAnalysis(AssemblyAnalysis):
    """An oedometer run folder: everything :class:`AssemblyAnalysis` gives, and ``stages``
    (one dict per stage, :data:`STAGE_COLUMNS`) with ``results["oedometer"]`` (Cc, Cs, Cc/Cs,
    K0 on loading and unloading, stages in equilibrium)."""

    stage_columns = STAGE_COLUMNS

    def run(self) -> "OedometerAnalysis":
        super().run()
        listed = read_stages(self.run_dir / "raw" / "stages.dat")
        if not listed:
            raise AnalysisError(f"{self.run_dir / 'raw' / 'stages.dat'} lists no finished stage")
        keep = measured(self.curves)
        rec = {k: v[keep] for k, v in self.curves.items()}
        rho = self.start["total_mass_pg"] / self.start["solid_volume_um3"]
        scale = float(self.inputs.get("density_scale", 1.0))  # runs before it had none: 1
        d_mean = self.start["diameter_um_min_mean_max"][1]
        checks = int(self.inputs["checks"])
        labels = branches([s["target_kPa"] for s in listed])
        peak = 0.0
        self.stages = []
        for s, branch in zip(listed, labels):
            rows = np.flatnonzero((rec["step"] > s["first_step"]) & (rec["step"] <= s["last_step"]))
            if not rows.size:
                raise AnalysisError(f"no record row in stage {s['stage']} of {self.run_dir}")
            last = {k: float(v[rows[-1]]) for k, v in rec.items()}
            tail = rows[-checks:]
            walled = "lid_stress_kPa" in last
            sigma = last["lid_stress_kPa"] if walled else last["pzz_kPa"]
            side_virial = 0.5 * (last["pxx_kPa"] + last["pyy_kPa"])
            side_walls = (0.5 * (last["x_wall_stress_kPa"] + last["y_wall_stress_kPa"])
                          if "x_wall_stress_kPa" in last else None)
            peak_rate = float(np.max(np.abs(rec["lid_rate_per_us"][rows])))
            peak = max(peak, s["target_kPa"])
            row = {**s, "branch": branch, "steps": s["last_step"] - s["first_step"],
                   "void_ratio": last["void_ratio"], "solids_fraction": last["solids_fraction"],
                   "sigma_v_kPa": sigma, "lid_stress_kPa": sigma if walled else None,
                   "floor_stress_kPa": last["floor_stress_kPa"] if walled else None,
                   "lid_error": (sigma - s["target_kPa"]) / s["target_kPa"],
                   "virial_pzz_kPa": last["pzz_kPa"], "side_walls_kPa": side_walls,
                   "side_virial_kPa": side_virial,
                   "K0_walls": _ratio(side_walls, sigma) if side_walls is not None else None,
                   "K0_virial": _ratio(side_virial, last["pzz_kPa"]),
                   "OCR": peak / s["target_kPa"],
                   "peak_rate_per_us": peak_rate,
                   "inertial_number": peak_rate * d_mean * float(np.sqrt(rho / s["target_kPa"])),
                   "inertial_number_scaled": peak_rate * d_mean * float(
                       np.sqrt(scale * rho / s["target_kPa"])),
                   "kinetic_ratio": float(np.mean(rec["kinetic_ratio"][tail]))}
            row.update(self._stage_fabric(s["stage"]))
            self.stages.append(row)
        self.results["oedometer"] = self._indices()
        return self

    def _stage_fabric(self, stage: int) -> dict:
        plan = self.inputs["plan"]
        f = dump_fabric(self.run_dir / "raw" / f"stage{stage}.lammpstrj", plan["timestep_us"],
                        self.start.get("periodic", [True, True, False]),
                        plan["contact_distance_um"], plan["pair_cutoff_um"])[-1]
        return {"fabric_step": int(f["step"]), "coordination": f["coordination"], "S_z": f["S_z"],
                "fraction_FF": f["fraction_FF"], "fraction_EF": f["fraction_EF"],
                "fraction_EE": f["fraction_EE"], "stack_mean_size": f["stack_mean_size"],
                "stacked_fraction": f["stacked_fraction"]}

    def _indices(self) -> dict:
        stages = self.stages
        loading = [s for s in stages if s["branch"] == "loading"]
        cc = fit_index(loading[-CC_STAGES:] if len(loading) > CC_STAGES else loading)
        first_unload = next((k for k, s in enumerate(stages) if s["branch"] == "unloading"), None)
        cs = None
        if first_unload is not None:
            branch = [stages[first_unload - 1]]
            for s in stages[first_unload:]:
                if s["branch"] != "unloading":
                    break
                branch.append(s)
            cs = fit_index(branch)
        k0 = {}
        for name in ("loading", "unloading", "reloading"):
            chosen = [s for s in stages if s["branch"] == name]
            for source in ("walls", "virial"):
                values = [s[f"K0_{source}"] for s in chosen if s[f"K0_{source}"] is not None]
                k0[f"{name}_{source}"] = values
        return {"stages": len(stages),
                "stages_in_equilibrium": sum(s["equilibrium"] for s in stages),
                "Cc": cc, "Cs": cs,
                "Cc_over_Cs": (cc["index"] / cs["index"]) if cc and cs and cs["index"] else None,
                "K0": k0, "peak_stress_kPa": max(s["sigma_v_kPa"] for s in stages),
                "unloading_exponent": unloading_exponent(stages)}

    def summary(self) -> dict:
        return {**super().summary(), "stages": self.stages}


#: the columns of a rate check's table (rate_check_rows)
RATE_CHECK_COLUMNS = ["stage", "branch", "target_kPa", "void_ratio", "void_ratio_half_rate",
                      "void_ratio_near_rate", "rate_effect", "near_rate_difference", "verdict",
                      "passed", "stable", "K0_walls", "K0_walls_half_rate", "K0_walls_near_rate",
                      "K0_virial", "K0_virial_half_rate", "K0_virial_near_rate", "steps",
                      "steps_half_rate", "steps_near_rate", "inertial_number",
                      "inertial_number_half_rate", "inertial_number_near_rate", "equilibrium",
                      "equilibrium_half_rate", "equilibrium_near_rate", "failure_half_rate",
                      "failure_near_rate"]


def _strain(e: float, e_reference: float) -> float:
    """A void ratio's difference from another as a volumetric strain, |e - e_r| / (1 + e_r)."""
    return abs(e - e_reference) / (1.0 + e_reference)


def rate_check_rows(full: list[dict], half: list[dict], near: list[dict],
                    tolerance: float) -> list[dict]:
    """Each stage as planned, alone at half the rate and alone at a rate near the planned one
    (0.98 x), side by side (stage rows as :class:`OedometerAnalysis` gives them).

    ``rate_effect``: the two reruns against each other, |e_half - e_near| / (1 + e_near): they
    start from one file and differ only in the rate (0.5 against 0.98), where the planned stage
    also differs from them by the restart (a tangential law's springs are not in the data
    file); ``near_rate_difference``: the near-rate stage against the planned one, |e_near - e|
    / (1 + e): the restart and a 2 % change of rate. Verdict: ``passed`` when all three
    reached equilibrium and the rate effect is at most ``tolerance``; ``unresolved`` when it is
    larger and so is the near-rate difference (a rerun that is almost the planned stage
    already ends more than the tolerance away from it: the stage's end state is sensitive to
    any small change of its path, and no rate check resolves a rate effect at that
    tolerance); ``failed`` otherwise (a rate effect the near rate does not show, or a rerun
    out of equilibrium). ``stable``: the near-rate difference is at most ``tolerance``."""
    targets = [[s["target_kPa"] for s in run] for run in (full, half, near)]
    if targets[1] != targets[0] or targets[2] != targets[0]:
        raise AnalysisError("the runs of a rate check ran other stages: planned, half rate and "
                            f"near rate {targets}")
    rows = []
    for a, h, n in zip(full, half, near):
        effect = _strain(h["void_ratio"], n["void_ratio"])
        near_difference = _strain(n["void_ratio"], a["void_ratio"])
        still = bool(a["equilibrium"] and h["equilibrium"] and n["equilibrium"])
        if still and effect <= tolerance:
            verdict = "passed"
        elif still and near_difference > tolerance:  # and so is the rate effect
            verdict = "unresolved"
        else:  # also a rerun that stopped or never settled, and NaN (a failed rerun)
            verdict = "failed"
        row = {"stage": a["stage"], "branch": a["branch"], "target_kPa": a["target_kPa"],
               "rate_effect": effect, "near_rate_difference": near_difference,
               "verdict": verdict, "passed": verdict == "passed",
               "stable": bool(near_difference <= tolerance),
               "failure_half_rate": h.get("failure", ""),  # why a rerun stopped
               "failure_near_rate": n.get("failure", "")}
        for name in ("void_ratio", "K0_walls", "K0_virial", "steps", "inertial_number",
                     "equilibrium"):
            row[name], row[f"{name}_half_rate"], row[f"{name}_near_rate"] = (
                a[name], h[name], n[name])
        rows.append(row)
    return rows
