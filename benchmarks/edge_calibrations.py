"""Edge calibrations that sample enough cases: held-out errors with realisations and rim designs.

    nice .venv/bin/python benchmarks/edge_calibrations.py [--out /tmp/edge_calibrations]

``calibrate_normal`` on the default scene (D = 2 and 1 um, l = 0.025 um, Poisson disks) with
the library's targets and known laws, as ``benchmarks/calibrate_library.py`` calibrates
``dlvo-edge-face`` and ``shape-edge-edge``, but over realisations (``--realisations``: the
held-out cases on platelet pairs the fit never saw) and with the rim designs of
``benchmarks/results/edge_repeatability.md``. Writes ``benchmarks/results/edge_calibrations.md``:
per calibration the fitted and held-out error, the standard error of each mean, the cases a
mean within the tolerance needs and the static scans it ran. Finished calibrations in
``--out`` with the same inputs are kept (rerun after a change: another --out).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from machine import machine_lines  # noqa: E402
from clayflow.campaigns.calibrate.normal import calibrate_normal  # noqa: E402
from clayflow.errors import CalibrationError  # noqa: E402
from clayflow.geometry import PlateletSpec  # noqa: E402
from clayflow.laws.library import load  # noqa: E402
from clayflow.laws.targets import PlateletTarget  # noqa: E402
from clayflow.protocols.pair.approach import ApproachProtocol  # noqa: E402
from clayflow.resources import potentials_dir  # noqa: E402

EF = dict(interaction="edge-face", rotations_deg=(0.0, 30.0, 60.0, 90.0), offsets_um=(0.0, 0.006, 0.012))
EE = dict(interaction="edge-edge", rotations_deg=(0.0,), offsets_um=(0.0, 0.004, 0.008, 0.012))
#: (name, scene, rim design, realisations, tolerance)
RUNS = (
    ("edge-face, default rim", EF, {}, 8, 0.01),
    ("edge-face, fixed corners", EF, {"fixed_rim_corners": True}, 8, 0.01),
    ("edge-face, fixed corners, 20 realisations", EF, {"fixed_rim_corners": True}, 20, 0.01),
    ("edge-face, fixed corners, 28 realisations", EF, {"fixed_rim_corners": True}, 28, 0.01),
    ("coplanar edge-edge, default rim", EE, {}, 2, 0.03),
    ("coplanar edge-edge, fixed corners, rim x8", EE,
     {"fixed_rim_corners": True, "rim_spheres_per_spacing": 8}, 2, 0.03),
)


def base(scene: dict, rim: dict) -> ApproachProtocol:
    spec = dict(arrangement="poisson-disk", jitter=0.4, spacing_um=0.025, **rim)
    return ApproachProtocol(big=PlateletSpec(2.0, seed=1, **spec), small=PlateletSpec(1.0, seed=2, **spec),
                            law=load("dlvo-face-face"), edge_face_law=load("dlvo-edge-face"), **scene)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="/tmp/edge_calibrations")
    args = parser.parse_args()
    header = machine_lines(".venv/bin/python benchmarks/edge_calibrations.py")
    rows = []
    for name, scene, rim, realisations, tolerance in RUNS:
        protocol = base(scene, rim)
        if scene["interaction"] == "edge-face":
            protocol = replace(protocol, edge_edge_law=protocol.law)
        target_name = "dlvo-edge-face" if scene["interaction"] == "edge-face" else "shape-edge-edge"
        target = PlateletTarget.from_csv(potentials_dir() / f"{target_name}.target.csv", scene["interaction"])
        folder = Path(args.out) / name.replace(", ", "-").replace(" ", "-")
        try:
            message = calibrate_normal(protocol, target, folder, tolerance=tolerance,
                                       realisations=realisations,
                                       progress=lambda line: print(f"[{name}] {line}", flush=True)).message
        except CalibrationError as exc:
            message = str(exc)
        saved = json.loads((folder / "calibration.json").read_text())
        best = min(saved["iterations"], key=lambda it: it["error_max"])
        rows.append({"name": name, "realisations": realisations, "tolerance": tolerance,
                     "best": best, "held": saved["held_out"], "runs": len(saved["iterations"]),
                     "message": message})
    lines = ["# Edge calibrations over realisations", "", *header, "",
             "Default scene, Poisson disks, the library's targets (dlvo-edge-face, shape-edge-edge) "
             "and known laws (dlvo-face-face; dlvo-edge-face for edge-edge). Fitted: rotations x "
             "offsets x realisations (seeds + k x 1000); held out: the rotations and offsets "
             "between them on as many realisations the fit never saw. Errors and standard errors "
             "of the mean (SEM) of max |target| outside contact; cases needed: for 2 SEM within "
             "the tolerance; static scans: the cases every iterate and the held-out run scanned "
             "(each 0.4-0.9 s on 2 shared cores, benchmarks/results/edge_repeatability.md).", "",
             "| calibration | tolerance | fitted cases | fitted error | fitted SEM | held-out "
             "cases | held-out error | held-out SEM | cases needed | iterates | static scans |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        b, h = r["best"], r["held"]
        lines.append(f"| {r['name']} | {r['tolerance']:g} | {b['n_cases']} | {b['error_max']:.4f} | "
                     f"{b['sem']:.4f} | {h['n_cases']} | {h['error_max']:.4f} | {h['sem']:.4f} | "
                     f"{b['cases_needed']} | {r['runs']} | {r['runs'] * b['n_cases'] + h['n_cases']} |")
    lines += [""] + [f"- {r['name']}: {r['message']}" for r in rows] + [""]
    out = ROOT / "benchmarks" / "results" / "edge_calibrations.md"
    out.write_text("\n".join(lines))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
