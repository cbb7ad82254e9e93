"""Assembly runs: from raw outputs to curves, fabric, contacts, costs (a results object).

What LAMMPS wrote into ``raw/`` is the only input (with the statepoint and ``deck/assembly.json``):

- ``record.dat`` -> ``curves.csv``: the sample record (solids fraction, void ratio, stresses,
  energies, box; walls, targets, shear: :mod:`clayflow.protocols.assembly.records`). A killed
  and resumed run left cut lines and steps written twice: cut lines are dropped and the last
  row of each step wins. A row printed at a run's setup (step 0, a resumed run's first step)
  carries rigid/small's set-up estimate of the constraint virial: the record flags it
  (``setup_row`` = 1, kept in curves.csv) and stress results leave it out.
- ``dump.lammpstrj.gz`` -> ``fabric.csv``: per snapshot (MDAnalysis, the :class:`AssemblyFabric`
  AnalysisBase), contacts by class FF/EF/EE at the law's contact distance, coordination, free
  platelets, platelet pairs interacting within the cutoff, and the orientation tensor
  (:mod:`clayflow.analysis.fabric`). Snapshots written twice keep the last.
- ``final.data`` -> the end state's contacts and fabric at full count (MDAnalysis data reader).
- ``log*.lammps`` -> costs: ms per step, per platelet-step and per sphere-step, and the
  timing breakdown per rank (pair, neigh, comm, modify = rigid/small and the other fixes,
  output), with atoms and ghosts per rank.
- the protocol's own results: the compression curve (void ratio against stress, stage ends,
  compression index Cc = -de/dlog10(stress)), lateral stress ratio, shear strength, settling
  (floor force against weight), free dynamics (momentum and energy drift).

Stresses kPa, lengths um, energies fJ, times us.
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np

from clayflow.errors import AnalysisError
from clayflow.scenes.datafile import MDANALYSIS_ATOM_STYLE
from clayflow.store.runfolder import RunFolder
from clayflow.analysis.fabric import frame_fabric, platelet_normals
from clayflow.scenes.datafile import read_data_state
from clayflow.analysis.logs import read_runs

FABRIC_COLUMNS = ["step", "time_us", "contacts_FF", "contacts_EF", "contacts_EE", "n_contacts",
                  "fraction_FF", "fraction_EF", "fraction_EE", "coordination", "free_fraction",
                  "interacting_pairs", "S_z", "Q_xx", "Q_yy", "Q_zz", "Q_xy", "Q_xz", "Q_yz",
                  "stack_mean_size", "stack_max_size", "stacked_fraction"]


# ------------------------------------------------------------------ record

def read_record(path) -> dict[str, np.ndarray]:
    """``record.dat`` as columns (named by its title line), robust to a kill and a resume:
    rows of the wrong width or with non-numbers are dropped, and the last row of each step
    wins (rows sorted by step), except that a row printed at a run's setup never replaces a
    measured row of the same step (a stage of the oedometer starts a run at the step where
    the one before ended)."""
    names, rows, setup = None, {}, None
    try:
        lines = Path(path).read_text().splitlines()
    except OSError as exc:
        raise AnalysisError(f"no record: {path} ({exc.strerror})") from None
    for line in lines:
        if line.startswith("# step"):
            names = line[1:].split()
            setup = names.index("setup_row") if "setup_row" in names else None
            continue
        if not line.strip() or line.startswith("#") or names is None:
            continue
        try:
            values = [float(v) for v in line.split()]
        except ValueError:
            continue
        if len(values) == len(names):
            held = rows.get(values[0])
            if not (setup is not None and held is not None and values[setup] and not held[setup]):
                rows[values[0]] = values
    if names is None or not rows:
        raise AnalysisError(f"{path} holds no record rows (the run stopped before its first)")
    table = np.array([rows[k] for k in sorted(rows)])
    return {name: table[:, k] for k, name in enumerate(names)}


def dump_fabric(dump_file: Path, timestep_us: float, periodic, contact_um: float,
                cutoff_um: float) -> list[dict]:
    """fabric.csv rows of every snapshot in a dump (a step written twice keeps the last)."""
    from clayflow.analysis.dump import AssemblyFabric, open_dump

    u = open_dump(dump_file, timestep_us)
    rows = AssemblyFabric(u.trajectory, u.atoms.types, periodic, contact_um, cutoff_um).run().results.rows
    return list({row["step"]: row for row in rows}.values())


def data_fabric(data_file: Path, periodic, contact_um: float, cutoff_um: float) -> dict:
    """:func:`frame_fabric` of a LAMMPS data file (the end state)."""
    import MDAnalysis as mda

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(str(data_file), atom_style=MDANALYSIS_ATOM_STYLE)
    return frame_fabric(u.atoms.positions, u.dimensions, u.atoms.resids, u.atoms.types,
                        periodic, contact_um, cutoff_um)


# ------------------------------------------------------------------ costs

def run_costs(raw: Path, n_platelets: int, n_spheres: int) -> dict:
    """Costs of the main run(s) in ``raw/log*.lammps`` (the finishing ``run 1`` and ``run 0``
    evaluations left out): wall per step, per platelet-step and per sphere-step, and the timing
    breakdown per step (average and slowest rank) of the last run that printed one, with its
    steps per neighbour-list build (``steps_per_list_build``: what the planned skin aims at) and
    the atoms per rank at its end (``atoms_per_rank``: max, min, ave; the load balance)."""
    runs = [r for log in sorted(Path(raw).glob("log*.lammps")) for r in read_runs(log)
            if r["steps"] > 1]
    if not runs:
        return {}
    steps = sum(r["steps"] for r in runs)
    loop = sum(r["loop_s"] for r in runs)
    ms = 1e3 * loop / steps
    out = {"procs": runs[-1]["procs"], "steps": steps, "loop_s": loop, "ms_per_step": ms,
           "us_per_platelet_step": 1e3 * ms / n_platelets,
           "ns_per_sphere_step": 1e6 * ms / n_spheres}
    timed = [r for r in runs if r["sections"]]
    if timed:
        last = timed[-1]
        per = 1e3 / last["steps"]
        out["breakdown"] = {
            "steps": last["steps"], "cpu_percent": last["cpu_percent"],
            "ms_per_step_avg": {k: v["avg"] * per for k, v in last["sections"].items()},
            "ms_per_step_max": {k: (v["max"] * per if v["max"] is not None else None)
                                for k, v in last["sections"].items()},
            "per_rank": last["per_rank"],
            "steps_per_list_build": (last["steps"] / last["neighbor_builds"]
                                     if last.get("neighbor_builds") else None)}
        local = last["per_rank"].get("Nlocal")
        if local:  # LAMMPS prints the spread of atoms over ranks at the end of the run
            out["atoms_per_rank"] = {"max": int(local["max"]), "min": int(local["min"]),
                                     "ave": local["ave"]}
    return out


# ------------------------------------------------------------------ protocol results

def measured(curves: dict) -> np.ndarray:
    """Rows whose stresses are those of a step: not printed at a run's setup (``setup_row``,
    rigid/small's set-up estimate of the virial). Records written before that column had
    their one setup row at step 0."""
    if "setup_row" in curves:
        return curves["setup_row"] == 0
    return curves["step"] > 0


def compression_curve(curves: dict, stress_column: str, inputs: dict) -> dict:
    """Void ratio against stress: stage ends (stress control) or the curve with its
    compression index Cc = -de/dlog10(s) over the last factor 8 of stress (strain control)."""
    keep = measured(curves)
    s, e, step = curves[stress_column][keep], curves["void_ratio"][keep], curves["step"][keep]
    out = {"stress_column": stress_column, "stress_max_kPa": float(np.max(s)) if s.size else None,
           "void_ratio_final": float(e[-1]) if e.size else None}
    if inputs.get("control") == "stress" and "stage_steps" in inputs:
        stage = inputs["stage_steps"]
        ends = []
        for k in range(int(math.ceil(inputs["n_steps"] / stage))):
            inside = (step >= k * stage) & (step < (k + 1) * stage)
            if inside.any():
                last = np.flatnonzero(inside)[-1]
                target = curves.get("target_stress_kPa")
                ends.append({"stage": k, "step": int(step[last]),
                             "target_kPa": float(target[keep][last]) if target is not None else None,
                             "stress_kPa": float(s[last]), "void_ratio": float(e[last]),
                             "solids_fraction": float(curves["solids_fraction"][keep][last])})
        out["stage_ends"] = ends
        pts = [(x["stress_kPa"], x["void_ratio"]) for x in ends if x["stress_kPa"] > 0]
    else:
        top = float(np.max(s)) if s.size else 0.0
        band = (s > top / 8.0) & (s > 0)
        pts = list(zip(s[band], e[band]))
    if len(pts) >= 2 and np.ptp(np.log10([p[0] for p in pts])) > 0.1:
        slope = np.polyfit(np.log10([p[0] for p in pts]), [p[1] for p in pts], 1)[0]
        out["compression_index_Cc"] = float(-slope)
    return out


#: the share of the shear strain, at its end, whose stress ratio gives the critical state
CRITICAL_STATE_SHARE = 0.25


def friction_angles(gamma, tau, sigma_n) -> dict:
    """Peak and critical-state friction angles of a shear curve (degrees): the stress ratio
    tau / sigma_n (sigma_n = P_zz, the normal stress on the shearing plane, kPa) per row,
    phi'_peak = atan(max ratio), phi'_cs = atan(mean ratio over the rows in the last quarter
    of the strain range), with that mean's standard deviation and the spread in degrees
    (atan of mean +- sd). Rows with sigma_n <= 0 are left out; empty when none is left.

    >>> g = np.linspace(0.0, 0.4, 9); t = np.array([0, 2, 4, 6, 5, 4, 4, 4, 4.0])
    >>> r = friction_angles(g, t, np.full(9, 10.0))
    >>> round(r["phi_peak_deg"], 3), round(r["phi_cs_deg"], 3), r["critical_state_rows"]
    (30.964, 21.801, 3)
    """
    gamma, tau, sigma_n = (np.asarray(v, float) for v in (gamma, tau, sigma_n))
    ok = np.isfinite(tau) & np.isfinite(sigma_n) & (sigma_n > 0)
    if not ok.any():
        return {}
    gamma, tau, sigma_n = gamma[ok], tau[ok], sigma_n[ok]
    ratio = tau / sigma_n
    peak = int(np.argmax(ratio))
    lo, hi = float(gamma.min()), float(gamma.max())
    tail = gamma >= hi - CRITICAL_STATE_SHARE * (hi - lo)
    mean, sd = float(np.mean(ratio[tail])), float(np.std(ratio[tail]))
    return {"peak_stress_ratio": float(ratio[peak]),
            "shear_strain_at_peak_ratio": float(gamma[peak]),
            "phi_peak_deg": math.degrees(math.atan(ratio[peak])),
            "critical_state_stress_ratio": mean, "critical_state_ratio_sd": sd,
            "critical_state_strain_range": [float(gamma[tail].min()), hi],
            "critical_state_rows": int(tail.sum()),
            "phi_cs_deg": math.degrees(math.atan(mean)),
            "phi_cs_spread_deg": [math.degrees(math.atan(mean - sd)),
                                  math.degrees(math.atan(mean + sd))],
            "normal_stress_mean_kPa": float(np.mean(sigma_n)),
            "normal_stress_cs_mean_kPa": float(np.mean(sigma_n[tail]))}


def protocol_results(kind: str, curves: dict, inputs: dict, summary: dict) -> dict:
    """The results that belong to one protocol kind (module docstring)."""
    last = {k: float(v[-1]) for k, v in curves.items()}
    if kind == "assembly-compress-iso":
        return {"compression": compression_curve(curves, "pressure_kPa", inputs)}
    if kind == "assembly-compress-1d":
        lateral = 0.5 * (last["pxx_kPa"] + last["pyy_kPa"])
        compression = {**compression_curve(curves, "lid_stress_kPa", inputs),
                       "floor_stress_final_kPa": last["floor_stress_kPa"]}
        out = {"compression": compression,
               "lateral_stress_ratio_virial": lateral / last["pzz_kPa"] if last["pzz_kPa"] else None,
               "lid_over_virial_pzz": last["lid_stress_kPa"] / last["pzz_kPa"] if last["pzz_kPa"] else None}
        if "x_wall_stress_kPa" in last and last["lid_stress_kPa"]:
            out["lateral_stress_ratio_walls"] = (0.5 * (last["x_wall_stress_kPa"] + last["y_wall_stress_kPa"])
                                                 / last["lid_stress_kPa"])
        return out
    if kind == "assembly-settle":
        weight = summary["total_mass_pg"] * inputs["body_accel_um_per_us2"]
        return {"settle": {"total_weight_nN": weight, "floor_force_nN": last["floor_force_nN"],
                           "floor_force_over_weight": last["floor_force_nN"] / weight,
                           "bed_height_um": last["sample_volume_um3"] / (last["lx_um"] * last["ly_um"]),
                           "bed_solids_fraction": last["solids_fraction"],
                           "bed_void_ratio": last["void_ratio"]}}
    if kind == "assembly-shear":
        keep = measured(curves)
        tau, gamma = curves["shear_stress_kPa"][keep], curves["shear_strain"][keep]
        peak = int(np.argmax(tau)) if tau.size else 0
        out = {"peak_shear_stress_kPa": float(tau[peak]) if tau.size else None,
               "shear_strain_at_peak": float(gamma[peak]) if tau.size else None,
               "final_shear_stress_kPa": last["shear_stress_kPa"],
               "final_shear_strain": last["shear_strain"],
               "final_pressure_kPa": last["pressure_kPa"],
               "final_stress_ratio": (last["shear_stress_kPa"] / last["pressure_kPa"]
                                      if last["pressure_kPa"] else None)}
        out.update(friction_angles(gamma, tau, curves["pzz_kPa"][keep]))
        # the inertial number rate x d sqrt(rho_s / sigma_n), the rate the record's own
        # (shear strain over time: given or planned, the same)
        t, sigma = curves["time_us"][keep], out.get("normal_stress_mean_kPa")
        if sigma and t.size > 1 and np.ptp(t) > 0:
            rate = float(np.polyfit(t, gamma, 1)[0])
            rho = summary["total_mass_pg"] / summary["solid_volume_um3"]
            out["shear_rate_per_us"] = rate
            out["inertial_number"] = float(abs(rate) * summary["diameter_um_min_mean_max"][1]
                                           * math.sqrt(rho / sigma))
        return {"shear": out}
    if kind == "assembly-nve":
        p = np.column_stack([curves[f"p{a}_pg_um_per_us"] for a in "xyz"])
        e = curves["total_energy_fJ"]
        return {"free": {"momentum_start": p[0].tolist(),
                         "momentum_max_change": float(np.abs(p - p[0]).max()),
                         "energy_start_fJ": float(e[0]),
                         "energy_max_change_fJ": float(np.abs(e - e[0]).max()),
                         "kinetic_energy_mean_fJ": float(np.mean(curves["ke_trans_fJ"]
                                                                 + curves["ke_rot_fJ"]))}}
    return {}


# ------------------------------------------------------------------ the run folder

class AssemblyAnalysis:
    """What an assembly run's raw outputs hold (module docstring): ``AssemblyAnalysis(run_dir)
    .run()`` returns itself with ``curves`` (the record by column), ``frames`` (fabric.csv
    rows), ``final`` (the end state's contacts and fabric), ``results`` (the protocol's own),
    ``costs`` and ``start``; ``summary()`` is what summary.json holds. It writes nothing."""

    fabric_columns = FABRIC_COLUMNS

    def __init__(self, run_dir):
        self.run_dir = Path(run_dir)
        self.inputs: dict = {}
        self.kind = ""
        self.curves: dict = {}
        self.frames: list = []
        self.final: dict = {}
        self.results: dict = {}
        self.costs: dict = {}
        self.start: dict = {}
        self.final_state: dict = {}  # final.data (read_data_state) with each platelet's normal

    @property
    def rows(self) -> list[dict]:
        """The record as curves.csv rows."""
        return [{k: float(v[n]) for k, v in self.curves.items()}
                for n in range(self.curves["step"].size)]

    def summary(self) -> dict:
        last = {k: float(v[-1]) for k, v in self.curves.items()}
        return {"kind": self.kind, "start": self.start, "final_record": last,
                "final_contacts": {k: self.final[k] for k in
                                   ("contacts", "fractions", "sphere_pairs", "n_contacts",
                                    "coordination", "free_fraction", "interacting_pairs",
                                    "stack_mean_size", "stack_max_size", "stacked_fraction")},
                "final_orientation": self.final["orientation"], **self.results,
                "costs": self.costs, "snapshots": len(self.frames)}

    def run(self) -> "AssemblyAnalysis":
        folder = RunFolder(self.run_dir)
        self.inputs = inputs = folder.statepoint["inputs"]
        self.kind = kind = inputs["protocol"]
        plan = inputs["plan"]
        try:
            self.start = start = json.loads((folder.deck / "assembly.json").read_text())
        except (OSError, ValueError) as exc:
            raise AnalysisError(f"{folder.deck / 'assembly.json'} is missing or unreadable "
                                f"({exc})") from None
        self.curves = read_record(folder.raw / "record.dat")
        final_data = folder.raw / "final.data"
        if not final_data.exists():
            raise AnalysisError(f"{final_data} is missing: the run did not finish (rerun its "
                                "command to resume it)")
        periodic = start.get("periodic", [True, True, True])
        contact, cutoff = plan["contact_distance_um"], plan["pair_cutoff_um"]
        self.final = data_fabric(final_data, periodic, contact, cutoff)
        state = read_data_state(final_data)  # unwrapped: whole platelets, no image needed
        _, _, normals = platelet_normals(state["xyz"], state["mol"], np.eye(3), (False,) * 3)
        self.final_state = {**state, "normals": normals}
        dump = folder.raw / "dump.lammpstrj.gz"
        self.frames = (dump_fabric(dump, plan["timestep_us"], periodic, contact, cutoff)
                       if dump.exists() else [])
        self.results = protocol_results(kind, self.curves, inputs, start)
        self.costs = run_costs(folder.raw, start["n_platelets"], start["n_spheres"])
        return self
