"""``clayflow calibrate friction|normal``: sphere laws for a platelet law."""

from __future__ import annotations


import math

from clayflow.cli import options

#: the default arrangement of ``calibrate normal`` (the approach's is jitter 0.4, the paper's):
#: Poisson disks repeat (Fig. 5b face-face on the default scene: held-out error 0.47 % against
#: 30 % with jitter 0.4) and keep rims straight (jitter moves rim spheres off their row)
NORMAL_CALIBRATION_ARRANGEMENT = "poisson-disk"


def cmd_calibrate(args):
    from clayflow.campaigns.calibrate import calibrate_friction

    base = options.shear(args)
    out = options.run_dir(args)
    if args.realisations != 1:  # 0 or less is refused there
        return _calibrate_realisations(args, base, out)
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


def _calibrate_realisations(args, base, out):
    from clayflow.campaigns.calibrate.realisations import calibrate_friction_realisations

    result = calibrate_friction_realisations(
        base, args.target_mu, out, realisations=args.realisations, held_out=args.held_out,
        jobs=args.jobs, tolerance=args.tolerance, progress=print, overwrite=args.overwrite,
        bracket=args.bracket, target_strength_nN=args.target_strength,
        strength_tolerance_nN=args.strength_tolerance)
    offset = (f", F_s0 = {result.offset_nN_mean:.4g} +- {result.offset_nN_std:.2g} nN"
              if args.target_strength is not None else "")
    held = ", ".join(f"{r['mu_p']:.4f}" for r in result.held_out) or "none run"
    print(f"mu_s = {result.mu_s_mean:.4f} +- {result.mu_s_std:.4f}{offset} (standard deviation "
          f"over {args.realisations} realisations; standard error {result.mu_s_std_error:.4f}); "
          f"held-out mu_p: {held} (target {args.target_mu} +- {args.tolerance}); "
          f"{out / 'realisations.csv'}")


def cmd_calibrate_normal(args):
    from clayflow.campaigns.calibrate.normal import calibrate_normal

    base = options.approach(args)
    target = _target(args, base)
    out = options.run_dir(args)
    result = calibrate_normal(base, target, out, tolerance=args.tolerance,
                              max_iterations=args.max_iterations, progress=print,
                              overwrite=args.overwrite, realisations=args.realisations)
    best, held = result.best, result.held_out
    print(f"{result.message}: error {held['error_max']:.3g} of max |F| on {held['n_cases']} "
          f"held-out cases (standard error of their mean {held['sem']:.3g}), "
          f"{best['error_max']:.3g} on the {best['n_cases']} fitted ones (standard error "
          f"{best['sem']:.3g}; first guess {result.iterations[0]['error_max']:.3g}), spread "
          f"across fitted cases {best['spread']:.3g}")
    print(f"sphere law ({', '.join(result.pairs)}): {result.law_csv}  (use --law {result.law_csv}"
          + "; a tangential law on it needs the plugin backend)")


def cmd_calibrate_coarse(args):
    from clayflow.campaigns.calibrate.coarse import calibrate_coarse, friction_scene
    from clayflow.errors import CalibrationError

    fine = options.approach(args)
    out = options.run_dir(args)
    cost = _cost_assembly(args, fine)
    shear = (friction_scene(fine, args.factor, args.mu_s, args.kt, args.shear_margin)
             if args.friction or args.recalibrate_mu_s else None)
    try:
        calibrate_coarse(fine, args.factor, out, interactions=args.interactions,
                         tolerances=dict(args.tolerance), max_iterations=args.max_iterations,
                         cost_assembly=cost, shear=shear, recalibrate_mu_s=args.recalibrate_mu_s,
                         progress=print, overwrite=args.overwrite)
    except CalibrationError:
        _print_coarse(out)  # the laws and their errors, also when a tolerance was missed
        raise
    _print_coarse(out)


def _cost_assembly(args, fine):
    """The assembly whose cost per platelet-step is measured: fine platelets with diameters
    uniform between the small and the big one's (None with --cost-platelets 0)."""
    from dataclasses import replace

    from clayflow.scenes.assembly import AssemblySpec

    if args.cost_platelets == 0:
        return None
    return AssemblySpec(n_platelets=args.cost_platelets, platelet=replace(fine.small, seed=1),
                        diameters_um=(fine.small.diameter_um, fine.big.diameter_um),
                        solids_fraction=args.cost_solids_fraction)


