"""What density (mass) scaling buys and costs on the oedometer: S = 1, 10, 100 side by side.

The bed of benchmarks/oedometer_rate.py (30 platelets of D = 0.2 um, 2730 spheres, a ``walls``
box: side walls give K0; built, settled 3000 steps, pre-compressed at -0.2 /us to a lid
stress of 2 kPa), then the oedometer stages 2, 4, 8, 16, 8, 4, 2 kPa at each density scale S
(``--density-scale``; the planned rate caps keep the physical loading rate, the timestep grows
by sqrt(S)), everything else the same. Besides, one S = 1 run at 0.9 x the planned timestep:
the same physics on a slightly different path, the spread a chaotic bed has anyway (a
departure smaller than it is no departure). Per stage: steps, e, K0 (walls), the inertial
number with the scaled density, equilibrium; per S: total steps, LAMMPS loop time and both
against S = 1, the largest |de| / (1 + e) and |dK0| against S = 1.

    python benchmarks/density_scaling.py --out /tmp/density-scaling

Finished runs in ``--out`` with the same inputs are kept (the CLI keeps them), so a rerun only
measures what is missing (its times are then those of the first run: the table says so).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from clayflow.protocols.assembly.base import AssemblyProtocol

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines, run_clayflow as _run  # noqa: E402
from oedometer_rate import BED  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "density_scaling.md"
STRESSES = "2,4,8,16,8,4,2"
#: a departure from S = 1: a volumetric strain |de| / (1 + e) above this in any stage (the rate
#: check's tolerance), or a K0 (walls) differing by more than K0_DEPARTURE
STRAIN_DEPARTURE, K0_DEPARTURE = 0.005, 0.05
#: the default damping time (us)
DAMPING_TIME_US = AssemblyProtocol.__dataclass_fields__["damping_time_us"].default


def _stages(folder: Path) -> tuple[list[dict], dict, dict]:
    summary = json.loads((folder / "summary.json").read_text())
    inputs = json.loads((folder / "statepoint.json").read_text())["inputs"]
    return summary["stages"], summary["costs"], inputs


def _departure(stages, reference) -> tuple[float, float]:
    """The largest |de| / (1 + e) and |dK0 walls| over the stages, against the reference."""
    pairs = [(a, b) for a, b in zip(stages, reference) if "failed" not in a]
    strain = max((abs(a["void_ratio"] - b["void_ratio"]) / (1.0 + b["void_ratio"])
                  for a, b in pairs), default=float("nan"))
    k0 = max((abs(a["K0_walls"] - b["K0_walls"]) for a, b in pairs
              if a["K0_walls"] is not None and b["K0_walls"] is not None), default=float("nan"))
    return strain, k0


def _stage_alone(protocol, out_dir, say) -> list[dict]:
    """One stage run alone (a worker task): its stage rows, or one row that says why LAMMPS
    stopped (platelets pushed through each other is a result here, not a crash)."""
    from clayflow.campaigns.rate_check import _stages as run_stages
    from clayflow.errors import SimulationError

    try:
        return run_stages(protocol, out_dir, False, say)
    except SimulationError as error:
        return [{"failed": str(error).split(";")[0], "target_kPa": protocol.stresses_kPa[0]}]


def _per_stage(args, variants: dict, stresses: list[float]) -> dict:
    """Each stage k >= 1 alone from the state the S = 1 run's stage k - 1 ended in, once per
    variant (label -> OedometerStages field changes), in two one-rank workers: the rate
    check's design (clayflow.campaigns.rate_check), so the path of earlier stages is out of the
    comparison. Returns label -> [stage rows], stage 0 taken from the whole S = 1 run."""
    from dataclasses import replace

    from clayflow.campaigns.progress import run_in_workers
    from clayflow.protocols.assembly.oedometer import OedometerStages

    planned = args.out / "ob-ds-1"
    base = OedometerStages(source=str(planned), start_stage=0, stresses_kPa=(stresses[1],),
                           stage_max_steps=args.per_stage_max_steps, dump_every=0)
    tasks = {}
    for label, changes in variants.items():
        for k in range(1, len(stresses)):
            protocol = replace(base, start_stage=k - 1, stresses_kPa=(stresses[k],), n_steps=0,
                               **changes)
            tasks[(label, k)] = (_stage_alone, protocol,
                                 args.out / "per-stage" / _slug(label) / f"stage-{k}")
    found = run_in_workers("per stage", {f"{a} / {k}": t for (a, k), t in tasks.items()},
                           {f"{a} / {k}": 1 for (a, k) in tasks}, 2)
    return {label: [{**found[f"{label} / {k}"][0], "stage": k}
                    for k in range(1, len(stresses))] for label in variants}


def _slug(label: str) -> str:
    return "".join(c if c.isalnum() or c == "." else "-" for c in label).strip("-")


def _stage_table(rows, reference) -> list[str]:
    lines = ["| stage | kPa | steps | e | K0 walls | I (true rho) | I scaled | KE ratio | "
             "equilibrium | \\|de\\|/(1+e) vs S=1 | dK0 vs S=1 |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for x, r in zip(rows, reference):
        if "failed" in x:
            lines.append(f"| {x['stage']} | {x['target_kPa']:g} | failed: {x['failed']} "
                         "| | | | | | NO | | |")
            continue
        k0 = f"{x['K0_walls']:.3f}" if x["K0_walls"] is not None else "n/a"
        dk0 = (f"{x['K0_walls'] - r['K0_walls']:+.3f}"
               if x["K0_walls"] is not None and r["K0_walls"] is not None else "n/a")
        lines.append(f"| {x['stage']} | {x['target_kPa']:g} | {x['steps']} | "
                     f"{x['void_ratio']:.4f} | {k0} | {x['inertial_number']:.3g} | "
                     f"{x['inertial_number_scaled']:.3g} | {x['kinetic_ratio']:.2g} | "
                     f"{'yes' if x['equilibrium'] else 'NO'} | "
                     f"{abs(x['void_ratio'] - r['void_ratio']) / (1 + r['void_ratio']):.2e} | "
                     f"{dk0} |")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/density-scaling"))
    ap.add_argument("--scales", default="1,10,100", help="density scales S of the whole runs")
    ap.add_argument("--stage-max-steps", type=int, default=60000,
                    help="each stage's step limit in the whole runs (bounds the runtime)")
    ap.add_argument("--stage-scales", default="10,100",
                    help="density scales S of the stages run alone")
    ap.add_argument("--per-stage-max-steps", type=int, default=30000,
                    help="the step limit of each stage run alone (stages 1..)")
    ap.add_argument("--drag-kept", default="10",
                    help="density scales whose stages are also run alone with the damping "
                         "time x S, i.e. the drag coefficient of S = 1 ('' for none)")
    args = ap.parse_args()
    command = "python benchmarks/density_scaling.py " + " ".join(sys.argv[1:])
    print(command)
    header = machine_lines(command)
    for argv in BED:
        _run(argv, args.out)
    scales = [float(s) for s in args.scales.split(",")]
    if 1.0 not in scales:
        scales.insert(0, 1.0)
    common = ["assembly", "run", "oedometer", "--from", "ob-pre", "--stresses", STRESSES,
              "--stage-max-steps", str(args.stage_max_steps), "--dump-every", "0"]
    runs = {}  # label -> (folder, wall s)
    for s in scales:
        name = f"ob-ds-{s:g}"
        runs[f"S = {s:g}"] = (args.out / name,
                              _run(common + ["--density-scale", f"{s:g}", "--name", name], args.out))
    dt1 = json.loads((args.out / "ob-ds-1" / "statepoint.json").read_text())["inputs"]["plan"][
        "timestep_us"]
    name = "ob-ds-1-dt0.9"
    runs["S = 1, dt x 0.9"] = (args.out / name, _run(
        common + ["--timestep", f"{0.9 * dt1:.6g}", "--name", name], args.out))

    stresses = [float(x) for x in STRESSES.split(",")]
    variants = {"S = 1": {}, "S = 1, dt x 0.9": {"timestep_us": float(f"{0.9 * dt1:.6g}")}}
    variants.update({f"S = {float(s):g}": {"density_scale": float(s)}
                     for s in args.stage_scales.split(",") if s.strip()})
    variants.update({f"S = {float(s):g}, damping time x {float(s):g}": {
        "density_scale": float(s), "damping_time_us": DAMPING_TIME_US * float(s)}
        for s in args.drag_kept.split(",") if s.strip()})
    started = time.perf_counter()
    alone = _per_stage(args, variants, stresses)
    alone_wall = time.perf_counter() - started

    data = {label: _stages(folder) for label, (folder, _) in runs.items()}
    ref_stages, ref_costs, _ = data["S = 1"]
    lines = ["# Density (mass) scaling on the oedometer: S = 1, 10, 100 side by side", "",
             *header, "",
             "Bed: benchmarks/oedometer_rate.py's (30 platelets, D = 0.2 um, 2730 spheres, "
             "`walls` box, settled 3000 steps, pre-compressed at -0.2 /us to a lid stress of "
             f"2 kPa). Stages {STRESSES} kPa, defaults otherwise (I <= 0.01 with the TRUE "
             "density, tolerance 0.02, kinetic ratio 1e-4, 5 checks of 100 steps, damping "
             "time 0.005 us). `--density-scale S` multiplies every sphere's mass by S: the "
             "timestep grows by sqrt(S), the drag keeps its damping time (its coefficient "
             "grows by S), the lid rate caps keep the physical loading rate, so the inertial "
             "number with the scaled density (I scaled) is sqrt(S) x the planned one. "
             "`S = 1, dt x 0.9`: S = 1 at 0.9 x the planned timestep, the same physics on "
             "another path: the spread this bed has anyway. In-process, one rank; wall: the "
             "CLI command's (0 s: kept from an earlier run of this script).", "",
             f"## The whole schedule at each S (at most {args.stage_max_steps} steps a stage; "
             "run one after the other in this invocation)", "",
             "| run | timestep us | steps | steps / S=1 | loop s | loop / S=1 | ms/step | "
             "wall s | stages in eq. | max \\|de\\|/(1+e) vs S=1 | max \\|dK0\\| vs S=1 |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, (folder, wall) in runs.items():
        stages, costs, inputs = data[label]
        steps = sum(x["steps"] for x in stages)
        ref_steps = sum(x["steps"] for x in ref_stages)
        strain, k0 = _departure(stages, ref_stages)
        lines.append(f"| {label} | {inputs['plan']['timestep_us']:.4g} | {steps} | "
                     f"{steps / ref_steps:.3f} | {costs['loop_s']:.1f} | "
                     f"{costs['loop_s'] / ref_costs['loop_s']:.3f} | {costs['ms_per_step']:.3f} | "
                     f"{wall:.0f} | {sum(x['equilibrium'] for x in stages)} of {len(stages)} | "
                     f"{strain:.2e} | {k0:.3f} |")
    lines += ["", "Each stage inherits the bed the stage before left: after a stage 0 that "
              "ended elsewhere, every later stage is compared with another bed. The stages "
              "run alone (below) take the path out.", ""]
    for label in runs:
        lines += [f"### {label}", "", *_stage_table(data[label][0], ref_stages), ""]

    ref = alone["S = 1"]
    lines += [f"## Each stage alone from the S = 1 run's state (stages 1-{len(stresses) - 1}, "
              f"at most {args.per_stage_max_steps} steps; {alone_wall:.0f} s wall here in two "
              "workers, 0 s: kept from an earlier run of this script)", "",
              "Stage k (k >= 1) from the state the whole S = 1 run's stage k - 1 ended in "
              "(`start_stage`, as the rate check does), at each variant, against the same "
              "stage run alone at S = 1. `damping time x S`: the drag coefficient of S = 1.",
              "", "| variant | steps | steps / S=1 | loop s | loop / S=1 | stages in eq. | "
              "max \\|de\\|/(1+e) vs S=1 | max \\|dK0\\| vs S=1 | departs |",
              "|---|---|---|---|---|---|---|---|---|"]
    loops = {label: [None if "failed" in alone[label][k - 1] else _stages(
        args.out / "per-stage" / _slug(label) / f"stage-{k}")[1]["loop_s"]
        for k in range(1, len(stresses))] for label in variants}
    verdicts = {}
    for label, rows in alone.items():
        strain, k0 = _departure(rows, ref)
        failed = [x["stage"] for x in rows if "failed" in x]
        departs = bool(failed) or strain > STRAIN_DEPARTURE or k0 > K0_DEPARTURE
        verdicts[label] = (strain, k0, departs)
        steps = sum(x["steps"] for x in rows if "failed" not in x)
        ref_steps = sum(r["steps"] for x, r in zip(rows, ref) if "failed" not in x)
        loop = sum(t for t in loops[label] if t is not None)
        ref_loop = sum(t for t, u in zip(loops["S = 1"], loops[label]) if u is not None)
        lines.append(f"| {label} | {steps} | {steps / ref_steps:.3f} | "
                     f"{loop:.1f} | {loop / ref_loop:.3f} | "
                     f"{sum(x.get('equilibrium', 0) for x in rows)} of {len(rows)}"
                     + (f" (stage {', '.join(map(str, failed))} failed)" if failed else "")
                     + f" | {strain:.2e} | {k0:.3f} | "
                     f"{'yes' if departs and label != 'S = 1' else 'no'} |")
    lines += ["", "Steps and loop time count the stages that finished; steps / S=1 compares "
              "them with the same stages at S = 1. Loop times: the machine's load changed "
              "between runs (the same steps took 12.5 and 32.2 s): read the steps. "
              f"Departs: a stage failed, or a stage's |de| / (1 + e) above {STRAIN_DEPARTURE:g} or its K0 "
              f"(walls) off by more than {K0_DEPARTURE:g}, against S = 1 alone.", ""]
    for label, rows in alone.items():
        lines += [f"### {label}, stages alone", "", *_stage_table(rows, ref), ""]
    RESULTS.write_text("\n".join(lines) + "\n")
    print(RESULTS.read_text())


if __name__ == "__main__":
    main()
