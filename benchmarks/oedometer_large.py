"""The largest oedometer this machine runs in about an hour on 2 ranks, with its rate check.

A bed of ``--platelets`` platelets (D uniform in 0.2-0.4 um, the 200-platelet demo's
distribution), a ``walls`` box (side walls give K0), settled under gravity and seated by a
fast 1-D compression to ``--seat`` kPa, then oedometer stages (default 1, 2, 5, 10, 20, 50,
100 kPa loading, 50, 25, 12.5 unloading to an eighth of the peak, 25, 50, 100 reloading), each
held to the equilibrium criterion, with ``--rate-check`` (each stage again at half its lid
rate cap and gain, and at 0.98 x them, from the state the stage before ended in).
The edge-face and edge-edge laws get a contact core ``--edge-stiffness`` nN/um (default 94, 4x
the default law's: its edge pairs went through the table's inner end at 37-50 kPa). The stages
run on ``--np`` ranks; the reruns in max(2, ``--np``) one-rank workers. Writes
``benchmarks/results/oedometer_large.md``: per stage e, lid and floor stress, K0 from the
walls and from the virial, inertial number, steps, rate check, fabric; Cc, Cs, Cc/Cs; K0
against OCR; the cost.

    python benchmarks/oedometer_large.py --out /tmp/oedo60 --platelets 60 --np 2 --inertial-max 0.00125 --stage-max-steps 300000 --stresses 1,2,5,10,20,30,50,70,100,50,25,12.5,25,50,100

The committed results ran that command (docs/assembly.md, "The largest oedometer here", says
why 60 platelets, I 0.00125 and the smaller increments); results/
oedometer_large_200_default_laws.md is the 200-platelet run to 20 kPa with the default laws.
``--friction`` runs the same bed with Coulomb friction (mu_s 0.27, mu_p 0.2) from settling on,
into results/oedometer_large_friction.md:

    python benchmarks/oedometer_large.py --out /tmp/oedo60 --platelets 60 --np 2 --friction --stage-max-steps 300000 --stresses 1,2,5,10,20,30,50,70,100,50,25,12.5,25,50,100

Finished runs in ``--out`` with the same inputs are kept (the CLI resumes and keeps them).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path


from clayflow.campaigns.rate_check import RERUNS

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_lines, run_clayflow as _run  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results" / "oedometer_large.md"
STRESSES = "1,2,5,10,20,50,100,50,25,12.5,25,50,100"
#: --friction: the sphere friction calibrated for mu_p = 0.2 (default law, plugin,
#: benchmarks/results/friction_realisations.md), in settling, seating and the oedometer
MU_S = 0.27
FRICTION = ["--tangential", "coulomb", "--mu-s", f"{MU_S:g}", "--tangential-backend", "plugin"]


def _fmt(value, spec=".3f") -> str:
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) \
        else format(value, spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/oedometer-large"))
    ap.add_argument("--platelets", type=int, default=200)
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--settle-steps", type=int, default=20000)
    ap.add_argument("--seat", type=float, default=0.5, help="seating lid stress, kPa")
    ap.add_argument("--stage-max-steps", type=int, default=60000)
    ap.add_argument("--stresses", default=STRESSES)
    ap.add_argument("--wall-epsilon", default="150",
                    help="the oedometer's walls, fJ/um^2: at the default 50 a sphere went through "
                         "a side wall as the 100 kPa stage began (200 platelets)")
    ap.add_argument("--edge-stiffness", default="94",
                    help="contact stiffness of the edge-face and edge-edge laws, nN/um (4x the "
                         "default law's 23.47: its edge pairs went through the table's end at "
                         "37-50 kPa); 'default' keeps the default laws")
    ap.add_argument("--inertial-max", default=None,
                    help="the stages' inertial-number bound (default: the oedometer's)")
    ap.add_argument("--friction", action="store_true",
                    help=f"Coulomb friction mu_s {MU_S:g} (mu_p 0.2) on every pair, plugin "
                         "backend, from settling on (run folders and results file of their own)")
    ap.add_argument("--results", type=Path, default=None,
                    help="results file (default results/oedometer_large.md, with --friction "
                         "results/oedometer_large_friction.md)")
    args = ap.parse_args()
    friction = FRICTION if args.friction else []
    bed = _bed_name(args)
    results = args.results or (RESULTS.with_name("oedometer_large_friction.md") if args.friction
                               else RESULTS)
    command = "python benchmarks/oedometer_large.py " + " ".join(sys.argv[1:])
    header = machine_lines(command)
    np_ = ["--np", str(args.np)]
    walls = {}
    walls["build"] = _run(["assembly", "build", "--platelets", str(args.platelets),
                           "--box", "walls", "--aspect", "1,1,2", "--solids-fraction", "0.05",
                           "--seed", "7", "--name", "bed"], args.out)
    walls["settle"] = _run(["assembly", "run", "settle", "--from", "bed", "--steps",
                            str(args.settle_steps), *friction, "--name", f"{bed}-settled", *np_],
                           args.out)
    walls["seat"] = _run(["assembly", "run", "compress-1d", "--from", f"{bed}-settled",
                          "--strain-rate", "-0.1", "--steps", "25000", "--stop-stress",
                          str(args.seat), *friction, "--name", f"{bed}-seated", *np_], args.out)
    edges = [] if args.edge_stiffness == "default" else [
        f"--{pair}-param=contact_stiffness_nN_per_um={args.edge_stiffness}"
        for pair in ("edge-face", "edge-edge")]
    walls["oedometer + rate check"] = _run(
        ["assembly", "run", "oedometer", "--from", f"{bed}-seated", "--stresses", args.stresses,
         "--stage-max-steps", str(args.stage_max_steps), "--wall-epsilon", args.wall_epsilon,
         *edges, *friction,
         *([] if args.inertial_max is None else ["--inertial-max", args.inertial_max]),
         "--rate-check", "--name", _oedometer_name(args), *np_], args.out)
    folder = args.out / _oedometer_name(args)
    summary = json.loads((folder / "rate_check.json").read_text())
    planned = folder / "rate-1"
    analysis = json.loads((planned / "summary.json").read_text())
    assembly = json.loads((planned / "deck" / "assembly.json").read_text())
    statepoint = json.loads((planned / "statepoint.json").read_text())
    plan = statepoint["inputs"]["plan"]
    lines = ["# The largest oedometer here in about an hour: "
             f"{assembly['n_platelets']} platelets, {args.np} ranks", "", *header, ""]
    lines += _bed_lines(assembly, plan, args)
    lines += _stage_lines(analysis["stages"], summary)
    lines += _index_lines(analysis["oedometer"])
    lines += _cost_lines(walls, analysis, assembly, args)
    results.write_text("\n".join(lines) + "\n")
    print(results.read_text())


def _bed_name(args) -> str:
    """The settled and seated beds' name stem (the build is shared)."""
    return "fbed" if args.friction else "bed"