def _print_coarse(out):
    import json

    saved = out / "calibration.json"
    if not saved.is_file():
        return
    from clayflow.campaigns.calibrate.coarse import INTERACTIONS

    result = json.loads(saved.read_text())
    for name in (i for i in INTERACTIONS if i in result["interactions"]):  # JSON sorts keys
        e = result["interactions"][name]
        if "held_out" in e:
            print(f"{name}: held-out error {e['held_out']:.3g} of max |F| (fitted "
                  f"{e['fitted']:.3g}; the fine platelets' own held-out cases {e['fine_floor']:.3g}; "
                  f"tolerance {e['tolerance']:g}): {result['laws'][name]}")
    if result.get("cost"):
        r = result["cost"]["ratio"]
        print(f"fine / coarse per platelet-step: spheres {r['spheres_per_platelet']:.2f}x, pairs "
              f"within the cutoff {r.get('pairs_per_platelet', math.nan):.2f}x, LAMMPS time "
              f"{r['us_per_platelet_step']:.2f}x")
    friction = result.get("friction") or {}
    for name, f in sorted(friction.items(), key=lambda item: ("fine", "coarse").index(item[0])
                          if item[0] in ("fine", "coarse") else 2):
        print(f"friction ({name}): " + (f"mu_s {f['mu_s']:.4g}, mu_p {f['mu_p']:.4f}, strength at "
                                        f"zero load {f['strength_nN']:.4g} nN" if "mu_p" in f
                                        else f.get("message", "")))
    print(f"report: {out / 'report.md'}")


def _target(args, base):
    """The target platelet law of ``calibrate normal``: a shape, DLVO or a CSV file."""
    from clayflow.laws.targets import target_from_option
    from clayflow.scenes import interaction_area_um2

    return target_from_option(args.target, base.interaction, dict(args.target_param),
                              interaction_area_um2(base.interaction, base.small),
                              base.thickness_um)


