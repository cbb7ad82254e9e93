"""``clayflow tradeoff``, ``stability`` and ``reproduce``: speed against accuracy, where methods
fail, the paper study."""

from __future__ import annotations

from pathlib import Path

from clayflow.cli import options
from clayflow.errors import ParameterError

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


def add_commands(sub) -> None:
    """Add this group's subcommands to the ``clayflow`` parser."""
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
