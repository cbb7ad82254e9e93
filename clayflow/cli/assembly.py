"""``clayflow assembly``: build many-platelet assemblies and run protocols on them.

    clayflow assembly build --platelets 200 --box z-walls --aspect 1,1,2 --name bed
    clayflow assembly run settle --from runs/bed --name bed-settled
    clayflow assembly run compress-1d --from runs/bed-settled --stop-stress 30 --np 2

Every command writes a run folder (statepoint, status, deck, raw, curves, fabric, summary,
figures, report); ``--deck-only`` writes the standalone deck without running it. Rerunning
the same command resumes an unfinished run from its newest checkpoint. Defaults are the
dataclasses' own (:mod:`clayflow.protocols.assembly.base` and the protocol modules); the
protocols are the registry's ``assembly`` group.
"""

from __future__ import annotations

from pathlib import Path

from clayflow.cli import options
from clayflow.present.report import headline_lines
from clayflow.protocols.assembly.oedometer import RATE_CHECK_TOLERANCE
from clayflow.protocols.registry import group
from clayflow.protocols.runner import CHUNK_STEPS, run as run_protocol, write_deck_only
from clayflow.errors import ParameterError


def add_commands(sub) -> None:
    """The ``assembly`` command and its subcommands ``build``, ``run <protocol>``."""
    p = sub.add_parser("assembly", help="many-platelet assemblies on fix rigid/small: build one, "
                                        "run settle, compression, shear on it")
    asub = p.add_subparsers(dest="assembly_command", required=True)
    q = asub.add_parser("build", help="build an assembly: a data file and a standalone deck, "
                                      "checked by LAMMPS (run 0)")
    _add_build_args(q)
    _add_common_args(q, default_name="assembly")
    q.set_defaults(func=cmd_assembly_build, nprocs=1, chunk_steps=CHUNK_STEPS)  # run 0 in-process
    q = asub.add_parser("run", help="run a protocol on an assembly run folder")
    psub = q.add_subparsers(dest="assembly_protocol", required=True)
    for name, kind in group("assembly").items():
        if name == "build":
            continue
        r = psub.add_parser(name, help=kind.protocol.__doc__.splitlines()[0])
        r.add_argument("--from", dest="source", required=True,
                       help="the run folder to start from (a build or an earlier protocol), "
                            "a path or a run name in --runs-dir")
        _add_run_args(r, kind.protocol)
        _PROTOCOL_ARGS[name](r, kind.protocol)
        _add_common_args(r, default_name=name)
        r.set_defaults(func=cmd_assembly_run, protocol_class=kind.protocol)


