"""Calibrate the shipped law library on the default scene, and measure what calibration reaches.

    .venv/bin/python benchmarks/calibrate_library.py [--out /tmp/calibrate_library] [--quick]

Writes the laws (CSV), their targets, calibration statepoints and mean curves into
``potentials/`` with ``potentials/library.json``, and the measurements into
``benchmarks/results/calibration.md``:

- face-face, default scene (D = 2 and 1 um, l = 0.025 um), Poisson-disk arrangement, 12
  rotations: the Fig. 5b shape target and a DLVO target, iteration by iteration;
- the same shape calibration for a denser (l = 0.02 um) and a sparser (l = 0.033 um) platelet;
- edge-face (rotations about the approach axis x offsets) and coplanar edge-edge (offsets)
  calibrated to DLVO edge targets with the DLVO face-face law known; edge-edge also to an
  edge-sized Fig. 5b shape (the DLVO edge-edge target is smaller than what the rows behind
  the rims carry); the edge spreads for the regular lattice against Poisson disks with the
  calibrated laws (edge-face DLVO, edge-edge shape).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from clayflow.campaigns.calibrate.normal import calibrate_normal  # noqa: E402
from clayflow.errors import CalibrationError  # noqa: E402
from clayflow.geometry import PlateletSpec  # noqa: E402
from clayflow.laws import TabulatedLaw  # noqa: E402
from clayflow.laws.targets import dlvo_target, shape_target  # noqa: E402
from clayflow.protocols.pair.approach import PAPER_ROTATIONS_DEG, ApproachProtocol  # noqa: E402
from clayflow.store import machine  # noqa: E402
from clayflow.protocols.runner import run as run_protocol

POTENTIALS = ROOT / "potentials"
RESULTS = ROOT / "benchmarks" / "results" / "calibration.md"
#: kaolinite in about 10 mM of 1:1 salt (Debye length 3 nm): negative faces, positive edges
#: (low pH), a 4 nm hydration contact (a sharper van der Waals minimum cannot be carried by
#: 40 nm spheres: its law fails the table check)
FACE_MV, EDGE_MV = -35.0, 20.0
DLVO = dict(hamaker_J=2.2e-20, debye_length_um=0.003, contact_um=0.004)


def scene(arrangement="poisson-disk", jitter=0.4, spacing=0.025, **changes) -> ApproachProtocol:
    specs = dict(arrangement=arrangement, jitter=jitter, spacing_um=spacing)
    return ApproachProtocol(big=PlateletSpec(2.0, seed=1, **specs), small=PlateletSpec(1.0, seed=2, **specs),
                            **changes)


def run(name: str, base, target, out: Path, rows: list, tolerance=0.005) -> dict:
    started = time.perf_counter()
    try:
        result = calibrate_normal(base, target, out / name, tolerance=tolerance,
                                  progress=lambda line: print(f"[{name}] {line}", flush=True))
        message, converged = result.message, True
        iterations = result.iterations
    except CalibrationError as exc:
        message, converged = str(exc), False
    saved = json.loads((out / name / "calibration.json").read_text())
    iterations, held_out = saved["iterations"], saved["held_out"]
    wall = time.perf_counter() - started
    best = min(iterations, key=lambda it: it["error_max"])
    rows.append({"name": name, "wall_s": wall, "iterations": iterations, "message": message,
                 "converged": converged, "best": best, "held_out": held_out,
                 "cases": len(base.case_tags())})
    return {"dir": out / name, "best": best, "held_out": held_out}


def publish(name: str, run_dir: Path, entry: dict) -> None:
    """Copy a calibrated law, its target, statepoint and mean curve into potentials/."""
    saved = json.loads((run_dir / "calibration.json").read_text())
    best = min(saved["iterations"], key=lambda it: it["error_max"])
    held = saved["held_out"]
    shutil.copy(run_dir / "law.csv", POTENTIALS / f"{name}.csv")
    shutil.copy(run_dir / "target.csv", POTENTIALS / f"{name}.target.csv")
    shutil.copy(run_dir / "calibration.json", POTENTIALS / f"{name}.calibration.json")
    curves = Path(best["run_dir"]) / "curves.csv"
    shutil.copy(curves, POTENTIALS / f"{name}.curves.csv")
    entry["description"] += (f"; best mean curve within {best['error_max']:.2g} of max |target| "
                             f"on its {best['n_cases']} fitted cases, {held['error_max']:.2g} on "
                             f"{held['n_cases']} held-out cases (tolerance 0.005), spread across "
                             f"cases {best['spread']:.2g}")
    entry.update(file=f"{name}.csv", target=f"{name}.target.csv",
                 calibration=f"{name}.calibration.json", curves=f"{name}.curves.csv",
                 error_max=best["error_max"], fitted_cases=best["n_cases"],
                 held_out_error_max=held["error_max"], held_out_cases=held["n_cases"],
                 spread=best["spread"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="/tmp/calibrate_library")
    parser.add_argument("--quick", action="store_true", help="4 rotations, no spacing study")
    args = parser.parse_args()
    out = Path(args.out)
    rotations = PAPER_ROTATIONS_DEG[::3] if args.quick else PAPER_ROTATIONS_DEG
    rows, library = [], {}
    started = time.perf_counter()
    library["barrier-well-default"] = {
        "family": "barrier-well", "parameters": {}, "interaction": "face-face",
        "pairs": ["face-face", "edge-face", "edge-edge"],
        "description": "the default law (paper Fig. 4b shape): zero platelet force at h = 0.002 um "
                       "by the continuum rule E(0.042 um) = 0; granular or plugin tangential"}

    # face-face: the Fig. 5b shape and DLVO, Poisson disks, 12 rotations
    ff = scene(rotations_deg=rotations)
    area = ff.small.area_um2
    shape = run("fig5b-face-face", ff, shape_target(), out, rows)
    dlvo_ff_target = dlvo_target("face-face", area, potentials_mV=(FACE_MV, FACE_MV), **DLVO)
    dlvo_ff = run("dlvo-face-face", ff, dlvo_ff_target, out, rows)
    ff_law = TabulatedLaw.from_csv(dlvo_ff["dir"] / "law.csv")

    # edge-face and edge-edge: DLVO edge targets on the edge strip, the face-face law known
    strip = (ff.small.diameter_um / 2) * ff.thickness_um
    ef_base = scene(interaction="edge-face", rotations_deg=(0.0, 30.0, 60.0, 90.0),
                    offsets_um=(0.0, 0.006, 0.012), law=ff_law, edge_edge_law=ff_law)
    dlvo_ef = run("dlvo-edge-face", ef_base, dlvo_target("edge-face", strip,
                                                         potentials_mV=(EDGE_MV, FACE_MV), **DLVO), out, rows)
    ef_law = TabulatedLaw.from_csv(dlvo_ef["dir"] / "law.csv")
    ee_base = scene(interaction="edge-edge", rotations_deg=(0.0,), offsets_um=(0.0, 0.004, 0.008, 0.012),
                    law=ff_law, edge_face_law=ef_law)
    dlvo_ee = run("dlvo-edge-edge", ee_base, dlvo_target("edge-edge", strip,
                                                         potentials_mV=(EDGE_MV, EDGE_MV), **DLVO), out, rows)
    # an edge-edge target of edge size that dominates what the rows behind the rims carry
    shape_ee = run("shape-edge-edge", ee_base, shape_target(
        "edge-edge", zero_force_um=0.003, attraction_nN=3.0, attraction_um=0.006, barrier_nN=1.0,
        barrier_um=0.015, range_um=0.02, contact_stiffness_nN_per_um=3000.0), out, rows)

    spacing_rows = []
    if not args.quick:
        for spacing in (0.02, 0.0333):
            base = scene(spacing=spacing, rotations_deg=rotations)
            res = run(f"fig5b-face-face-l{spacing:g}", base, shape_target(), out, rows)
            spacing_rows.append((spacing, base, res))

    # edge spreads: regular lattice vs Poisson disks, with the calibrated laws
    spread_rows = []
    ee_law = TabulatedLaw.from_csv(shape_ee["dir"] / "law.csv")
    for interaction, base in (("edge-face", ef_base), ("edge-edge", ee_base),
                              ("edge-edge crossed", replace(ee_base, rotations_deg=(90.0,)))):
        for arrangement, jitter in (("jitter", 0.0), ("poisson-disk", 0.4)):
            protocol = replace(base, big=replace(base.big, arrangement=arrangement, jitter=jitter),
                               small=replace(base.small, arrangement=arrangement, jitter=jitter),
                               law=ff_law, edge_face_law=ef_law, edge_edge_law=ee_law)
            folder = out / "spreads" / f"{interaction.replace(' ', '-')}-{arrangement}-{jitter:g}"
            result = run_protocol(protocol, folder, overwrite=True, progress=lambda line: None, figures=True)
            a = result.analysis.across
            spread_rows.append({"interaction": interaction, "arrangement": arrangement, "jitter": jitter,
                                "cases": len(result.analysis.per_case),
                                "attraction_mean": a["peak_attraction_nN"]["mean"],
                                "attraction_spread": a["peak_attraction_nN"]["spread"],
                                "zero_spread": a["zero_force_separation_um"]["spread"],
                                "figure": str(folder / "figures" / "approach.png")})

    for name, run_dir, interaction, pairs, description in (
            ("fig5b-face-face", shape["dir"], "face-face", ["face-face", "edge-face", "edge-edge"],
             "calibrated to the Fig. 5b shape (zero force 0.002 um, -34 nN at 0.005 um, 15.5 nN at "
             "0.0165 um, range 0.024 um) on the default scene, Poisson disks; plugin tangential"),
            ("dlvo-face-face", dlvo_ff["dir"], "face-face", ["face-face"],
             f"DLVO face-face (A = 2.2e-20 J, Debye length 3 nm, faces {FACE_MV:g} mV, hydration "
             "contact 4 nm) on the default scene, Poisson disks; plugin tangential"),
            ("dlvo-edge-face", dlvo_ef["dir"], "edge-face", ["edge-face"],
             f"DLVO edge-face (edges +{EDGE_MV:g} mV, faces {FACE_MV:g} mV: attractive double layer) "
             "with dlvo-face-face as face-face law; plugin tangential"),
            ("dlvo-edge-edge", dlvo_ee["dir"], "edge-edge", ["edge-edge"],
             f"DLVO edge-edge (edges +{EDGE_MV:g} mV) with dlvo-face-face and dlvo-edge-face: NOT "
             "reached (the rows behind the rims carry more than this small target; see "
             "benchmarks/results/calibration.md); plugin tangential"),
            ("shape-edge-edge", shape_ee["dir"], "edge-edge", ["edge-edge"],
             "edge-edge Fig. 5b shape (zero force 0.003 um, -3 nN at 0.006 um, 1 nN at 0.015 um, "
             "range 0.02 um) with dlvo-face-face and dlvo-edge-face; plugin tangential")):
        entry = {"interaction": interaction, "pairs": pairs, "description": description,
                 "arrangement": "poisson-disk", "spacing_um": 0.025}
        publish(name, run_dir, entry)
        library[name] = entry
    (POTENTIALS / "library.json").write_text(json.dumps(library, indent=2) + "\n")
    write_results(rows, spacing_rows, spread_rows, time.perf_counter() - started, args)


def write_results(rows, spacing_rows, spread_rows, wall, args) -> None:
    lines = ["# Normal-law calibration on the default scene", "",
             "- command: `.venv/bin/python benchmarks/calibrate_library.py"
             f"{' --quick' if args.quick else ''}`",
             f"- date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}",
             f"- machine: {machine()}",
             f"- total wall time: {wall:.0f} s", "",
             "Error = max |mean over cases - target| / max |target| outside the target's contact "
             "branch; spread = max over h of (max - min over cases) on the same scale. Iteration 0 "
             "is the continuum first guess; each refinement is one static approach scan of every "
             "case. Held out: the best law on as many cases between the fitted ones (rotations, "
             "and offsets for edges), one more static-scan run; the tolerance is judged there.", "",
             "| calibration | fitted cases | fitted error | held-out cases | held-out error | "
             "held-out run (s) | total (s) |", "|---|---|---|---|---|---|---|"]
    for row in rows:
        best, held = row["best"], row["held_out"]
        lines.append(f"| {row['name']} | {best['n_cases']} | {best['error_max']:.4f} | "
                     f"{held['n_cases']} | {held['error_max']:.4f} | {held['wall_s']:.1f} | "
                     f"{row['wall_s']:.0f} |")
    lines.append("")
    for row in rows:
        lines += [f"## {row['name']} ({row['cases']} cases, {len(row['iterations'])} approach runs, "
                  f"{row['wall_s']:.0f} s)", "", f"{row['message']}", "",
                  "| iteration | cases | error max | error rms | spread | zero force (um) | target | "
                  "attraction (nN) | target | barrier (nN) | target |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for it in row["iterations"] + [row["held_out"]]:
            lines.append(f"| {it['iteration']} | {it['cases']} ({it['n_cases']}) | "
                         f"{it['error_max']:.4f} | {it['error_rms']:.4f} | "
                         f"{it['spread']:.4f} | {_f(it['zero_force_um'], 5)} | "
                         f"{_f(it['target_zero_force_um'], 5)} | {_f(it['attraction_nN'], 4)} | "
                         f"{_f(it['target_attraction_nN'], 4)} | {_f(it['barrier_nN'], 4)} | "
                         f"{_f(it['target_barrier_nN'], 4)} |")
        lines.append("")
    if spacing_rows:
        lines += ["## Sphere density", "", "| spacing (um) | spheres (small) | best error | spread |",
                  "|---|---|---|---|"]
        from clayflow.geometry import build_platelet

        for spacing, base, res in spacing_rows:
            lines.append(f"| {spacing:g} | {build_platelet(base.small).n_spheres} | "
                         f"{res['best']['error_max']:.4f} | {res['best']['spread']:.4f} |")
        lines.append("")
    if spread_rows:
        lines += ["## Edge scenes: lattice against Poisson disks (calibrated laws)", "",
                  "| interaction | arrangement | cases | peak attraction mean (nN) | its spread (nN) | "
                  "zero-force spread (um) |", "|---|---|---|---|---|---|"]
        for r in spread_rows:
            name = "lattice" if r["jitter"] == 0 and r["arrangement"] == "jitter" else r["arrangement"]
            lines.append(f"| {r['interaction']} | {name} | {r['cases']} | {_f(r['attraction_mean'], 4)} | "
                         f"{_f(r['attraction_spread'], 3)} | {_f(r['zero_spread'], 2)} |")
    RESULTS.write_text("\n".join(lines) + "\n")
    print(f"wrote {RESULTS}")


def _f(value, digits):
    return "n/a" if value is None or not np.isfinite(value) else f"{value:.{digits}g}"


if __name__ == "__main__":
    main()
