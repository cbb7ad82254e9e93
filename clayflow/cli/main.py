"""The ``clayflow`` command line: a thin layer over the Python API.

Exit codes: 0 done; 2 bad input or an unusable run folder (nothing run, one-line error);
3 LAMMPS or the simulation failed (what was measured is kept); 4 a calibration ran but did
not reach its target (every iterate is kept); 130 interrupted.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from clayflow.cli import options
from clayflow.errors import CalibrationError, ClayflowError, ParameterError, SimulationError
from clayflow.present.report import headline_lines
from clayflow.protocols.runner import run as run_protocol

EXIT_BAD_INPUT, EXIT_SIMULATION, EXIT_CALIBRATION, EXIT_INTERRUPTED = 2, 3, 4, 130


# ---------------------------------------------------------------- commands

def cmd_platelet(args):
    from clayflow.geometry import PlateletSpec, build_platelet
    from clayflow.scenes import write_single_platelet

    spec = PlateletSpec(diameter_um=args.diameter, thickness_um=args.thickness,
                        spacing_um=args.spacing, jitter=0.0 if args.lattice else args.jitter,
                        arrangement=args.arrangement, seed=args.seed, rotation_deg=args.rotation)
    platelet = build_platelet(spec)
    path = write_single_platelet(platelet, args.out)
    print(f"{path}: {platelet.n_spheres} spheres ({platelet.n_edge} edge, type 2), "
          f"mass {spec.mass_pg:.6g} pg ({platelet.sphere_mass_pg:.4g} pg each), "
          f"area {spec.area_um2:.6g} um^2")


def cmd_law(args):
    from clayflow.laws import check_table, tabulate, write_table
    from clayflow.present.figures import law_figure
    from clayflow.protocols.pair.table_check import lammps_table_forces

    if args.list:
        from clayflow.laws.library import entries

        for name, entry in entries().items():
            print(f"{name:28s} {entry['interaction']:10s} {entry['description']}")
        return
    law = options.law(args)
    r_min = args.r_min if args.r_min is not None else 0.5 * args.thickness
    table = tabulate(law, r_min, args.points)
    check = check_table(law, table)
    out = Path(args.out)
    write_table(table, out, header=f"law: {law.to_dict() if law.name != 'tabulated' else law.source}")
    print(f"{out}: {law.name}, r {table.r_min_um:g}..{table.cutoff_um:g} um, {table.n_points} points")
    print(f"  energy/force consistency {check.consistency_error:.2e}, "
          f"interpolation error (numpy, bin midpoints) {check.interpolation_error:.2e} of max |F| "
          f"= {check.max_force_nN:.4g} nN")
    if not args.no_lammps:
        import numpy as np

        r = np.linspace(table.r_min_um, table.cutoff_um, 4 * table.n_points + 1)[1:-1]
        f_lammps = lammps_table_forces(table, out, r)
        err = float(np.abs(f_lammps - law.force(r)).max() / check.max_force_nN)
        print(f"  LAMMPS pair_write vs analytic law: max error {err:.2e} of max |F|")
        if args.figure:
            law_figure(law, r_min, args.figure, pair_write=(r[::8], f_lammps[::8]))
            print(f"  figure: {args.figure}")


def cmd_approach(args):
    protocol = options.approach(args)
    run_dir = options.run_dir(args)
    result = run_protocol(protocol, run_dir, overwrite=args.overwrite)
    print("\n".join(headline_lines(result.analysis, run_dir)))


def cmd_deck(args):
    from clayflow.protocols.runner import write_deck_only

    protocol = DECK_BUILDERS[args.protocol](args)
    out = Path(args.out)
    folder = write_deck_only(protocol, out, args.overwrite)
    print(f"deck written to {folder.deck}: run it there with  lmp -in in.{protocol.kind}.lmp  "
          f"(outputs go to {folder.raw}); then  clayflow analyze {out}")
    choice = protocol.resolved().get("backend")
    if choice and choice["backend"] == "plugin":
        print(f"tangential backend: the clayflow/table plugin, built for this LAMMPS, in "
              f"{folder.deck / 'plugin'} (another LAMMPS: rebuild it with plugin/build.sh, then "
              "add  -var plugin plugin/clayflow_table.so)")


def cmd_shear(args):
    protocol = options.shear(args)
    run_dir = options.run_dir(args)
    result = run_protocol(protocol, run_dir, overwrite=args.overwrite)
    print(f"tangential backend: {protocol.backend.backend} ({protocol.backend.reason})")
    print("\n".join(headline_lines(result.analysis, run_dir)))


def cmd_calibrate(args):
    from clayflow.campaigns.calibrate import calibrate_friction

    base = options.shear(args)
    out = options.run_dir(args)
    result = calibrate_friction(base, args.target_mu, out, bracket=args.bracket,
                                tolerance=args.tolerance, progress=print,
                                target_strength_nN=args.target_strength,
                                strength_tolerance_nN=args.strength_tolerance,
                                overwrite=args.overwrite)
    offset = f", F_s0 = {result.offset_nN:.4g} nN" if args.target_strength is not None else ""
    strength = (f", strength at zero load {result.strength_nN:.4g} nN (target "
                f"{args.target_strength})" if args.target_strength is not None else "")
    print(f"mu_s = {result.mu_s:.4f}{offset} gives mu_p = {result.mu_p:.4f} +- "
          f"{result.mu_p_std_error:.4f} (target {args.target_mu}; ratio mu_p/mu_s = "
          f"{result.mu_p / result.mu_s:.3f}){strength}; iterates in {out / 'calibration.csv'}")


def cmd_calibrate_normal(args):
    from clayflow.campaigns.calibrate.normal import calibrate_normal

    base = options.approach(args)
    target = _target(args, base)
    out = options.run_dir(args)
    result = calibrate_normal(base, target, out, tolerance=args.tolerance,
                              max_iterations=args.max_iterations, progress=print,
                              overwrite=args.overwrite)
    best = result.best
    print(f"{result.message}: error {best['error_max']:.3g} of max |F| (first guess "
          f"{result.iterations[0]['error_max']:.3g}), spread across cases {best['spread']:.3g}")
    print(f"sphere law ({', '.join(result.pairs)}): {result.law_csv}  (use --law {result.law_csv}"
          + "; a tangential law on it needs the plugin backend)")


def _target(args, base):
    """The target platelet law of ``calibrate normal``: a shape, DLVO or a CSV file."""
    from clayflow.laws.targets import target_from_option
    from clayflow.scenes import interaction_area_um2

    return target_from_option(args.target, base.interaction, dict(args.target_param),
                              interaction_area_um2(base.interaction, base.small),
                              base.thickness_um)


def cmd_tangential_check(args):
    from clayflow.protocols.pair.two_spheres import TwoSphereCheck

    check = TwoSphereCheck(law=options.law(args), tangential=options.tangential(args),
                           tangential_backend=args.tangential_backend,
                           distances_um=args.distances or TwoSphereCheck().distances_um)
    run = run_protocol(check, Path(args.out), overwrite=args.overwrite)
    print(f"backend: {check.backend.backend} ({check.backend.reason})")
    print("r (um)   F_N paper (nN)  F_s paper  F_s LAMMPS  (at the end of the slide)  max dev (nN)")
    for r in check.compare_all(run.analysis).values():
        print(f"{r['distance_um']:.4f}  {r['paper_normal_force_nN']:+.4e}  "
              f"{r['paper_final_tangential_nN']:+.4e}  {r['measured_final_tangential_nN']:+.4e}"
              f"  {r['max_deviation_nN']:.2e}")


def cmd_analyze(args):
    from clayflow.present.report import headline_lines
    from clayflow.protocols.runner import analyse

    analysis = analyse(args.run_dir)
    print("\n".join(headline_lines(analysis, args.run_dir)))


def cmd_tradeoff(args):
    from clayflow.campaigns.tradeoff.charts import repeatability_map, tradeoff_chart

    base = options.approach(args)
    out = options.run_dir(args)
    if args.repeatability:
        summary = repeatability_map(base, out, progress=print, overwrite=args.overwrite)
        for row in summary["points"]:
            print(f"{row['arrangement']:12s} jitter {row['jitter']:<4g} width x{row['law_width']:g}: "
                  f"attraction spread {row['spread_attraction']:.3g}")
    else:
        summary = tradeoff_chart(base, out, tolerance=args.tolerance, progress=print,
                                 overwrite=args.overwrite)
        best = summary["cheapest_within_tolerance"]
        print(f"Pareto front: {', '.join(summary['pareto_front'])}")
        if best:
            print(f"cheapest within {args.tolerance:g}: {best['label']} ({best['wall_s']:.2f} s, "
                  f"error {best['curve_error']:.3g}; reference {summary['reference']['wall_s']:.1f} s)")
        else:
            print(f"no setting is within {args.tolerance:g} of the reference")
    print(f"report: {out / 'report.md'}")


def cmd_stability(args):
    from clayflow.campaigns.tradeoff.charts import stability_map
    from clayflow.campaigns.tradeoff.stability import small_load_scene, small_strain_scenes

    out = options.run_dir(args)
    summary = stability_map(small_load_scene(), small_strain_scenes(), out, progress=print,
                            overwrite=args.overwrite)
    for k, m in summary["timestep"].items():
        print(f"contact stiffness {k} nN/um: predicted critical dt {m['predicted_critical_us']:.3g} us; "
              f"runs fail between {m['largest_stable']:.3g} and {m['smallest_failing']:.3g} of it")
    print(f"report: {out / 'report.md'}")


def cmd_reproduce(args):
    from clayflow.campaigns.study import quick_protocols, reproduce

    if args.no_shear and args.no_approach:
        raise ParameterError("--no-shear with --no-approach", True, "at most one of them")
    approach, shear = quick_protocols() if args.quick else (None, None)
    summary = reproduce(Path(args.out), approach=approach, shear=shear, jobs=args.jobs,
                        with_shear=not args.no_shear, with_approach=not args.no_approach,
                        with_methods=not args.no_methods, paper=args.paper_settings,
                        overwrite=args.overwrite)
    for name, across in summary.get("approach", {}).get("arrangements", {}).items():
        z, a = across["zero_force_separation_um"], across["peak_attraction_nN"]
        print(f"{name:12s} zero-force h {z['mean']:.5f} um (spread {z['spread']:.2e}), "
              f"peak attraction {a['mean']:.4g} nN (spread {a['spread']:.3g}, CV {a['cv']:.3f})")
    for name, verdict in summary.get("approach", {}).get("verdicts", {}).items():
        print(f"{name}: {verdict['text']}")
    if "shear" in summary:
        for name, e in summary["shear"]["envelopes"].items():
            print(f"shear, {name}: mu_p = {e['mu_p']:.4f} +- {e['mu_p_std_error']:.4f}, "
                  f"strength at zero load {e['intercept_nN']:.4g} nN")
        print(summary["shear"]["text"])
    if "methods" in summary:
        best = summary["methods"]["tradeoff"]["cheapest_within_tolerance"]
        if best:
            print(f"tradeoff: cheapest within {summary['methods']['tradeoff']['tolerance']:g}: "
                  f"{best['label']} ({best['wall_s']:.2f} s)")
        for k, m in summary["methods"]["stability"]["timestep"].items():
            print(f"stability: contact stiffness {k} nN/um fails between {m['largest_stable']:.3g} "
                  f"and {m['smallest_failing']:.3g} of the predicted critical timestep")
    print(f"report: {Path(args.out) / 'report.md'}  ({summary['wall_time_s']:.0f} s)")


#: the options and the protocol each two-platelet kind's deck command builds
DECK_OPTIONS = {"approach": options.add_approach_args, "shear": options.add_shear_args}
DECK_BUILDERS = {"approach": options.approach, "shear": options.shear}
#: table points of ``clayflow law``
LAW_TABLE_POINTS = 4000


def build_parser() -> argparse.ArgumentParser:
    from clayflow.geometry import PlateletSpec
    from clayflow.protocols.pair.approach import ApproachProtocol
    from clayflow.protocols.pair.two_spheres import TwoSphereCheck
    from clayflow.protocols.registry import group

    parser = argparse.ArgumentParser(prog="clayflow", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("platelet", help="write one platelet as a LAMMPS data file")
    options.add_geometry_args(p)
    big = options.default(ApproachProtocol, "big")  # the paper's large platelet
    options.add_platelet_args(p, "", big.diameter_um, big.seed)
    p.add_argument("--rotation", type=float, default=0.0, help="rotation about the normal, deg")
    p.add_argument("--out", default="platelet.data", help="data file to write (default platelet.data)")
    p.set_defaults(func=cmd_platelet)

    p = sub.add_parser("law", aliases=["potential"], help="tabulate and check a sphere law")
    options.add_law_args(p, pairs=False)
    p.add_argument("--list", action="store_true", help="list the library of known-good laws")
    p.add_argument("--thickness", type=float, default=options.default(PlateletSpec, "thickness_um"),
                   help="sphere diameter = platelet thickness, um (the table starts at half of "
                        "it; default the platelet's)")
    p.add_argument("--r-min", type=float, default=None, help="table start, um (default thickness/2)")
    p.add_argument("--points", type=int, default=LAW_TABLE_POINTS,
                   help=f"table points (default {LAW_TABLE_POINTS})")
    p.add_argument("--out", default="law.table", help="table file to write (default law.table)")
    p.add_argument("--figure", default=None, help="also plot the law (PNG path; default none)")
    p.add_argument("--no-lammps", action="store_true",
                   help="skip the check against LAMMPS's own pair_write (default: check)")
    p.set_defaults(func=cmd_law)

    p = sub.add_parser("approach", help="run the approach protocol at several rotations")
    options.add_approach_args(p)
    options.add_run_folder_args(p, "approach")
    p.set_defaults(func=cmd_approach)

    p = sub.add_parser("deck", help="write a standalone deck without running it")
    deck_sub = p.add_subparsers(dest="protocol", required=True)
    for name, kind in group("pair").items():
        q = deck_sub.add_parser(name, help=f"the {name} protocol deck")
        DECK_OPTIONS[name](q)
        q.add_argument("--out", default=f"runs/{name}-deck",
                       help=f"run folder to write (default runs/{name}-deck)")
        q.add_argument("--overwrite", action="store_true",
                       help="replace a run folder holding other inputs")
        q.set_defaults(func=cmd_deck)

    p = sub.add_parser("shear", help="run the shear protocol at several normal loads")
    options.add_shear_args(p)
    options.add_run_folder_args(p, "shear")
    p.set_defaults(func=cmd_shear)

    p = sub.add_parser("calibrate", help="calibrate sphere laws by inversion")
    cal_sub = p.add_subparsers(dest="target", required=True)
    q = cal_sub.add_parser("friction", help="find the sphere mu_s giving a target platelet mu_p")
    options.add_shear_args(q)
    q.add_argument("--target-mu", type=float, required=True,
                   help="target platelet friction coefficient mu_p (required)")
    q.add_argument("--bracket", type=options.floats, default=(0.05, 0.5), metavar="LOW,HIGH",
                   help="mu_s bracket to search (default 0.05,0.5)")
    q.add_argument("--tolerance", type=float, default=0.005,
                   help="accepted |mu_p - target| (default 0.005)")
    q.add_argument("--target-strength", type=float, default=None, metavar="NN",
                   help="also calibrate the offset F_s0 for this strength at zero load, nN "
                        "(the envelope's intercept; needs the plugin backend)")
    q.add_argument("--strength-tolerance", type=float, default=None, metavar="NN",
                   help="accepted |strength - target|, nN (default 2 %% of the target)")
    options.add_run_folder_args(q, "calibrate-friction")
    q.set_defaults(func=cmd_calibrate)

    q = cal_sub.add_parser("normal", help="find the sphere law giving a target platelet law "
                                          "(face-face, edge-face or edge-edge)")
    options.add_approach_args(q)
    q.add_argument("--target", default="shape",
                   help="shape (the Fig. 5b family), dlvo, or a CSV file of h_um and force_nN "
                        "(or pressure_nN_per_um2)")
    q.add_argument("--target-param", type=options.param, action="append", default=[],
                   metavar="NAME=VALUE",
                   help="target parameter, e.g. attraction_nN=30 (shape) or debye_length_um=0.005, "
                        "hamaker_J=2e-20, potential_mV=-40 (dlvo)")
    q.add_argument("--tolerance", type=float, default=0.005,
                   help="accepted max |mean - target| / max |target| outside contact "
                        "(default 0.005)")
    q.add_argument("--max-iterations", type=int, default=6,
                   help="refinements after the continuum first guess (default 6)")
    options.add_run_folder_args(q, "calibrate-normal")
    q.set_defaults(func=cmd_calibrate_normal)

    p = sub.add_parser("tangential-check", help="two-sphere test of the tangential law on LAMMPS")
    options.add_law_args(p, pairs=False)
    options.add_tangential_args(p)
    p.add_argument("--distances", type=options.floats, default=None,
                   help="centre distances, um, comma-separated (default "
                        + ",".join(f"{d:g}" for d in TwoSphereCheck().distances_um) + ")")
    p.add_argument("--out", default="runs/tangential-check",
                   help="run folder to write (default runs/tangential-check)")
    p.add_argument("--overwrite", action="store_true", help="replace a run folder holding other inputs")
    p.set_defaults(func=cmd_tangential_check)

    p = sub.add_parser("analyze", aliases=["analyse"],
                       help="recompute curves, metrics, figures from a run's raw outputs")
    p.add_argument("run_dir", help="a run folder (any protocol)")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("tradeoff", help="chart error against cost of the approach's method knobs "
                                        "(Pareto front), or the repeatability map")
    options.add_approach_args(p)
    p.set_defaults(rotations=(0.0, 30.0))
    p.add_argument("--tolerance", type=float, default=0.01,
                   help="accepted curve error against the slow reference (relative; default 0.01)")
    p.add_argument("--repeatability", action="store_true",
                   help="instead: spread across rotations over arrangement x law width "
                        "(default: the tradeoff chart)")
    options.add_run_folder_args(p, "tradeoff")
    p.set_defaults(func=cmd_tradeoff)

    p = sub.add_parser("stability", help="map where methods fail: timestep x contact stiffness, "
                                         "drive speed, load ramp rate (small built-in scenes)")
    options.add_run_folder_args(p, "stability")
    p.set_defaults(func=cmd_stability)

    p = sub.add_parser("reproduce", help="the paper study: approach (Fig. 5), shear and friction "
                                         "(Fig. 6b, 8)")
    p.add_argument("--out", default="runs/reproduce",
                   help="the study's folder (default runs/reproduce)")
    p.add_argument("--quick", action="store_true",
                   help="small platelets (about 1 min; default: the paper's scene)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--no-shear", action="store_true", help="without the shear part (default: with)")
    p.add_argument("--no-approach", action="store_true",
                   help="without the approach part (default: with)")
    p.add_argument("--no-methods", action="store_true",
                   help="without the tradeoff chart and the stability map (default: with)")
    p.add_argument("--paper-settings", action="store_true",
                   help="the paper-faithful dynamic settings (20 000 steps of 1e-4 us, whole "
                        "platelets) instead of the recommended plan (default: the plan)")
    p.add_argument("--overwrite", action="store_true",
                   help="rerun everything (default: resume, keeping finished runs)")
    p.set_defaults(func=cmd_reproduce)

    from clayflow.cli.assembly import add_assembly_commands

    add_assembly_commands(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        args.func(args)
    except SimulationError as exc:
        print(f"clayflow: simulation failed: {exc}", file=sys.stderr)
        return EXIT_SIMULATION
    except CalibrationError as exc:
        print(f"clayflow: calibration did not reach its target: {exc}", file=sys.stderr)
        return EXIT_CALIBRATION
    except ClayflowError as exc:
        print(f"clayflow: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("clayflow: interrupted; what was measured is kept, rerun the same command to resume",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


if __name__ == "__main__":
    sys.exit(main())