def _oedometer_name(args) -> str:
    edge = "" if args.edge_stiffness == "default" else "-edge" + args.edge_stiffness
    rate = "" if args.inertial_max is None else "-I" + args.inertial_max
    mu = f"-mu{MU_S:g}" if args.friction else ""
    return "oedometer-eps" + args.wall_epsilon + edge + rate + mu


def _bed_lines(assembly, plan, args) -> list[str]:
    d = assembly["diameter_um_min_mean_max"]
    kind = (f"default laws with Coulomb friction mu_s {MU_S:g} (plugin) from settling on"
            if args.friction else "frictionless default laws")
    laws = (kind if args.edge_stiffness == "default" else
            f"{kind}, but the edge-face and edge-edge contact cores, of stiffness "
            f"{args.edge_stiffness} nN/um")
    return [f"Bed: {assembly['n_platelets']} platelets, {assembly['n_spheres']} spheres, D "
            f"{d[0]:.3f}/{d[1]:.3f}/{d[2]:.3f} um (min/mean/max), `walls` box, {laws}; settled {args.settle_steps} steps, seated at -0.1 /us to a lid "
            f"stress of {args.seat:g} kPa; stages {args.stresses} kPa, at most "
            f"{args.stage_max_steps} steps each; walls epsilon {args.wall_epsilon} fJ/um^2; "
            f"timestep {plan['timestep_us']:.4g} us; "
            "defaults otherwise (tolerance 0.02, kinetic ratio 1e-4, the lid's mean rate "
            "over the checks below I = 1e-4, 5 checks of 100 steps), inertial number <= "
            f"{args.inertial_max or 0.005}. Rate check: each stage rerun alone at half its cap and "
            "gain, and alone at 0.98 x them (the near rate), from the planned run's state at the "
            "end of the stage before; passes when all three are in equilibrium and the rate "
            "effect |e_half - e_near| / (1 + e_near) <= 0.005, unresolved when the near-rate "
            "difference |e_near - e| / (1 + e) is above 0.005 too.", ""]