def _add_build_args(p) -> None:
    from clayflow.scenes.assembly import BOUNDARIES, DISTRIBUTIONS, FABRICS, AssemblySpec, default_platelet
    from clayflow.geometry.platelet import ARRANGEMENTS

    spec, platelet = AssemblySpec, default_platelet()
    p.add_argument("--platelets", type=int, default=options.default(spec, "n_platelets"),
                   help="number of platelets")
    p.add_argument("--distribution", choices=list(DISTRIBUTIONS),
                   default=options.default(spec, "distribution"), help="platelet diameters")
    p.add_argument("--diameter", type=options.floats, default=options.default(spec, "diameters_um"),
                   help="um: D (fixed), LO,HI (uniform) or MEDIAN,SIGMA,LO,HI (lognormal)")
    p.add_argument("--fabric", choices=FABRICS, default=options.default(spec, "fabric"),
                   help="random normals, or aligned: Fisher about z with --kappa")
    p.add_argument("--kappa", type=float, default=options.default(spec, "kappa"),
                   help="Fisher concentration of the aligned fabric (0 random, 20 bedded)")
    p.add_argument("--box", choices=list(BOUNDARIES), default=options.default(spec, "boundary"),
                   help="periodic; z-walls (floor and lid, periodic sides); walls (all six faces)")
    p.add_argument("--solids-fraction", type=float, default=options.default(spec, "solids_fraction"),
                   help="initial solids fraction (random sequential addition reaches a few %%)")
    p.add_argument("--aspect", type=options.floats, default=options.default(spec, "box_aspect"),
                   metavar="AX,AY,AZ", help="box edge ratios at that solids fraction")
    p.add_argument("--box-size", type=options.floats, default=None, metavar="LX,LY,LZ",
                   help="box edges, um (instead of --solids-fraction and --aspect)")
    p.add_argument("--min-distance", type=float, default=None,
                   help="closest sphere centres of two platelets, um (default: the laws' cutoff)")
    p.add_argument("--thickness", type=float, default=platelet.thickness_um,
                   help="platelet thickness = sphere diameter, um")
    p.add_argument("--spacing", type=float, default=platelet.spacing_um, help="sphere spacing l, um")
    p.add_argument("--arrangement", choices=ARRANGEMENTS, default=platelet.arrangement,
                   help="spheres of each platelet: the jittered lattice or a rim-row arrangement "
                        "(docs/geometry.md)")
    p.add_argument("--jitter", type=float, default=platelet.jitter,
                   help="jitter as a fraction of the spacing (assembly default 0.8: no residual "
                        "lattice order)")
    p.add_argument("--seed", type=int, default=options.default(spec, "seed"),
                   help="seed of the sizes, orientations, positions and every platelet's jitter")
    options.add_law_args(p)
    _add_table_args(p)
    options.add_tangential_args(p)


def _add_table_args(p) -> None:
    from clayflow.protocols.assembly.base import AssemblyProtocol

    p.add_argument("--table-points", type=int,
                   default=options.default(AssemblyProtocol, "table_points"),
                   help="points of each pair table (laws calibrated on coarse platelets may "
                        "need the approach's 4000)")


def _add_run_args(p, cls) -> None:
    """Options every assembly protocol has."""
    p.add_argument("--steps", type=int, default=options.default(cls, "n_steps"), help="run length")
    p.add_argument("--timestep", type=float, default=None,
                   help="us (default: 0.4 x the critical step of the stiffest mode)")
    p.add_argument("--skin", type=float, default=None,
                   help="neighbour skin, um (default: planned for a list rebuilt every ~15 steps "
                        "at the stage's expected motion, at most 0.26 x the pair cutoff)")
    p.add_argument("--damping-time", type=float, default=options.default(cls, "damping_time_us"),
                   help="drag time of fix viscous, us")
    if cls.body_force == "none" and not cls.density_scale_refused:
        p.add_argument("--density-scale", type=float, default=options.default(cls, "density_scale"),
                       help="S: every sphere's mass x S in the deck (the timestep x sqrt(S), "
                            "the loading rates kept; its data files hold the scaled masses, a later "
                            "stage rescales them to its own S): "
                            "docs/assembly.md, density scaling")
    p.add_argument("--checkpoint-every", type=int, default=None,
                   help="steps between checkpoints, even (default: 10 per run of 20000+ steps; 0 none)")
    p.add_argument("--dump-every", type=int, default=None, help="steps between snapshots, even (0 none)")
    p.add_argument("--record-every", type=int, default=None, help="steps between record rows")
    p.add_argument("--np", dest="nprocs", type=int, default=1,
                   help="MPI ranks: 1 runs in-process, N > 1 runs mpirun -np N lmp -in")
    p.add_argument("--chunk-steps", type=int, default=CHUNK_STEPS,
                   help=f"in-process chunk length, steps (progress and Ctrl-C act between chunks; "
                        f"default {CHUNK_STEPS})")
    options.add_law_args(p)
    _add_table_args(p)
    options.add_tangential_args(p)