def add_commands(sub) -> None:
    """Add this group's subcommands to the ``clayflow`` parser."""
    from clayflow.campaigns.calibrate.friction import calibrate_friction
    from clayflow.campaigns.calibrate.normal import calibrate_normal
    from clayflow.campaigns.calibrate.realisations import calibrate_friction_realisations

    p = sub.add_parser("calibrate", help="calibrate sphere laws by inversion")
    cal_sub = p.add_subparsers(dest="target", required=True)
    q = cal_sub.add_parser("friction", help="find the sphere mu_s giving a target platelet mu_p")
    options.add_shear_args(q)
    q.add_argument("--target-mu", type=float, required=True,
                   help="target platelet friction coefficient mu_p (required)")
    q.add_argument("--bracket", type=options.floats, metavar="LOW,HIGH",
                   default=options.argument_default(calibrate_friction, "bracket"),
                   help="the mu_s the search may try: it starts at 0 (no tangential law) and "
                        "target - mu_p(0), then takes secant steps inside LOW..HIGH")
    q.add_argument("--tolerance", type=float,
                   default=options.argument_default(calibrate_friction, "tolerance"),
                   help="accepted |mu_p - target|")
    q.add_argument("--target-strength", type=float, default=None, metavar="NN",
                   help="also calibrate the offset F_s0 for this strength at zero load, nN "
                        "(the envelope's intercept; needs the plugin backend)")
    q.add_argument("--strength-tolerance", type=float, default=None, metavar="NN",
                   help="accepted |strength - target|, nN (default 2 %% of the target)")
    q.add_argument("--realisations", type=int, default=1, metavar="N",
                   help="calibrate N platelet realisations (seeds + k x 1000) and report mu_s "
                        "as mean +- spread; N > 1 also runs the mean on --held-out others")
    q.add_argument("--held-out", type=int, metavar="M",
                   default=options.argument_default(calibrate_friction_realisations, "held_out"),
                   help="realisations the mean mu_s is checked on, with --realisations > 1; "
                        "the tolerance is judged there")
    q.add_argument("--jobs", type=int,
                   default=options.argument_default(calibrate_friction_realisations, "jobs"),
                   help="worker processes for --realisations > 1")
    options.add_run_folder_args(q, "calibrate-friction")
    q.set_defaults(func=cmd_calibrate)

    q = cal_sub.add_parser("normal", help="find the sphere law giving a target platelet law "
                                          "(face-face, edge-face or edge-edge)")
    options.add_approach_args(q)
    # the repeatable arrangement: every accuracy claim and library law was made with it; the
    # approach keeps jitter 0.4, the paper's (docs/calibration.md)
    q.set_defaults(arrangement=NORMAL_CALIBRATION_ARRANGEMENT)
    q.add_argument("--target", default="shape",
                   help="shape (the Fig. 5b family), dlvo, or a CSV file of h_um and force_nN "
                        "(or pressure_nN_per_um2)")
    q.add_argument("--target-param", type=options.param, action="append", default=[],
                   metavar="NAME=VALUE",
                   help="target parameter, e.g. attraction_nN=30 (shape) or debye_length_um=0.005, "
                        "hamaker_J=2e-20, potential_mV=-40 (dlvo)")
    q.add_argument("--tolerance", type=float,
                   default=options.argument_default(calibrate_normal, "tolerance"),
                   help="accepted max |mean - target| / max |target| outside contact, judged "
                        "on held-out cases (rotations and offsets between the fitted ones)")
    q.add_argument("--max-iterations", type=int,
                   default=options.argument_default(calibrate_normal, "max_iterations"),
                   help="refinements after the continuum first guess")
    q.add_argument("--realisations", type=int, default=1, metavar="N",
                   help="run every case on N platelet pairs (seeds + k x 1000) and hold out "
                        "the cases between them on N others the fit never saw (default 1: the "
                        "held-out cases on the fitted platelets)")
    options.add_run_folder_args(q, "calibrate-normal")
    q.set_defaults(func=cmd_calibrate_normal)

    from clayflow.campaigns.calibrate.coarse import DEFAULT_TOLERANCES, INTERACTIONS
    from clayflow.laws import DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM
    from clayflow.laws.tangential import PAPER_MU_S

    q = cal_sub.add_parser("coarse", help="coarse platelets (factor x the spacing) whose sphere "
                                          "laws reproduce the fine platelets' own platelet laws")
    options.add_approach_args(q)  # the fine scene: platelets, laws, face-face rotations
    q.set_defaults(arrangement=NORMAL_CALIBRATION_ARRANGEMENT)
    q.add_argument("--factor", type=float, required=True,
                   help="coarsening factor: coarse spacing / fine spacing, > 1 and below "
                        "thickness / spacing (the sphere diameter stays the thickness; required)")
    q.add_argument("--interactions", type=lambda text: tuple(text.split(",")),
                   default=INTERACTIONS, metavar="LIST",
                   help="face-face first, then edge-face and/or edge-edge")
    q.add_argument("--tolerance", type=options.param, action="append", default=[],
                   metavar="INTERACTION=FRACTION",
                   help="accepted held-out error of the coarse laws together, of max |F| "
                        "(repeatable; default " + ", ".join(f"{k}={v:g}" for k, v in
                                                            DEFAULT_TOLERANCES.items()) + ")")
    q.add_argument("--max-iterations", type=int, default=6,
                   help="refinements of each coarse law after its continuum first guess")
    q.add_argument("--cost-platelets", type=int, default=30,
                   help="platelets of the assembly whose cost per platelet-step is compared "
                        "(0: not measured)")
    q.add_argument("--cost-solids-fraction", type=float, default=0.05,
                   help="solids fraction the cost assembly is built at, before its compression")
    q.add_argument("--friction", action="store_true",
                   help="also shear fine and coarse platelets with the same Coulomb mu_s: mu_p "
                        "and strength at zero load, fine against coarse")
    q.add_argument("--recalibrate-mu-s", action="store_true",
                   help="also calibrate the coarse mu_s to the fine mu_p (implies --friction)")
    q.add_argument("--mu-s", type=float, default=PAPER_MU_S,
                   help="sphere friction coefficient mu_s of the fine platelets")
    q.add_argument("--kt", type=float, default=DEFAULT_TANGENTIAL_STIFFNESS_NN_PER_UM,
                   help="tangential stiffness, nN/um")
    q.add_argument("--shear-margin", type=float, default=0.5,
                   help="the shear's fixed platelet is this much wider than the driven one, um")
    options.add_run_folder_args(q, "calibrate-coarse")
    q.set_defaults(func=cmd_calibrate_coarse)
