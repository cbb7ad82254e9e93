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

from .errors import CalibrationError, ClayflowError, ParameterError, SimulationError

EXIT_BAD_INPUT, EXIT_SIMULATION, EXIT_CALIBRATION, EXIT_INTERRUPTED = 2, 3, 4, 130


def _default(cls, name: str):
    """The default of a dataclass field, so the CLI never repeats (and drifts from) the API's."""
    f = cls.__dataclass_fields__[name]
    return f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default


def _floats(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def _param(text: str) -> tuple[str, float]:
    name, _, value = text.partition("=")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME=NUMBER, got {text!r}") from None


def _add_platelet_args(p, prefix, diameter, seed):
    dest = prefix.replace("-", "_")
    p.add_argument(f"--{prefix}diameter", dest=f"{dest}diameter", type=float, default=diameter,
                   help=f"maximum (vertex-to-vertex) diameter, um (default {diameter})")
    p.add_argument(f"--{prefix}seed", dest=f"{dest}seed", type=int, default=seed,
                   help=f"jitter seed (default {seed})")


def _add_geometry_args(p):
    from .geometry import PlateletSpec

    p.add_argument("--thickness", type=float, default=_default(PlateletSpec, "thickness_um"),
                   help="thickness = sphere diameter, um")
    p.add_argument("--spacing", type=float, default=_default(PlateletSpec, "spacing_um"),
                   help="lattice spacing l, um")
    p.add_argument("--jitter", type=float, default=_default(PlateletSpec, "jitter"),
                   help="jitter as a fraction of the spacing, in [0, 1] (paper 0.4)")
    p.add_argument("--lattice", action="store_true", help="regular lattice (same as --jitter 0)")
    p.add_argument("--arrangement", choices=("jitter", "poisson-disk"),
                   default=_default(PlateletSpec, "arrangement"),
                   help="jitter: the lattice with uniform jitter (paper); poisson-disk: face "
                        "spheres placed at random (no lattice order, same density), straight rims")


def _add_law_args(p, pairs: bool = True):
    p.add_argument("--law", default="barrier-well",
                   help="face-face law (and every pair without its own): a family "
                        "(barrier-well, linear-spring), a library law (clayflow law --list) or "
                        "a CSV file with columns r_um, force_nN")
    p.add_argument("--param", type=_param, action="append", default=[], metavar="NAME=VALUE",
                   help="law parameter, e.g. --param well_depth_nN=0.012 (repeatable)")
    if pairs:
        p.add_argument("--edge-face-law", default=None,
                       help="law between edge and face spheres (family, library law or CSV)")
        p.add_argument("--edge-edge-law", default=None,
                       help="law between edge spheres (family, library law or CSV)")


def _named_law(text: str, params: dict | None = None, option: str = "--law"):
    from .laws import TabulatedLaw, make_law
    from .laws.library import entries, load

    if text.lower().endswith(".csv"):
        if not Path(text).is_file():
            raise ParameterError(option, text, "a law family, a library law or an existing CSV file")
        return TabulatedLaw.from_csv(text)
    if text in entries():
        return load(text)
    return make_law(text, **(params or {}))


def _law(args):
    return _named_law(args.law, dict(args.param))


def _pair_laws(args) -> dict:
    """edge_face_law / edge_edge_law keyword arguments from the command line."""
    return {key: _named_law(getattr(args, key), option="--" + key.replace("_", "-"))
            for key in ("edge_face_law", "edge_edge_law") if getattr(args, key, None)}


def _add_scene_args(p, protocol_cls):
    """Two platelets (shared geometry, own diameters and seeds) and the normal law."""
    _add_geometry_args(p)
    for name in ("big", "small"):
        spec = _default(protocol_cls, name)
        _add_platelet_args(p, f"{name}-", spec.diameter_um, spec.seed)
    _add_law_args(p)


def _platelets(args):
    from .geometry import PlateletSpec

    common = dict(thickness_um=args.thickness, spacing_um=args.spacing,
                  jitter=0.0 if args.lattice else args.jitter, arrangement=args.arrangement)
    return (PlateletSpec(diameter_um=args.big_diameter, seed=args.big_seed, **common),
            PlateletSpec(diameter_um=args.small_diameter, seed=args.small_seed, **common))


def _add_approach_args(p):
    from .protocols.approach import CONTROLS, METHODS, ApproachProtocol as A
    from .scenes import INTERACTIONS

    _add_scene_args(p, A)
    p.add_argument("--interaction", choices=INTERACTIONS, default=_default(A, "interaction"),
                   help="which parts approach: faces (the paper's), an edge onto a face, two edges")
    p.add_argument("--rotations", type=_floats, default=None,
                   help="rotations about the approach axis, deg, comma-separated (default "
                        "0,15,...,165; edge-edge: the cross angle, 0 coplanar, 90 crossed)")
    p.add_argument("--offsets", type=_floats, default=_default(A, "offsets_um"),
                   help="lateral offsets of the driven platelet, um, comma-separated")
    p.add_argument("--control", choices=CONTROLS, default=_default(A, "control"))
    p.add_argument("--method", choices=METHODS, default=_default(A, "method"),
                   help="auto: static scan where registry cannot matter, dynamic elsewhere "
                        "(recorded with the reason); dynamic: quasi-static drive; static: forces "
                        "at set separations")
    p.add_argument("--no-crop", dest="crop", action="store_false",
                   help="keep the whole fixed platelet (default: only what the driven one reaches)")
    p.add_argument("--crop-margin", type=float, default=_default(A, "crop_margin_um"),
                   help="dynamic: in-plane drift allowed before the run stops, um")
    p.add_argument("--steps", type=int, default=None,
                   help="dynamic: steps per case (default: from the quasi-static drive velocity)")
    p.add_argument("--drive-velocity", type=float, default=None,
                   help="strain control: drive velocity, um/us (default: quasi-static rule)")
    p.add_argument("--timestep", type=float, default=None,
                   help="timestep, us (default: a safe fraction of the critical one)")
    p.add_argument("--scan-points", type=int, default=_default(A, "scan_points"),
                   help="static: number of set separations")
    p.add_argument("--relax-steps", type=int, default=_default(A, "relax_steps"),
                   help="static: damped in-plane relaxation steps at each separation")
    p.add_argument("--end-separation", type=float, default=_default(A, "end_separation_um"),
                   help="strain control: separation h where the drive stops, um")
    p.add_argument("--load", type=_floats, default=(_default(A, "load_start_nN"),
                                                    _default(A, "load_end_nN")),
                   metavar="START,END",
                   help="load control: load ramp, nN, positive pushes the platelets together")


def _approach(args):
    from .protocols.approach import PAPER_ROTATIONS_DEG, ApproachProtocol

    if len(args.load) != 2:
        raise ParameterError("--load", args.load, "two numbers START,END in nN")
    big, small = _platelets(args)
    return ApproachProtocol(
        big=big, small=small, law=_law(args), **_pair_laws(args), interaction=args.interaction,
        rotations_deg=args.rotations or PAPER_ROTATIONS_DEG, offsets_um=args.offsets,
        control=args.control, method=args.method, crop=args.crop,
        crop_margin_um=args.crop_margin, n_steps=args.steps,
        drive_velocity_um_per_us=args.drive_velocity, timestep_us=args.timestep,
        scan_points=args.scan_points, relax_steps=args.relax_steps,
        end_separation_um=args.end_separation, load_start_nN=args.load[0],
        load_end_nN=args.load[1])


def _add_tangential_args(p):
    from .laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM, TANGENTIAL_KINDS
    from .protocols.backend import BACKENDS

    p.add_argument("--tangential", choices=TANGENTIAL_KINDS, default="none",
                   help="sphere tangential law: none, spring (no limit) or coulomb (mu_s limit)")
    p.add_argument("--kt", type=float, default=DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM,
                   help="tangential stiffness, nN/um")
    p.add_argument("--mu-s", type=float, default=0.18, help="sphere friction coefficient (coulomb)")
    p.add_argument("--fs0", type=float, default=0.0,
                   help="offset F_s0 of the Coulomb limit F_s0 + mu_s F_N, nN (coulomb; needs the "
                        "plugin backend)")
    p.add_argument("--tangential-backend", choices=BACKENDS, default="auto",
                   help="auto: the clayflow/table plugin wherever granular is not the paper's law "
                        "exactly (recorded with the reason); granular: table + pair granular; "
                        "plugin: the paper's law over the whole range")


def _tangential(args):
    from .laws import TangentialLaw

    if args.tangential == "none":
        return TangentialLaw(offset_nN=args.fs0)  # an offset without coulomb is refused there
    coulomb = args.tangential == "coulomb"
    return TangentialLaw(args.tangential, args.kt, args.mu_s if coulomb else 0.0,
                         offset_nN=args.fs0)


def _add_shear_args(p):
    from .protocols.shear import ShearProtocol as S

    _add_scene_args(p, S)
    _add_tangential_args(p)
    p.add_argument("--loads", type=_floats, default=_default(S, "loads_nN"),
                   help="normal loads, nN, comma-separated (positive pushes the platelets together)")
    p.add_argument("--direction", type=float, default=_default(S, "direction_deg"),
                   help="shear direction to the platelets' lattice axes, deg")
    p.add_argument("--rotation", type=float, default=0.0,
                   help="rotation of the small platelet about the normal, deg")
    p.add_argument("--travel", type=float, default=_default(S, "shear_travel_um"),
                   help="shear travel, um")
    p.add_argument("--steps", type=int, default=None,
                   help="shear steps per load (default: travel / (shear velocity x timestep))")
    p.add_argument("--timestep", type=float, default=None,
                   help="timestep, us (default: a safe fraction of the critical one)")


def _shear(args):
    from .protocols.shear import ShearProtocol

    big, small = _platelets(args)
    return ShearProtocol(
        big=big, small=dataclasses.replace(small, rotation_deg=args.rotation), law=_law(args),
        **_pair_laws(args),
        tangential=_tangential(args), tangential_backend=args.tangential_backend,
        loads_nN=args.loads, direction_deg=args.direction,
        shear_travel_um=args.travel, shear_steps=args.steps, timestep_us=args.timestep)


# ---------------------------------------------------------------- commands

def cmd_platelet(args):
    from .geometry import PlateletSpec, build_platelet
    from .scenes import write_single_platelet

    spec = PlateletSpec(diameter_um=args.diameter, thickness_um=args.thickness,
                        spacing_um=args.spacing, jitter=0.0 if args.lattice else args.jitter,
                        arrangement=args.arrangement, seed=args.seed, rotation_deg=args.rotation)
    platelet = build_platelet(spec)
    path = write_single_platelet(platelet, args.out)
    print(f"{path}: {platelet.n_spheres} spheres ({platelet.n_edge} edge, type 2), "
          f"mass {spec.mass_pg:.6g} pg ({platelet.sphere_mass_pg:.4g} pg each), "
          f"area {spec.area_um2:.6g} um^2")


def cmd_law(args):
    from . import engine
    from .laws import check_table, tabulate, write_table
    from .plots import law_figure

    if args.list:
        from .laws.library import entries

        for name, entry in entries().items():
            print(f"{name:28s} {entry['interaction']:10s} {entry['description']}")
        return
    law = _law(args)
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
        f_lammps = engine.pair_write_forces(out.resolve(), table.keyword, table.cutoff_um, r,
                                            out.resolve().parent)
        err = float(np.abs(f_lammps - law.force(r)).max() / check.max_force_nN)
        print(f"  LAMMPS pair_write vs analytic law: max error {err:.2e} of max |F|")
        (out.parent / "pair_write.txt").unlink(missing_ok=True)
        if args.figure:
            law_figure(law, r_min, args.figure, pair_write=(r[::8], f_lammps[::8]))
            print(f"  figure: {args.figure}")


def _run_dir(args) -> Path:
    from .runfolder import check_run_name

    return Path(args.runs_dir) / check_run_name(args.name)


def cmd_approach(args):
    protocol = _approach(args)
    run_dir = _run_dir(args)
    result = protocol.run(run_dir, overwrite=args.overwrite)
    _print_summary(run_dir, {"run": result.analysis})


def cmd_deck(args):
    from .protocols.runner import open_run_folder

    protocol = _approach(args) if args.protocol == "approach" else _shear(args)
    protocol.check()
    out = Path(args.out)
    with open_run_folder(protocol, out, args.overwrite) as folder:
        protocol.write_deck(folder.deck)
    print(f"deck written to {folder.deck}: run it there with  lmp -in in.{protocol.kind}.lmp  "
          f"(outputs go to {folder.raw}); then  clayflow analyze {out}")
    backend = getattr(protocol, "backend", None)
    if backend is not None and backend.backend == "plugin":
        print(f"tangential backend: the clayflow/table plugin, built for this LAMMPS, in "
              f"{folder.deck / 'plugin'} (another LAMMPS: rebuild it with plugin/build.sh, then "
              "add  -var plugin plugin/clayflow_table.so)")


def cmd_shear(args):
    protocol = _shear(args)
    run_dir = _run_dir(args)
    result = protocol.run(run_dir, overwrite=args.overwrite)
    print(f"tangential backend: {protocol.backend.backend} ({protocol.backend.reason})")
    _print_envelope(run_dir, result.analysis)


def _print_envelope(run_dir, analysis):
    e = analysis.envelope
    if e:
        print(f"mu_p = {e['mu_p']:.4f} +- {e['mu_p_std_error']:.4f}, strength at zero load "
              f"{e['intercept_nN']:.4g} +- {e['intercept_std_error_nN']:.3g} nN (R^2 {e['r_squared']:.3f})")
    bad = [f"{k:g}" for k, v in analysis.per_load.items() if not v["mobilised"]]
    if bad:
        print(f"warning: peak not mobilised at loads {', '.join(bad)} nN: lengthen --travel "
              "or raise --kt")
    print(f"run folder: {run_dir} (curves.csv, summary.json, figures/, report.md)")


def cmd_calibrate(args):
    from .calibrate import calibrate_friction

    base = _shear(args)
    out = _run_dir(args)
    result = calibrate_friction(base, args.target_mu, out, bracket=args.bracket,
                                tolerance=args.tolerance, progress=print,
                                target_strength_nN=args.target_strength,
                                strength_tolerance_nN=args.strength_tolerance)
    offset = f", F_s0 = {result.offset_nN:.4g} nN" if args.target_strength is not None else ""
    strength = (f", strength at zero load {result.strength_nN:.4g} nN (target "
                f"{args.target_strength})" if args.target_strength is not None else "")
    print(f"mu_s = {result.mu_s:.4f}{offset} gives mu_p = {result.mu_p:.4f} +- "
          f"{result.mu_p_std_error:.4f} (target {args.target_mu}; ratio mu_p/mu_s = "
          f"{result.mu_p / result.mu_s:.3f}){strength}; iterates in {out / 'calibration.csv'}")


def cmd_calibrate_normal(args):
    from .calibrate.normal import calibrate_normal

    base = _approach(args)
    target = _target(args, base)
    out = _run_dir(args)
    result = calibrate_normal(base, target, out, tolerance=args.tolerance,
                              max_iterations=args.max_iterations, progress=print)
    best = result.best
    print(f"{result.message}: error {best['error_max']:.3g} of max |F| (first guess "
          f"{result.iterations[0]['error_max']:.3g}), spread across cases {best['spread']:.3g}")
    print(f"sphere law ({', '.join(result.pairs)}): {result.law_csv}  (use --law {result.law_csv}"
          + "; a tangential law on it needs the plugin backend)")


def _target(args, base):
    """The target platelet law of ``calibrate normal``: a shape, DLVO or a CSV file."""
    from .laws.targets import PlateletTarget, dlvo_target, shape_target

    params = dict(args.target_param)
    if args.target == "shape":
        return shape_target(base.interaction, **params)
    area = _interaction_area(base)
    if args.target == "dlvo":
        if "potential_mV" in params:
            params["potentials_mV"] = (params.pop("potential_mV"),) * 2
        for key in ("potential_1_mV", "potential_2_mV"):
            if key in params:
                first, second = params.pop("potential_1_mV", -40.0), params.pop("potential_2_mV", -40.0)
                params["potentials_mV"] = (first, second)
        return dlvo_target(base.interaction, area, thickness_um=base.thickness_um, **params)
    if not Path(args.target).is_file():
        raise ParameterError("--target", args.target, "shape, dlvo or an existing CSV file")
    return PlateletTarget.from_csv(args.target, base.interaction, area)


def _interaction_area(base) -> float:
    """Interaction area (um^2) for pressures: the small platelet's face (face-face) or its
    edge strip, edge length x thickness (edge-face, edge-edge)."""
    if base.interaction == "face-face":
        return base.small.area_um2
    return (base.small.diameter_um / 2.0) * base.thickness_um


def cmd_tangential_check(args):
    from .protocols.two_spheres import TwoSphereCheck

    check = TwoSphereCheck(law=_law(args), tangential=_tangential(args),
                           tangential_backend=args.tangential_backend,
                           distances_um=args.distances or TwoSphereCheck().distances_um)
    results = check.run(Path(args.out))
    print(f"backend: {check.backend.backend} ({check.backend.reason})")
    print("r (um)   F_N paper (nN)  F_s paper  F_s LAMMPS  (at the end of the slide)  max dev (nN)")
    for r in results.values():
        print(f"{r['distance_um']:.4f}  {r['paper_normal_force_nN']:+.4e}  "
              f"{r['paper_final_tangential_nN']:+.4e}  {r['measured_final_tangential_nN']:+.4e}"
              f"  {r['max_deviation_nN']:.2e}")


def cmd_analyze(args):
    from .protocols.registry import lookup
    from .runfolder import RunFolder

    run_dir = Path(args.run_dir)
    kind = RunFolder(run_dir).statepoint["inputs"].get("protocol", "approach")
    analysis = lookup(kind).analyse(run_dir)
    if kind == "shear":
        _print_envelope(run_dir, analysis)
    elif kind.startswith("assembly"):
        from .cli_assembly import print_assembly_summary

        print_assembly_summary(run_dir, analysis)
    else:
        _print_summary(run_dir, {"run": analysis})


def cmd_tradeoff(args):
    from .tradeoff.charts import repeatability_map, tradeoff_chart

    base = _approach(args)
    out = _run_dir(args)
    if args.repeatability:
        summary = repeatability_map(base, out, progress=print)
        for row in summary["points"]:
            print(f"{row['arrangement']:12s} jitter {row['jitter']:<4g} width x{row['law_width']:g}: "
                  f"attraction spread {row['spread_attraction']:.3g}")
    else:
        summary = tradeoff_chart(base, out, tolerance=args.tolerance, progress=print)
        best = summary["cheapest_within_tolerance"]
        print(f"Pareto front: {', '.join(summary['pareto_front'])}")
        if best:
            print(f"cheapest within {args.tolerance:g}: {best['label']} ({best['wall_s']:.2f} s, "
                  f"error {best['curve_error']:.3g}; reference {summary['reference']['wall_s']:.1f} s)")
        else:
            print(f"no setting is within {args.tolerance:g} of the reference")
    print(f"report: {out / 'report.md'}")


def cmd_stability(args):
    from .tradeoff.charts import stability_map
    from .tradeoff.stability import small_load_scene, small_strain_scenes

    out = _run_dir(args)
    summary = stability_map(small_load_scene(), small_strain_scenes(), out, progress=print)
    for k, m in summary["timestep"].items():
        print(f"contact stiffness {k} nN/um: predicted critical dt {m['predicted_critical_us']:.3g} us; "
              f"runs fail between {m['largest_stable']:.3g} and {m['smallest_failing']:.3g} of it")
    print(f"report: {out / 'report.md'}")


def cmd_reproduce(args):
    from .study import quick_protocols, reproduce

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


def _print_summary(run_dir, analyses):
    for analysis in analyses.values():
        z = analysis.across["zero_force_separation_um"]
        a = analysis.across["peak_attraction_nN"]
        if z["mean"] is not None:
            print(f"zero-force separation {z['mean']:.5f} um (spread {z['spread']:.2e} um)")
        if a["mean"] is not None:
            print(f"peak attraction {a['mean']:.4g} nN (CV {a['cv']:.3f})")
        for flag in analysis.flags:
            print(f"warning: {flag.kind}: {flag}")
    print(f"run folder: {run_dir} (curves.csv, summary.json, figures/, report.md)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="clayflow", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("platelet", help="write one platelet as a LAMMPS data file")
    _add_geometry_args(p)
    _add_platelet_args(p, "", 2.0, 1)
    p.add_argument("--rotation", type=float, default=0.0, help="rotation about the normal, deg")
    p.add_argument("--out", default="platelet.data")
    p.set_defaults(func=cmd_platelet)

    p = sub.add_parser("law", aliases=["potential"], help="tabulate and check a sphere law")
    _add_law_args(p, pairs=False)
    p.add_argument("--list", action="store_true", help="list the library of known-good laws")
    p.add_argument("--thickness", type=float, default=0.04,
                   help="sphere diameter = platelet thickness, um (the table starts at half of it)")
    p.add_argument("--r-min", type=float, default=None, help="table start, um (default thickness/2)")
    p.add_argument("--points", type=int, default=4000)
    p.add_argument("--out", default="law.table")
    p.add_argument("--figure", default=None, help="also plot the law (PNG path)")
    p.add_argument("--no-lammps", action="store_true", help="skip the pair_write check")
    p.set_defaults(func=cmd_law)

    p = sub.add_parser("approach", help="run the approach protocol at several rotations")
    _add_approach_args(p)
    p.add_argument("--name", default="approach", help="run folder name under --runs-dir")
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--overwrite", action="store_true")
    p.set_defaults(func=cmd_approach)

    p = sub.add_parser("deck", help="write a standalone deck without running it")
    deck_sub = p.add_subparsers(dest="protocol", required=True)
    q = deck_sub.add_parser("approach", help="the approach protocol deck")
    _add_approach_args(q)
    q.add_argument("--out", default="runs/approach-deck", help="run folder to write")
    q.add_argument("--overwrite", action="store_true")
    q.set_defaults(func=cmd_deck)

    q = deck_sub.add_parser("shear", help="the shear protocol deck")
    _add_shear_args(q)
    q.add_argument("--out", default="runs/shear-deck", help="run folder to write")
    q.add_argument("--overwrite", action="store_true")
    q.set_defaults(func=cmd_deck)

    p = sub.add_parser("shear", help="run the shear protocol at several normal loads")
    _add_shear_args(p)
    p.add_argument("--name", default="shear", help="run folder name under --runs-dir")
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--overwrite", action="store_true")
    p.set_defaults(func=cmd_shear)

    p = sub.add_parser("calibrate", help="calibrate sphere laws by inversion")
    cal_sub = p.add_subparsers(dest="target", required=True)
    q = cal_sub.add_parser("friction", help="find the sphere mu_s giving a target platelet mu_p")
    _add_shear_args(q)
    q.add_argument("--target-mu", type=float, required=True, help="target platelet mu_p")
    q.add_argument("--bracket", type=_floats, default=(0.05, 0.5), metavar="LOW,HIGH",
                   help="mu_s bracket to search (default 0.05,0.5)")
    q.add_argument("--tolerance", type=float, default=0.005, help="accepted |mu_p - target|")
    q.add_argument("--target-strength", type=float, default=None, metavar="NN",
                   help="also calibrate the offset F_s0 for this strength at zero load, nN "
                        "(the envelope's intercept; needs the plugin backend)")
    q.add_argument("--strength-tolerance", type=float, default=None, metavar="NN",
                   help="accepted |strength - target|, nN (default 2 %% of the target)")
    q.add_argument("--name", default="calibrate-friction")
    q.add_argument("--runs-dir", default="runs")
    q.set_defaults(func=cmd_calibrate)

    q = cal_sub.add_parser("normal", help="find the sphere law giving a target platelet law "
                                          "(face-face, edge-face or edge-edge)")
    _add_approach_args(q)
    q.add_argument("--target", default="shape",
                   help="shape (the Fig. 5b family), dlvo, or a CSV file of h_um and force_nN "
                        "(or pressure_nN_per_um2)")
    q.add_argument("--target-param", type=_param, action="append", default=[],
                   metavar="NAME=VALUE",
                   help="target parameter, e.g. attraction_nN=30 (shape) or debye_length_um=0.005, "
                        "hamaker_J=2e-20, potential_mV=-40 (dlvo)")
    q.add_argument("--tolerance", type=float, default=0.005,
                   help="accepted max |mean - target| / max |target| outside contact")
    q.add_argument("--max-iterations", type=int, default=6)
    q.add_argument("--name", default="calibrate-normal")
    q.add_argument("--runs-dir", default="runs")
    q.set_defaults(func=cmd_calibrate_normal)

    p = sub.add_parser("tangential-check", help="two-sphere test of the tangential law on LAMMPS")
    _add_law_args(p, pairs=False)
    _add_tangential_args(p)
    p.add_argument("--distances", type=_floats, default=None, help="centre distances, um")
    p.add_argument("--out", default="runs/tangential-check")
    p.set_defaults(func=cmd_tangential_check)

    p = sub.add_parser("analyze", aliases=["analyse"],
                       help="recompute curves, metrics, figures from a run's raw outputs")
    p.add_argument("run_dir")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("tradeoff", help="chart error against cost of the approach's method knobs "
                                        "(Pareto front), or the repeatability map")
    _add_approach_args(p)
    p.set_defaults(rotations=(0.0, 30.0))
    p.add_argument("--tolerance", type=float, default=0.01,
                   help="accepted curve error against the slow reference (relative)")
    p.add_argument("--repeatability", action="store_true",
                   help="instead: spread across rotations over arrangement x law width")
    p.add_argument("--name", default="tradeoff")
    p.add_argument("--runs-dir", default="runs")
    p.set_defaults(func=cmd_tradeoff)

    p = sub.add_parser("stability", help="map where methods fail: timestep x contact stiffness, "
                                         "drive speed, load ramp rate (small built-in scenes)")
    p.add_argument("--name", default="stability")
    p.add_argument("--runs-dir", default="runs")
    p.set_defaults(func=cmd_stability)

    p = sub.add_parser("reproduce", help="the paper study: approach (Fig. 5), shear and friction "
                                         "(Fig. 6b, 8)")
    p.add_argument("--out", default="runs/reproduce")
    p.add_argument("--quick", action="store_true", help="small platelets (about 1 min)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--no-shear", action="store_true", help="without the shear part")
    p.add_argument("--no-approach", action="store_true", help="without the approach part")
    p.add_argument("--no-methods", action="store_true",
                   help="without the tradeoff chart and the stability map")
    p.add_argument("--paper-settings", action="store_true",
                   help="the paper-faithful dynamic settings (20 000 steps of 1e-4 us, whole "
                        "platelets) instead of the recommended plan")
    p.add_argument("--overwrite", action="store_true")
    p.set_defaults(func=cmd_reproduce)

    from .cli_assembly import add_assembly_commands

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