def _stage_args(p, cls) -> None:
    p.add_argument("--control", choices=("strain", "stress"), default=options.default(cls, "control"),
                   help="strain: a fixed strain rate; stress: staged stress targets, held by a servo")
    p.add_argument("--strain-rate", type=float, default=options.default(cls, "strain_rate_per_us"),
                   help="1/us, negative compresses")
    p.add_argument("--stress-start", type=float, default=options.default(cls, "stress_start_kPa"),
                   help="stress control: first target, kPa")
    p.add_argument("--stress-ratio", type=float, default=options.default(cls, "stress_ratio"),
                   help="stress control: target ratio between stages")
    p.add_argument("--stress-max", type=float, default=options.default(cls, "stress_max_kPa"),
                   help="stress control: highest target, kPa")
    p.add_argument("--stage-steps", type=int, default=options.default(cls, "stage_steps"),
                   help="stress control: steps per stress stage")
    _servo_args(p, cls, "stress control")


def _servo_args(p, cls, when: str) -> None:
    """The stress servo's gain and rate cap (compression stages, normal-stress shear)."""
    p.add_argument("--gain", type=float, default=options.default(cls, "gain_per_kPa_us"),
                   help=f"{when}: servo gain, 1/(kPa us)")
    p.add_argument("--max-rate", type=float, default=options.default(cls, "max_rate_per_us"),
                   help=f"{when}: servo rate cap, 1/us")


def _wall_args(p, cls) -> None:
    p.add_argument("--wall-epsilon", type=float, default=options.default(cls, "wall_epsilon_fJ_per_um2"),
                   help="epsilon of fix wall/harmonic, fJ/um^2 (E = eps (r - rc)^2: the wall's "
                        "stiffness is 2 eps nN/um)")


def _settle_args(p, cls) -> None:
    p.add_argument("--body-accel", type=float, default=options.default(cls, "body_accel_um_per_us2"),
                   help="accelerated gravity, um/us^2")
    _wall_args(p, cls)


def _oedo_args(p, cls) -> None:
    _stage_args(p, cls)
    p.add_argument("--stop-stress", type=float, default=None,
                   help="strain control: stop at this lid stress, kPa")
    p.add_argument("--lid-gap", type=float, default=options.default(cls, "lid_gap_um"),
                   help="lid start above the top sphere surface, um")
    _wall_args(p, cls)


def _oedometer_args(p, cls) -> None:
    p.add_argument("--stresses", type=options.floats,
                   default=options.default(cls, "stresses_kPa"), metavar="S1,S2,...",
                   help="lid stress of each stage, kPa (loading, unloading, reloading, any order)")
    p.add_argument("--stage-max-steps", type=int, default=options.default(cls, "stage_max_steps"),
                   help="most steps of a stage (then it is flagged: not in equilibrium)")
    p.add_argument("--check-every", type=int, default=options.default(cls, "check_every"),
                   help="steps between equilibrium checks")
    p.add_argument("--checks", type=int, default=options.default(cls, "checks"),
                   help="consecutive checks the equilibrium test must pass")
    p.add_argument("--tolerance", type=float, default=options.default(cls, "stress_tolerance"),
                   help="|lid - target| and |floor - target| below this fraction of the target")
    p.add_argument("--kinetic-max", type=float, default=options.default(cls, "kinetic_ratio_max"),
                   help="kinetic energy below this fraction of target x solid volume")
    p.add_argument("--creep-max", type=float, default=options.default(cls, "creep_inertial_max"),
                   help="the lid stopped: its mean rate over the checks, as an inertial number "
                        "rate x d sqrt(rho / target), below this")
    p.add_argument("--gain", type=float, default=options.default(cls, "gain_per_us"),
                   help="lid servo: rate = gain x (lid - target) / target, 1/us")
    p.add_argument("--max-rate", type=float, default=options.default(cls, "max_rate_per_us"),
                   help="one lid rate cap for every stage, 1/us (default: each stage's cap "
                        "planned from --inertial-max)")
    p.add_argument("--inertial-max", type=float, default=options.default(cls, "inertial_max"),
                   help="the inertial number rate x d sqrt(rho / target) each stage's loading "
                        "may reach (dimensionless; it plans the stages' rate caps)")
    p.add_argument("--lid-gap", type=float, default=options.default(cls, "lid_gap_um"),
                   help="lid start above the top sphere surface, um")
    p.add_argument("--rate-check", action="store_true",
                   help="run the stages, then each stage twice more from the state the stage "
                        "before ended in, at 0.5 and at 0.98 x its rate cap and gain, and "
                        "compare them stage by stage: the rate effect against the near-rate "
                        "difference (the stages on --np ranks, the reruns in max(2, --np) "
                        "one-rank workers)")
    _start_stage_arg(p)
    p.add_argument("--rate-tolerance", type=float, default=RATE_CHECK_TOLERANCE,
                   help="--rate-check: the rate effect |e_half - e_near| / (1 + e_near), a "
                        "volumetric strain, a stage may show")
    _wall_args(p, cls)