def _stage_lines(stages, summary) -> list[str]:
    checks = summary["rows"]
    lines = ["## Stages (the planned run)", "",
             "| stage | branch | kPa | OCR | e | lid | floor | K0 walls | K0 virial | I | steps "
             "| eq. | rate effect | near-rate difference | rate check | FF / EF / EE | Z | S_z "
             "| stacked |", "|" + "---|" * 19]
    for s, c in zip(stages, checks):
        lines.append(
            f"| {s['stage']} | {s['branch']} | {s['target_kPa']:g} | {s['OCR']:.2g} | "
            f"{s['void_ratio']:.4f} | {s['lid_stress_kPa']:.3g} | {s['floor_stress_kPa']:.3g} | "
            f"{_fmt(s['K0_walls'])} | {_fmt(s['K0_virial'])} | {s['inertial_number']:.2g} | "
            f"{s['steps']} | {'yes' if s['equilibrium'] else 'NO'} | "
            f"{c['rate_effect']:.1e} | {c['near_rate_difference']:.1e} | {c['verdict']} | "
            f"{_fmt(s.get('fraction_FF'), '.2f')} / {_fmt(s.get('fraction_EF'), '.2f')} / "
            f"{_fmt(s.get('fraction_EE'), '.2f')} | {_fmt(s.get('coordination'), '.2f')} | "
            f"{_fmt(s.get('S_z'), '.3f')} | {_fmt(s.get('stacked_fraction'), '.2f')} |")
    n, failed, unresolved = (len(checks), len(summary["failing_stages"]),
                             len(summary["unresolved_stages"]))
    return lines + ["", f"Rate check: {n - failed - unresolved} of {n} stages passed, "
                    f"{unresolved} unresolved (the near-rate difference above 0.005 too), "
                    f"{failed} failed; {n - len(summary['unstable_stages'])} of {n} hold "
                    "within 0.005 at the near rate.", ""]


def _index_lines(analysis) -> list[str]:
    idx = {k: analysis.get(k) for k in ("Cc", "Cs", "Cc_over_Cs", "K0")}
    cc, cs = idx["Cc"], idx["Cs"]
    lines = ["## Indices", ""]
    lines.append(f"- Cc {_fmt(cc and cc['index'])} (stages {cc and cc['stages']}), Cs "
                 f"{_fmt(cs and cs['index'])} (stages {cs and cs['stages']}), Cc/Cs "
                 f"{_fmt(idx['Cc_over_Cs'], '.2f')}")
    lines.append(f"- K0: {json.dumps(idx['K0'])}")
    return lines + [""]


def _case_wall(folder: Path) -> float | None:
    """The LAMMPS wall time a run folder recorded for its cases (s; None: none recorded)."""
    try:
        walls = json.loads((folder / "status.json").read_text()).get("case_wall_s", {})
    except OSError:
        return None
    return sum(walls.values()) if walls else None


def _per_rank(analysis) -> str:
    """min-max spheres per rank (one rank: its count)."""
    counts = analysis["costs"].get("atoms_per_rank")
    return f"{counts['min']}-{counts['max']}" if counts else "all on one"


def _cost_lines(walls, analysis, assembly, args) -> list[str]:
    out, name = args.out, _oedometer_name(args)
    reruns = {kind: [_case_wall(h) for h in sorted((out / name / kind).glob("stage-*"))]
              for kind in RERUNS}
    steps = sum(s["steps"] for s in analysis["stages"])
    lines = ["## Cost", "", "LAMMPS wall time of each run as its run folder recorded it (s; a "
             "kept run keeps its first time), and this invocation's wall time (s).", "",
             "| part | run folders (s) | this invocation (s) |", "|---|---|---|"]
    bed = _bed_name(args)
    for part, folder in (("build", "bed"), ("settle", f"{bed}-settled"), ("seat", f"{bed}-seated"),
                         (f"oedometer, planned stages ({args.np} ranks)", f"{name}/rate-1")):
        lines.append(f"| {part} | {_fmt(_case_wall(out / folder), '.0f')} | "
                     f"{format(walls[part], '.0f') if part in walls else ''} |")
    for kind, rate in RERUNS.items():
        done = [h for h in reruns[kind] if h is not None]
        lines.append(f"| rate check, {len(reruns[kind])} stages at {rate:g} x the rates (one "
                     "rank each, 2 at a time) | "
                     f"{sum(done):.0f} in all ({len(done)} recorded; a failed stage records "
                     "none) | |")
    lines += [f"| oedometer + rate check | | {walls['oedometer + rate check']:.0f} |", "",
              f"- the planned stages took {steps} steps in all "
              f"({steps * assembly['n_spheres']:.3g} sphere-steps); LAMMPS's loop: "
              f"{analysis['costs']['ms_per_step']:.2f} ms per step, "
              f"{analysis['costs']['ns_per_sphere_step']:.0f} ns per sphere-step on "
              f"{analysis['costs']['procs']} ranks, spheres per rank {_per_rank(analysis)}, "
              f"breakdown (ms per step, average rank) {json.dumps(analysis['costs']['breakdown']['ms_per_step_avg'])}",
              ""]
    return lines


if __name__ == "__main__":
    main()