def _shear_args(p, cls) -> None:
    p.add_argument("--control", choices=("volume", "normal-stress"),
                   default=options.default(cls, "control"),
                   help="volume: constant volume; normal-stress: P_zz held by a servo")
    p.add_argument("--shear-rate", type=float, default=options.default(cls, "shear_rate_per_us"),
                   help="engineering shear rate, 1/us")
    p.add_argument("--normal-stress", type=float, default=options.default(cls, "normal_stress_kPa"),
                   help="normal-stress control: P_zz, kPa")
    p.add_argument("--inertial-max", type=float, default=None,
                   help="normal-stress control: plan the shear rate for this inertial number "
                        "rate x d sqrt(rho / sigma_n) instead of --shear-rate (the oedometer's "
                        f"bound: {options.default(cls, 'inertial_max'):g})")
    _start_stage_arg(p)
    _servo_args(p, cls, "normal-stress control")


def _start_stage_arg(p) -> None:
    p.add_argument("--start-stage", type=int, default=None, metavar="K",
                   help="start from the end state of stage K of the --from oedometer run "
                        "(raw/stage<K>.data) instead of its final state")


def _nve_args(p, cls) -> None:
    p.add_argument("--temperature", type=float, default=options.default(cls, "temperature_K"),
                   help="initial sphere velocities, K (rigid/small averages them per body)")


_PROTOCOL_ARGS = {"settle": _settle_args, "compress-iso": _stage_args, "compress-1d": _oedo_args,
                  "oedometer": _oedometer_args,
                  "shear": _shear_args, "nve": _nve_args}


def _add_common_args(p, default_name: str) -> None:
    options.add_run_folder_args(p, default_name)
    p.add_argument("--deck-only", action="store_true",
                   help="write the run folder and its standalone deck, do not run it")


def _laws(args) -> dict:
    return {"law": options.law(args), **options.pair_laws(args), "tangential": options.tangential(args),
            "tangential_backend": args.tangential_backend, "table_points": args.table_points}


def _spec(args):
    from dataclasses import replace

    from clayflow.scenes.assembly import AssemblySpec, default_platelet

    platelet = replace(default_platelet(), thickness_um=args.thickness, spacing_um=args.spacing,
                       arrangement=args.arrangement, jitter=args.jitter)
    return AssemblySpec(n_platelets=args.platelets, platelet=platelet,
                        distribution=args.distribution, diameters_um=args.diameter,
                        fabric=args.fabric, kappa=args.kappa, boundary=args.box,
                        solids_fraction=args.solids_fraction, box_aspect=args.aspect,
                        box_um=args.box_size, min_centre_distance_um=args.min_distance,
                        seed=args.seed)


def _source(args) -> str:
    path = Path(args.source)
    if not path.exists() and (Path(args.runs_dir) / args.source).exists():
        path = Path(args.runs_dir) / args.source
    if not path.is_dir():
        raise ParameterError("--from", args.source, "an existing assembly run folder")
    return str(path)


def _run_options(args, cls) -> dict:
    names = {"steps": "n_steps", "timestep": "timestep_us", "skin": "skin_um", "damping_time": "damping_time_us",
             "checkpoint_every": "checkpoint_every", "dump_every": "dump_every",
             "record_every": "record_every", "control": "control",
             "strain_rate": "strain_rate_per_us", "stress_start": "stress_start_kPa",
             "stress_ratio": "stress_ratio", "stress_max": "stress_max_kPa",
             "stage_steps": "stage_steps", "gain": "gain_per_kPa_us", "max_rate": "max_rate_per_us",
             "stop_stress": "stop_stress_kPa", "lid_gap": "lid_gap_um",
             "wall_epsilon": "wall_epsilon_fJ_per_um2", "body_accel": "body_accel_um_per_us2",
             "shear_rate": "shear_rate_per_us", "normal_stress": "normal_stress_kPa",
             "temperature": "temperature_K", "stresses": "stresses_kPa",
             "stage_max_steps": "stage_max_steps", "check_every": "check_every",
             "checks": "checks", "tolerance": "stress_tolerance",
             "kinetic_max": "kinetic_ratio_max", "creep_max": "creep_inertial_max",
             "inertial_max": "inertial_max",
             "start_stage": "start_stage", "density_scale": "density_scale"}
    fields = cls.__dataclass_fields__
    if "gain_per_us" in fields:  # the oedometer's servo gain is relative to its target
        names["gain"] = "gain_per_us"
    out = {field: getattr(args, option) for option, field in names.items()
           if hasattr(args, option) and field in fields}
    if "shear_rate_per_us" in fields:  # the shear: --inertial-max plans its rate instead
        if out.get("inertial_max") is None:
            out.pop("inertial_max", None)
        else:
            out["shear_rate_per_us"] = None
    return out


def cmd_assembly_build(args) -> None:
    from clayflow.protocols.assembly.build import BuildAssembly

    _run(args, BuildAssembly(source=_spec(args), **_laws(args)))


def cmd_assembly_run(args) -> None:
    cls = args.protocol_class
    protocol = cls(source=_source(args), **_laws(args), **_run_options(args, cls))
    if getattr(args, "rate_check", False):  # an option of the oedometer only
        _rate_check(args, protocol)
        return
    _run(args, protocol)


def _rate_check(args, protocol) -> None:
    from clayflow.campaigns.rate_check import rate_check

    if args.deck_only:
        raise ParameterError("--rate-check", "with --deck-only",
                             "without it: the rate check runs its decks itself")
    run_dir = options.run_dir(args)
    # the planned run on --np ranks, the half-rate stages in as many one-rank workers
    summary = rate_check(protocol, run_dir, tolerance=args.rate_tolerance, jobs=max(2, args.nprocs),
                         overwrite=args.overwrite, nprocs=args.nprocs)
    for r in summary["rows"]:
        print(f"stage {r['stage']} ({r['target_kPa']:g} kPa, {r['branch']}): e "
              f"{r['void_ratio']:.4f}, alone {r['void_ratio_half_rate']:.4f} at half the rate "
              f"and {r['void_ratio_near_rate']:.4f} at {summary['near_rate']:g}x; rate effect "
              f"{r['rate_effect']:.1e}, near-rate difference {r['near_rate_difference']:.1e}: "
              + (r["verdict"] if r["passed"] else r["verdict"].upper()))
    print(f"rate check {'passed' if summary['passed'] else 'FAILED'} "
          f"(tolerance {summary['tolerance']:g}); report: {run_dir / 'report.md'}")


def _run(args, protocol) -> None:
    run_dir = options.run_dir(args)
    if args.deck_only:
        folder = write_deck_only(protocol, run_dir, args.overwrite)
        print(f"deck written to {folder.deck}: run it there with  lmp -in in.{protocol.kind}.lmp  "
              f"(or mpirun -np N lmp -in ...; outputs go to {folder.raw}); then  "
              f"clayflow analyze {run_dir}")
        return
    result = run_protocol(protocol, run_dir, overwrite=args.overwrite,
                          nprocs=args.nprocs, chunk_steps=args.chunk_steps)
    print("\n".join(headline_lines(result.analysis, run_dir)))
